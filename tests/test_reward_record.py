"""A resumed pushing run refuses a reward other than the one its checkpoints trained under."""

from __future__ import annotations

import logging

import pytest

from quadpush.config import load_config
from quadpush.cli import main
from quadpush.training.reward_record import (RECORD, RewardChangedError, check_reward, guard_reward, reward_of,
                                            set_aside, walker_reward_of)
from snakemake_helpers import REPO


def _reward(yaw_length: float) -> dict:
    pushing = load_config(REPO / "config.yaml")["pushing"]
    pushing["reward_constants"]["extrinsic_yaw_length"] = yaw_length
    return reward_of(pushing)


def test_a_fresh_run_records_its_reward_and_a_resume_under_it_passes(tmp_path):
    check_reward(tmp_path, _reward(1.0))
    assert (tmp_path / RECORD).exists()
    (tmp_path / "model_9.pt").write_bytes(b"")
    check_reward(tmp_path, _reward(1.0))


def test_a_resume_under_another_reward_is_refused_and_names_the_change(tmp_path):
    check_reward(tmp_path, _reward(0.0))
    with pytest.raises(RewardChangedError, match=r"pushing\.reward_constants\.extrinsic_yaw_length: 0\.0 -> 1\.0"):
        check_reward(tmp_path, _reward(1.0))


def test_checkpoints_without_a_record_are_resumed_with_a_warning(tmp_path, caplog):
    (tmp_path / "model_199.pt").write_bytes(b"")  # a shipped checkpoint copied in
    with caplog.at_level(logging.WARNING, logger="quadpush"):
        check_reward(tmp_path, _reward(1.0))
    assert "not checked" in caplog.text
    with pytest.raises(RewardChangedError):
        check_reward(tmp_path, _reward(0.0))


def test_a_run_set_aside_keeps_its_files_and_frees_the_folder(tmp_path):
    run = tmp_path / "train"
    check_reward(run, _reward(0.0))
    assert set_aside(run) == tmp_path / "train.old-1" and (tmp_path / "train.old-1" / RECORD).exists()
    check_reward(run, _reward(1.0))
    assert set_aside(run) == tmp_path / "train.old-2" and not run.exists()


def test_guard_refuses_or_with_restart_sets_the_run_aside(tmp_path):
    run = tmp_path / "train"
    guard_reward(run, _reward(0.0), restart=False)
    with pytest.raises(RewardChangedError):
        guard_reward(run, _reward(1.0), restart=False)
    guard_reward(run, _reward(1.0), restart=True)
    assert (tmp_path / "train.old-1" / RECORD).exists()
    assert (run / RECORD).exists()
    guard_reward(run, _reward(1.0), restart=False)


def test_a_walker_resume_under_other_reward_weights_is_refused(tmp_path, capsys):
    small = ["walker.train.num_envs=4", "walker.train.num_steps_per_env=4", "walker.train.iterations=1",
             "walker.train.hidden_dims=[16]"]
    command = ["--config", str(REPO / "config.yaml"), *[a for s in small for a in ("--set", s)],
               "train-walker", "go1", "--out", str(tmp_path)]
    main(command)
    with pytest.raises(SystemExit):
        main(["--set", "walker.rewards.torques=-1.0", *command])
    assert "walker.rewards.torques: -0.02 -> -1.0" in capsys.readouterr().err
    assert walker_reward_of({"rewards": {"torques": -1.0}}) == {"walker.rewards.torques": -1.0}
