"""One rank of tests/test_distributed.py, launched by torchrun: a walker update over gloo."""

import sys
from pathlib import Path

import torch

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.training.distributed import current_rank
from quadpush.training.ppo_config import runner_config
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
# A log folder per rank (a real launch shares one), so that the test sees who checkpointed.
runner = run_training(env, runner_config(walker["train"], OBS_GROUPS), 2, out / f"log{rank.rank}", "cpu",
                      seed=rank.seed(0))
torch.save({"actor": runner.alg.actor.state_dict(), "num_envs": env.num_envs,
            "first_obs": env.get_observations()["policy"][0].clone()}, out / f"rank{rank.rank}.pt")
