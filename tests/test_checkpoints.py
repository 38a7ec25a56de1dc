"""Training resumes from its last checkpoint after a kill; corrupt checkpoints are named."""

from __future__ import annotations

import logging
import types
import zipfile
from pathlib import Path

import pytest
import rsl_rl
import torch

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.training.checkpoints import CheckpointError, checkpoints, latest_readable, read_checkpoint
from quadpush.training.ppo_config import runner_config
from quadpush.training import session
from quadpush.training.session import finish, run_training, threaded_updates
from quadpush.training.walker import OBS_GROUPS, walker_env
from snakemake_helpers import REPO

SMALL = ["walker.train.num_envs=4", "walker.train.num_steps_per_env=4", "walker.train.save_interval=1",
         "walker.train.hidden_dims=[16]"]


def _train(log_dir, iterations, seed=0):
    config = apply_overrides(load_config(REPO / "config.yaml"), SMALL)
    walker = config["walker"]
    env = walker_env("go1", walker, config["simulation"], 4, 1, seed=0, device="cpu")
    return run_training(env, runner_config(walker["train"], OBS_GROUPS), iterations, log_dir, "cpu", seed=seed)


def test_resume_after_kill_continues_from_last_checkpoint(tmp_path):
    _train(tmp_path, 2)  # a run killed after its iteration-1 checkpoint
    assert [p.name for p in checkpoints(tmp_path)] == ["model_1.pt", "model_0.pt"]
    runner = _train(tmp_path, 4)
    assert runner.current_learning_iteration == 3
    assert [p.name for p in checkpoints(tmp_path)][:2] == ["model_3.pt", "model_2.pt"]


def test_the_exported_policy_names_no_source_file(tmp_path):
    runner = _train(tmp_path / "train", 1)
    finish(runner, tmp_path / "train", tmp_path / "policy.pt", tmp_path / "checkpoint.pt", tmp_path / "metrics.csv")
    rsl_rl_dir = str(Path(rsl_rl.__file__).parent.parent)
    with zipfile.ZipFile(tmp_path / "policy.pt") as archive:
        assert not [name for name in archive.namelist() if rsl_rl_dir.encode() in archive.read(name)]
    assert torch.jit.load(str(tmp_path / "policy.pt"))(torch.zeros(1, 48)).shape == (1, 12)


def test_a_resumed_run_spreads_its_fresh_worlds_over_the_episode(tmp_path):
    _train(tmp_path, 2)
    runner = _train(tmp_path, 3)  # a new process: its worlds all start at step 0
    # one iteration of 4 steps later, from random episode steps rather than all from 0
    assert int(runner.env.episode_length_buf.max()) > 4


def _weights(runner):
    return [p.detach().clone() for p in runner.alg.actor.parameters()]


def test_the_same_seed_trains_the_same_weights_and_another_seed_does_not(tmp_path):
    """rsl-rl seeds nothing itself: without run_training's seed, two fresh runs start
    from different weights and draw different action noise."""
    first = _weights(_train(tmp_path / "a", 2, seed=3))
    torch.rand(5)  # whatever ran before must not matter
    again = _weights(_train(tmp_path / "b", 2, seed=3))
    other = _weights(_train(tmp_path / "c", 2, seed=4))
    assert all(torch.equal(x, y) for x, y in zip(first, again, strict=True))
    assert not all(torch.equal(x, y) for x, y in zip(first, other, strict=True))


def test_corrupt_checkpoint_is_named_and_skipped(tmp_path, caplog):
    _train(tmp_path, 2)
    newest = checkpoints(tmp_path)[0]
    newest.write_bytes(newest.read_bytes()[:100])
    with pytest.raises(CheckpointError, match=newest.name):
        read_checkpoint(newest)
    with caplog.at_level(logging.ERROR, logger="quadpush"):
        assert latest_readable(tmp_path).name == "model_0.pt"
    assert newest.name in caplog.text


