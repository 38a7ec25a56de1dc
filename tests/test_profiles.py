"""Workflow profiles: the slurm and gpu profiles resolve to a valid DAG (dry run) with
GPU training jobs mapped to a GPU resource and the Warp backend."""

from __future__ import annotations

import subprocess
import sys

import pytest
import yaml
from snakemake.utils import update_config

from quadpush.config import validate_config
from snakemake_helpers import REPO


# Every policy retrained, so the DAG holds training jobs whatever assets/pretrained ships.
RETRAIN_ALL = ['walker={"retrain": ["go1", "anymal_c", "spot"]}', 'pushing={"retrain": ["go1", "anymal_c", "spot"]}']


def _dry_run(profile: str, *args: str, config: tuple[str, ...] = ()) -> str:
    cmd = [sys.executable, "-m", "snakemake", "--workflow-profile", f"workflow/profiles/{profile}", "-n", "--forceall",
           "table3", *args, "--config", *RETRAIN_ALL, *config]
    result = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return result.stdout


def _job_resources(out: str, rule: str) -> list[str]:
    blocks = out.split("\nrule ")
    return [line for block in blocks if block.startswith(f"{rule}:") for line in block.splitlines()
            if "resources:" in line]


def test_slurm_profile_dry_run_maps_training_to_gpus():
    out = _dry_run("slurm")
    training = _job_resources(out, "walker") + _job_resources(out, "pushing_policy")
    assert len(training) == 9
    assert all("slurm_partition=gpu" in r and "gpu=1" in r and "cpus_per_task=16" in r for r in training)
    assert all("gpu=1" not in r for r in _job_resources(out, "variant_table"))


@pytest.mark.parametrize("profile", ["gpu", "default"])
def test_local_profiles_dry_run(profile):
    out = _dry_run(profile)
    training = _job_resources(out, "walker") + _job_resources(out, "pushing_policy")
    assert len(training) == 9 and all(("gpu=1" in r) == (profile == "gpu") for r in training)


@pytest.mark.parametrize("profile", ["gpu", "slurm"])
def test_training_processes_ask_for_as_many_gpus(profile):
    # The gpu profile's host has one GPU unless --resources says more (Snakemake caps a
    # job's resources at the host's); a cluster has no such cap.
    out = _dry_run(profile, *(["--resources", "gpu=4"] if profile == "gpu" else []), config=("training_processes=4",))
    training = _job_resources(out, "walker") + _job_resources(out, "pushing_policy")
    assert len(training) == 9 and all("gpu=4" in r and "training_processes=4" in r for r in training)
    assert all("gpu=1" in r for r in _job_resources(out, "walker_report"))  # one process each


def test_gpu_profile_configures_the_warp_backend_on_cuda():
    profile = yaml.safe_load((REPO / "workflow/profiles/gpu/config.yaml").read_text())
    config: dict = {}
    for path in profile["configfiles"]:  # merged in order, as Snakemake merges them
        update_config(config, yaml.safe_load((REPO / path).read_text()))
    simulation = validate_config(config)["simulation"]
    assert simulation["backend"] == "warp" and simulation["device"] == "cuda:0"
