"""The command line that GPU machines and clusters use instead of Snakemake."""

from __future__ import annotations

import logging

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


def _weights(policy_file) -> dict:
    import torch

    return torch.jit.load(str(policy_file)).state_dict()


def _same(a: dict, b: dict) -> bool:
    import torch

    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_export_policy_writes_the_named_checkpoints_policy(tmp_path):
    common = ["--config", str(REPO / "config.yaml"), *_sets(TINY)]
    teacher = tmp_path / "teacher"
    main([*common, "train-policy", "go1", "teacher", "--walker", str(WALKER), "--out", str(teacher)])
    main([*common, "train-policy", "go1", "student", "--walker", str(WALKER), "--teacher-checkpoint",
          str(teacher / "checkpoint.pt"), "--out", str(tmp_path / "student")])
    exported = {}
    for policy, checkpoint in (("teacher", teacher / "train/model_0.pt"), ("teacher", teacher / "checkpoint.pt"),
                               ("student", tmp_path / "student/checkpoint.pt")):
        out = tmp_path / f"export_{policy}_{checkpoint.stem}"
        main([*common, "export-policy", "go1", policy, "--walker", str(WALKER), "--checkpoint", str(checkpoint),
              "--out", str(out)])
        exported[policy, checkpoint.stem] = _weights(out / "policy.pt")
    assert _same(exported["teacher", "checkpoint"], _weights(teacher / "policy.pt"))
    assert _same(exported["student", "checkpoint"], _weights(tmp_path / "student/policy.pt"))
    assert not _same(exported["teacher", "model_0"], exported["teacher", "checkpoint"])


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


def test_resuming_under_another_reward_is_refused_and_the_workflow_restarts(tmp_path, capsys, caplog):
    """The command line stops, naming the change; the workflow's rerun sets the run aside."""
    teacher = ["--config", str(REPO / "config.yaml"), *_sets(TINY), "train-policy", "go1", "teacher",
               "--walker", str(WALKER), "--out", str(tmp_path)]
    main(teacher)
    with pytest.raises(SystemExit):
        main([*_sets(["pushing.reward_constants.extrinsic_yaw_length=0.0"]), *teacher])
    assert "pushing.reward_constants.extrinsic_yaw_length: 1.0 -> 0.0" in capsys.readouterr().err
    assert (tmp_path / "train/model_1.pt").exists()

    from quadpush.cli import apply_overrides
    from quadpush.config import load_config
    from quadpush.rule_params import pushing_params
    from quadpush.training.pushing import train_policy

    config = apply_overrides(load_config(REPO / "config.yaml"),
                             TINY + ["pushing.reward_constants.extrinsic_yaw_length=0.0"])
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="quadpush"):
        train_policy("go1", "teacher", WALKER, pushing_params(config, "go1"), tmp_path, restart_on_reward_change=True)
    assert (tmp_path / "train.old-1/model_1.pt").exists() and (tmp_path / "train/model_1.pt").exists()
    assert "training afresh" in caplog.text and "resuming from" not in caplog.text


def test_common_options_go_before_or_after_the_command_and_sets_add_up():
    from quadpush.cli import _parser

    args = _parser().parse_args(["--set", "a=1", "--threads", "3", "train-walker", "go1", "--out", "x",
                                 "--set", "b=2", "--max-minutes", "5"])
    assert (args.set, args.set_after, args.threads, args.max_minutes, args.config) == (["a=1"], ["b=2"], 3, 5.0,
                                                                                       "config.yaml")
    args = _parser().parse_args(["train-walker", "go1", "--out", "x", "--threads", "2"])
    assert (args.set, args.threads, args.max_minutes) == ([], 2, None) and not hasattr(args, "set_after")


@pytest.mark.parametrize(("argv", "named"), [
    (["train-policy", "nosuch", "teacher", "--walker", str(WALKER)], "invalid choice: 'nosuch'"),
    (["train-walker", "go1", "--set", "walker.train.learning_rate=.nan"], "walker.train.learning_rate"),
    (["--set", "walker.train.num_envs=8", "train-walker", "go1", "--set", "walker.train.hidden_dims=[1,2"],
     "walker.train.hidden_dims"),
    (["train-walker", "go1", "--set", "objects.families.cuboid.ood_physics.mass=[1.5, 3.0]"],
     "cuboid.ood_physics.mass"),
    (["walker-report", "go1", "--policy", "EMPTY"], "not a TorchScript policy"),
    (["train-policy", "go1", "student", "--walker", str(WALKER), "--teacher-checkpoint", "MISSING"], "no such file"),
    (["export-policy", "go1", "teacher", "--walker", str(WALKER), "--checkpoint", "EMPTY"], "corrupt or unreadable"),
])
def test_bad_input_stops_with_a_line_naming_it_before_anything_is_written(tmp_path, capsys, argv, named):
    (tmp_path / "empty.pt").write_bytes(b"")
    argv = [{"EMPTY": str(tmp_path / "empty.pt"), "MISSING": str(tmp_path / "missing.pt")}.get(a, a) for a in argv]
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as stopped:
        main(["--config", str(REPO / "config.yaml"), *argv, "--out", str(out)])
    said = f"{stopped.value.code}\n{capsys.readouterr().err}"
    assert named in said and "Traceback" not in said
    assert not out.exists()