def test_time_budget_stops_at_a_chunk_boundary_and_resume_goes_on(tmp_path):
    config = apply_overrides(load_config(REPO / "config.yaml"), SMALL + ["walker.train.save_interval=2"])
    walker = config["walker"]
    env = walker_env("go1", walker, config["simulation"], 4, 1, seed=0, device="cpu")
    cfg = runner_config(walker["train"], OBS_GROUPS)
    runner = run_training(env, cfg, 10, tmp_path, "cpu", seed=0, time_budget_s=1e-6)
    assert runner.current_learning_iteration == 0  # the first iteration alone, then out of time
    assert checkpoints(tmp_path)[0].name == "model_0.pt"
    runner = run_training(env, cfg, 4, tmp_path, "cpu", seed=0, time_budget_s=3600.0)
    assert runner.current_learning_iteration == 3
    assert checkpoints(tmp_path)[0].name == "model_3.pt"


def test_time_budget_is_not_priced_by_the_first_iteration(tmp_path, monkeypatch):
    """A first iteration that pays a 100 s kernel compile must not stop a run whose later
    iterations cost 1 s each: the chunks after it are priced at their own rate."""
    clock = [0.0]

    class ClockedRunner:
        def __init__(self, *args, **kwargs):
            self.current_learning_iteration = 0
            self.alg = types.SimpleNamespace(update=lambda: {})

        def learn(self, steps, init_at_random_ep_len=False):
            compile_s = 100.0 if clock[0] == 0.0 else 0.0
            clock[0] += compile_s + steps
            self.current_learning_iteration += steps - 1

    monkeypatch.setattr(session, "Runner", ClockedRunner)
    monkeypatch.setattr(session.time, "perf_counter", lambda: clock[0])
    runner = run_training(None, {"save_interval": 4}, 20, tmp_path, "cpu", seed=0, time_budget_s=110.0)
    # The first iteration ends at 101 s and a chunk of 4 at 105 s; the next chunk would end
    # at 109 s and runs; the one after would end at 113 s and does not.
    assert runner.current_learning_iteration == 8 and clock[0] == 109.0


def test_updates_run_on_their_own_thread_count():
    """The PPO update gets `threads` torch threads; collection's count is restored after it."""
    seen = []

    class Algorithm:
        def update(self):
            seen.append(torch.get_num_threads())
            return {"loss": 0.0}

    runner = types.SimpleNamespace(alg=Algorithm())
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        threaded_updates(runner, 2)
        assert runner.alg.update() == {"loss": 0.0}
        assert seen == [2] and torch.get_num_threads() == 1
    finally:
        torch.set_num_threads(before)


def test_noise_reset_sets_only_the_action_noise(tmp_path, capsys):
    from quadpush.training.noise_reset import main

    weights = torch.arange(6.0).reshape(2, 3)
    source = tmp_path / "checkpoint.pt"
    torch.save({"iter": 790, "actor_state_dict": {"distribution.std_param": torch.tensor([0.127, 0.011, 0.381]),
                                                  "mlp.0.weight": weights},
                "optimizer_state_dict": {"step": 3}}, source)
    main([str(source), str(tmp_path / "train" / "model_790.pt"), "--std", "0.5"])
    copy = torch.load(tmp_path / "train" / "model_790.pt", weights_only=False)
    assert copy["actor_state_dict"]["distribution.std_param"].tolist() == [0.5, 0.5, 0.5]
    assert torch.equal(copy["actor_state_dict"]["mlp.0.weight"], weights)
    assert copy["iter"] == 790 and copy["optimizer_state_dict"] == {"step": 3}
    assert "[0.127, 0.011, 0.381] -> 0.5" in capsys.readouterr().out
    assert torch.load(source, weights_only=False)["actor_state_dict"]["distribution.std_param"][1] == pytest.approx(0.011)


def test_noise_reset_refuses_a_policy_without_scalar_noise_and_a_bad_std(tmp_path):
    from quadpush.training.noise_reset import reset_action_noise

    source = tmp_path / "checkpoint.pt"
    torch.save({"iter": 1, "actor_state_dict": {"distribution.log_std_param": torch.zeros(3)}}, source)
    with pytest.raises(ValueError, match="std_param"):
        reset_action_noise(source, tmp_path / "out.pt", 0.5)
    with pytest.raises(ValueError, match="> 0"):
        reset_action_noise(source, tmp_path / "out.pt", 0.0)
    assert not (tmp_path / "out.pt").exists()
