"""Distributed training (torchrun, gloo on the CPU): the same samples per iteration as one
process, distinct worlds per rank, identical parameters on every rank after the updates,
and only rank 0 checkpointing; the reward guard runs before any rank resumes; Snakemake's
walker rule launches its job in `training_processes` ranks."""

import json
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.rule_params import walker_params
from quadpush.training.launch import run_job
from snakemake_helpers import REPO, read_repo_config, snakemake, write_config

WORKER = Path(__file__).with_name("distributed_worker.py")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _run(cmd: list[str]) -> None:
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]


def _two_ranks(*args: str) -> list[dict]:
    torchrun = shutil.which("torchrun", path=str(Path(sys.executable).parent))
    _run([torchrun, "--nproc_per_node", "2", "--master_addr", "127.0.0.1", "--master_port", str(_free_port()),
          str(WORKER), *args])
    return [torch.load(Path(args[0]) / f"rank{r}.pt") for r in (0, 1)]


def test_two_ranks_train_in_lockstep(tmp_path):
    ranks = _two_ranks(str(tmp_path))
    assert [r["num_envs"] for r in ranks] == [4, 4]  # 8 worlds per iteration in total, as one process
    assert not torch.equal(ranks[0]["first_obs"], ranks[1]["first_obs"])  # each rank its own worlds
    for name, value in ranks[0]["actor"].items():
        assert torch.equal(value, ranks[1]["actor"][name]), name
    assert sorted(p.name for p in (tmp_path / "log0").glob("model_*.pt")) == ["model_0.pt", "model_1.pt"]
    assert not list((tmp_path / "log1").glob("model_*.pt"))  # rank 1 never checkpoints


def test_a_run_under_another_reward_is_set_aside_before_any_rank_resumes(tmp_path):
    _run([sys.executable, str(WORKER), str(tmp_path), "shared"])  # one process: iterations 0-1 done
    record = tmp_path / "train" / "reward.json"
    reward = json.loads(record.read_text())
    reward["walker.rewards.track_lin_vel"] += 1.0
    record.write_text(json.dumps(reward))

    ranks = _two_ranks(str(tmp_path), "shared")
    # Had rank 1 read the old run's newest checkpoint before rank 0 set it aside, it would
    # have found both iterations done while rank 0 trained afresh, and the launch would hang.
    assert [r["last_iteration"] for r in ranks] == [1, 1]
    for name, value in ranks[0]["actor"].items():
        assert torch.equal(value, ranks[1]["actor"][name]), name
    assert json.loads((tmp_path / "train.old-1" / "reward.json").read_text()) == reward
    assert sorted(p.name for p in (tmp_path / "train").glob("model_*.pt")) == ["model_0.pt", "model_1.pt"]


def test_the_walker_rule_trains_in_training_processes_ranks(tmp_path):
    write_config(tmp_path, read_repo_config())
    snakemake(tmp_path, "results/walkers/go1/policy.pt", "--configfile", str(REPO / "workflow/smoke.yaml"),
              "--config", "training_processes=2", 'walker={"retrain": ["go1"]}')
    out = tmp_path / "results/walkers/go1"
    log = (tmp_path / "results/logs/walkers/go1.log").read_text()
    assert "go1 walker: 8 envs on mujoco" in log  # smoke.yaml's 16 worlds, half per rank
    assert json.loads((out / "job.json").read_text())["kwargs"]["threads"] == 1  # --cores 1, at least 1 each
    assert sorted(p.name for p in (out / "train").glob("model_*.pt")) == ["model_0.pt", "model_1.pt"]
    assert torch.jit.load(str(out / "policy.pt"))(torch.zeros(1, 48)).shape == (1, 12)


def test_a_failed_rank_fails_the_job_naming_its_log(tmp_path):
    config = apply_overrides(load_config(REPO / "config.yaml"), ["walker.train.num_envs=15"])
    kwargs = dict(robot_name="go1", walker_cfg=walker_params(config, "go1"), sim_cfg=config["simulation"],
                  out_dir=str(tmp_path / "walker"), threads=2)
    log = tmp_path / "walker.log"
    with pytest.raises(RuntimeError, match="walker training in 2 processes exited with status 1; the job's log is"):
        run_job("walker", kwargs, processes=2, log_path=log)
    assert "num_envs 15 is not divisible by the 2 processes" in log.read_text()


def test_a_rank_other_than_0_writes_its_failure_to_the_jobs_log(tmp_path, monkeypatch):
    # Whichever rank fails first ends the job, so rank 0 may never log the error itself.
    from quadpush.training import launch

    config = apply_overrides(load_config(REPO / "config.yaml"), ["walker.train.num_envs=15"])
    kwargs = dict(robot_name="go1", walker_cfg=walker_params(config, "go1"), sim_cfg=config["simulation"],
                  out_dir=str(tmp_path / "walker"), threads=1)
    log = tmp_path / "logs" / "walker.log"
    job = tmp_path / "job.json"
    job.write_text(json.dumps({"stage": "walker", "kwargs": kwargs, "log": str(log)}))
    for name, value in (("RANK", "1"), ("LOCAL_RANK", "1"), ("WORLD_SIZE", "2")):
        monkeypatch.setenv(name, value)
    with pytest.raises(ValueError, match="not divisible"):
        launch.main(str(job))
    lines = log.read_text().splitlines()
    assert "ERROR quadpush: job failed:" in lines[0]  # nothing else of rank 1's run
    assert "ValueError: num_envs 15 is not divisible by the 2 processes" in lines
