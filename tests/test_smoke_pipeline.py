"""The whole workflow at smoke scale on the CPU, for one robot: objects, walker training
and report, teacher and student training, every evaluation cell, Table III; then one
evaluation cell rerun from scratch gives bit-identical records (CPU determinism)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from quadpush.evaluation.mcap_log import read_poses
from quadpush.evaluation.pushing_eval import read_records
from snakemake_helpers import REPO, read_repo_config, snakemake, write_config


def _merge(base: dict, override: dict) -> dict:
    for key, value in override.items():
        base[key] = _merge(base.get(key, {}), value) if isinstance(value, dict) else value
    return base


def test_smoke_pipeline_go1(tmp_path):
    config = _merge(read_repo_config(), yaml.safe_load((REPO / "workflow" / "smoke.yaml").read_text()))
    config["robots"] = ["go1"]
    config["walker"]["retrain"] = ["go1"]  # train the walker at smoke scale, not the shipped one
    write_config(tmp_path, config)
    snakemake(tmp_path, "--cores", "2", "table3", "results/walkers/go1/report.json")
    for path in ("results/walkers/go1/policy.pt", "results/walkers/go1/report.png",
                 "results/pushing/go1/teacher/policy.pt", "results/pushing/go1/student/policy.pt",
                 "results/pushing/go1/teacher/metrics.csv", "results/eval/go1/student/unseen/chair/mcap/episode_0.mcap"):
        assert (tmp_path / path).is_file(), path
    table = (tmp_path / "paper" / "table3.md").read_text()
    assert "| go1 | teacher | ID |" in table and "| go1 | student | OOD-Physics |" in table

    _mcap_matches_records(tmp_path / "results/eval/go1/teacher/id/cuboid")

    cell = tmp_path / "results/eval/go1/teacher/ood_geometry/cylinder"
    first = (cell / "records.csv").read_bytes()
    (cell / "records.csv").unlink()  # so that only a rerun can bring it back
    snakemake(tmp_path, "--cores", "2", str(cell.relative_to(tmp_path) / "records.csv"))
    assert (cell / "records.csv").read_bytes() == first


def _mcap_matches_records(cell) -> None:
    """The MCAP log's last object and goal poses give the record's final errors."""
    record = read_records(cell / "records.csv")[0]
    poses = read_poses(cell / "mcap" / "episode_0.mcap")
    assert len(poses["object"]) == record["steps"]
    obj, goal = poses["object"][-1], poses["goal"][-1]
    assert np.hypot(*(goal[:2] - obj[:2])) == pytest.approx(record["final_position_error"], abs=1e-5)
    assert goal[:2] == pytest.approx([record["goal_x"], record["goal_y"]], abs=1e-6)
    yaw = lambda q: math.atan2(2 * (q[3] * q[6] + q[4] * q[5]), 1 - 2 * (q[5] ** 2 + q[6] ** 2))
    error = abs((yaw(goal) - yaw(obj) + math.pi) % (2 * math.pi) - math.pi)
    assert error == pytest.approx(record["final_yaw_error"], abs=1e-4)
