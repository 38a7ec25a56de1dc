"""The command line that GPU machines and clusters use instead of Snakemake."""

from __future__ import annotations

import pytest

from quadpush.cli import main
from snakemake_helpers import REPO

WALKER = REPO / "assets/pretrained/go1/walker/policy.pt"
TINY = ["pushing.train.num_envs=4", "pushing.train.num_steps_per_env=4", "pushing.train.iterations=2",
        "pushing.train.save_interval=1", "pushing.train_pool_size=4", "pushing.student.iterations=1"]


def _sets(items: list[str]) -> list[str]:
    return [arg for item in items for arg in ("--set", item)]


def test_student_needs_the_teacher_checkpoint(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["--config", str(REPO / "config.yaml"), "train-policy", "go1", "student", "--walker", str(WALKER),
              "--out", str(tmp_path)])
    assert "--teacher-checkpoint" in capsys.readouterr().err


def test_train_policy_teacher_then_student(tmp_path):
    common = ["--config", str(REPO / "config.yaml"), "--max-minutes", "30", *_sets(TINY), "train-policy", "go1"]
    main([*common, "teacher", "--walker", str(WALKER), "--out", str(tmp_path / "teacher")])
    main([*common, "student", "--walker", str(WALKER), "--teacher-checkpoint",
          str(tmp_path / "teacher/checkpoint.pt"), "--out", str(tmp_path / "student")])
    for policy in ("teacher", "student"):
        assert {"policy.pt", "checkpoint.pt", "metrics.csv", "train-policy.log"} <= {
            p.name for p in (tmp_path / policy).iterdir()}
    assert "trained 2 iterations" in (tmp_path / "teacher/train-policy.log").read_text()


def test_rerunning_a_command_keeps_the_earlier_runs_log(tmp_path):
    """Resuming is rerunning the command, so the job log of every run must survive."""
    teacher = ["--config", str(REPO / "config.yaml"), *_sets(TINY), "train-policy", "go1", "teacher",
               "--walker", str(WALKER), "--out", str(tmp_path)]
    main(teacher)
    main(teacher)
    log = (tmp_path / "train-policy.log").read_text()
    assert "trained 2 iterations" in log
    assert "all 2 iterations already done" in log
    assert log.count("command:") == 2
