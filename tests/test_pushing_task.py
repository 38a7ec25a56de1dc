"""The pushing task is learnable as built: with the shipped Go1 walker underneath, a scripted
pusher that reads the true geometry moves cuboids to their goals and earns far more Table II
reward than a robot that stands still. A sign error in a reward term, a walker that cannot
push, or a goal frame mix-up would each break one of these."""

from __future__ import annotations

import pytest
import torch

from quadpush import rule_params
from quadpush.benchmarks.reference_pushers import scripted_command
from quadpush.benchmarks.reward_replay import record_rollout
from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import eval_env
from quadpush.objects.variants import sample_variant_table
from snakemake_helpers import REPO

WORLDS = 16


def _episodes(controller: str) -> tuple[torch.Tensor, torch.Tensor]:
    """(final position errors, episode returns) of WORLDS ID cuboid rows."""
    config = load_config(REPO / "config.yaml")
    cfg = rule_params.scored_evaluation_params(config, "go1")
    rows = sample_variant_table(config["objects"], "go1", "id", "cuboid", WORLDS, 0)
    walker = torch.jit.load(str(REPO / "assets/pretrained/go1/walker/policy.pt")).eval()
    env = eval_env("go1", rows, {}, walker, cfg["simulation"], cfg["pushing"], cfg["walker"], 1.0, threads=2)
    still = torch.zeros(WORLDS, 3)
    records, log = record_rollout(env, lambda obs: scripted_command(env) if controller == "scripted" else still)
    return torch.tensor([r["final_position_error"] for r in records]), (log.rewards * log.running).sum(0)


@pytest.fixture(scope="module")
def episodes() -> dict[str, tuple[torch.Tensor, torch.Tensor]]:
    return {controller: _episodes(controller) for controller in ("still", "scripted")}


def test_scripted_pusher_brings_most_cuboids_to_the_goal(episodes):
    still_error, _ = episodes["still"]
    error, _ = episodes["scripted"]
    assert still_error.min() > 0.5  # goals are 1-2 m away: standing still leaves them there
    assert (error < 0.15).float().mean() >= 0.5, error  # measured 15 of 16


def test_pushing_to_the_goal_earns_more_reward_than_standing_still(episodes):
    _, still_return = episodes["still"]
    _, scripted_return = episodes["scripted"]
    # measured 161 against -46 under config.yaml's pose reading (271 against -41 under the planar one)
    assert scripted_return.mean() > still_return.mean() + 100.0, (scripted_return.mean(), still_return.mean())
