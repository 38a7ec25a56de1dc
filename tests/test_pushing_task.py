"""The pushing task is learnable as built: with the shipped Go1 walker underneath, a scripted
pusher that reads the true geometry moves cuboids to their goals and earns far more Table II
reward than a robot that stands still. A sign error in a reward term, a walker that cannot
push, or a goal frame mix-up would each break one of these."""

from __future__ import annotations

import pytest
import torch

from quadpush import rule_params
from quadpush.config import load_config
from quadpush.envs.pushing import PushingEnv
from quadpush.envs.rotations import wrap_angle
from quadpush.evaluation.pushing_eval import eval_env, rollout_rows
from quadpush.objects.variants import sample_variant_table
from snakemake_helpers import REPO

WORLDS = 16
PUSH_SPEED = 0.5  # [m/s]
STANDOFF = 0.15  # [m] beyond the contact distance, where the robot lines up behind the object
LINE_UP = 0.35  # [m] from the standoff point: close enough to push
LATERAL_TOLERANCE = 0.12  # [m] off the object-goal line: still pushing
ARRIVED = 0.08  # [m] object this close to the goal: stop


def scripted_command(env: PushingEnv) -> torch.Tensor:
    """(N, 3) body-frame [vx, vy, wz]: walk to the point behind the object on the goal line,
    face the goal, then push along the line while correcting lateral drift."""
    geo = env.geo
    line = geo.goal_xy - geo.object_xy
    line = line / line.norm(dim=-1, keepdim=True).clamp(min=1e-6)
    normal = torch.stack([-line[:, 1], line[:, 0]], -1)
    standoff = geo.object_xy - line * (env.contact_distance[:, None] + STANDOFF)
    to_standoff = standoff - geo.robot_xy
    gap = to_standoff.norm(dim=-1)
    relative = geo.robot_xy - geo.object_xy
    lateral = (relative * normal).sum(-1)
    pushing = ((relative * line).sum(-1) < 0) & (lateral.abs() < LATERAL_TOLERANCE) & (gap < LINE_UP)
    approach = to_standoff / gap[:, None].clamp(min=1e-6) * gap.clamp(max=0.6)[:, None]
    push = PUSH_SPEED * line - 2.0 * lateral[:, None] * normal
    world = torch.where(pushing[:, None], push, approach)
    world = torch.where((geo.d_bg < ARRIVED)[:, None], torch.zeros_like(world), world)
    cos, sin = torch.cos(geo.robot_yaw), torch.sin(geo.robot_yaw)
    heading_error = wrap_angle(torch.atan2(line[:, 1], line[:, 0]) - geo.robot_yaw)
    return torch.stack([cos * world[:, 0] + sin * world[:, 1], -sin * world[:, 0] + cos * world[:, 1],
                        1.5 * heading_error], -1)


def _episodes(controller: str) -> tuple[torch.Tensor, torch.Tensor]:
    """(final position errors, episode returns) of WORLDS ID cuboid rows."""
    config = load_config(REPO / "config.yaml")
    cfg = rule_params.evaluation_params(config, "go1")
    rows = sample_variant_table(config["objects"], "go1", "id", "cuboid", WORLDS, 0)
    walker = torch.jit.load(str(REPO / "assets/pretrained/go1/walker/policy.pt")).eval()
    env = eval_env("go1", rows, {}, walker, cfg["simulation"], cfg["pushing"], cfg["walker"], 1.0, threads=2)
    returns = torch.zeros(WORLDS)
    running = torch.ones(WORLDS, dtype=torch.bool)
    step = env.step

    def counted_step(actions: torch.Tensor):
        obs, rewards, dones, extras = step(actions)
        returns.add_(rewards * running)
        running.logical_and_(~dones)
        return obs, rewards, dones, extras

    env.step = counted_step
    still = torch.zeros(WORLDS, 3)
    records, _, _ = rollout_rows(env, lambda obs: scripted_command(env) if controller == "scripted" else still)
    return torch.tensor([r["final_position_error"] for r in records]), returns


@pytest.fixture(scope="module")
def episodes() -> dict[str, tuple[torch.Tensor, torch.Tensor]]:
    return {controller: _episodes(controller) for controller in ("still", "scripted")}


def test_scripted_pusher_brings_most_cuboids_to_the_goal(episodes):
    still_error, _ = episodes["still"]
    error, _ = episodes["scripted"]
    assert still_error.min() > 0.5  # goals are 1-2 m away: standing still leaves them there
    assert (error < 0.15).float().mean() >= 0.5, error  # measured 11 of 16


def test_pushing_to_the_goal_earns_more_reward_than_standing_still(episodes):
    _, still_return = episodes["still"]
    _, scripted_return = episodes["scripted"]
    # measured 192 against -41
    assert scripted_return.mean() > still_return.mean() + 100.0, (scripted_return.mean(), still_return.mean())
