"""The whole workflow at smoke scale on the CPU, for one robot: objects, walker training
and report, teacher and student training, every evaluation cell, Table III; then one
evaluation cell rerun from scratch gives bit-identical records (CPU determinism)."""

from __future__ import annotations

import yaml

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

    cell = tmp_path / "results/eval/go1/teacher/ood_geometry/cylinder"
    first = (cell / "records.csv").read_bytes()
    snakemake(tmp_path, "--cores", "2", "--forcerun", "evaluate", str(cell.relative_to(tmp_path) / "records.csv"))
    assert (cell / "records.csv").read_bytes() == first
