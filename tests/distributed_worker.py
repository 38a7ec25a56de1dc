"""One rank of tests/test_distributed.py, launched by torchrun: a walker update over gloo.

    distributed_worker.py OUT            a log folder per rank (who checkpoints?)
    distributed_worker.py OUT shared     one OUT/train for all, behind the reward guard (as a
                                         real launch): a run under another reward is set aside
"""

import sys
from pathlib import Path

import torch

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.training.distributed import current_rank
from quadpush.training.ppo_config import runner_config
from quadpush.training.reward_record import guard_reward, walker_reward_of
from quadpush.training.session import run_training
from quadpush.training.walker import OBS_GROUPS, walker_env

REPO = Path(__file__).resolve().parents[1]
out = Path(sys.argv[1])
torch.set_num_threads(1)
config = apply_overrides(load_config(REPO / "config.yaml"), [
    "walker.train.num_envs=8", "walker.train.num_steps_per_env=4", "walker.train.save_interval=1",
    "walker.train.hidden_dims=[16]"])
walker, rank = config["walker"], current_rank()
env = walker_env("go1", walker, config["simulation"], rank.share(walker["train"]["num_envs"]), 1,
                 rank.seed(0), "cpu")
if sys.argv[2:] == ["shared"]:
    log_dir = out / "train"
    guard = lambda: guard_reward(log_dir, walker_reward_of(walker), restart=True)  # noqa: E731
else:  # a log folder per rank, so that the test sees who checkpointed
    log_dir, guard = out / f"log{rank.rank}", None
runner = run_training(env, runner_config(walker["train"], OBS_GROUPS), 2, log_dir, "cpu",
                      seed=rank.seed(0), prepare_log_dir=guard)
torch.save({"actor": runner.alg.actor.state_dict(), "num_envs": env.num_envs,
            "first_obs": env.get_observations()["policy"][0].clone(),
            "last_iteration": runner.current_learning_iteration}, out / f"rank{rank.rank}.pt")
