"""Record what the Table II reward reads at every step of a rollout, and replay it under
another reward, so one rollout scores a controller under many rewards.

The reward never acts back on the rollout (the controllers and policies act on
observations), so the replayed return under the environment's own reward is the return
it paid, and under a changed weight or constant the return it would have paid for the
same behaviour. Only each world's first episode counts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from quadpush.envs import pushing_terms as terms
from quadpush.envs.pushing import PushingEnv
from quadpush.evaluation.pushing_eval import rollout_rows

GEOMETRY_FIELDS = ("robot_xy", "robot_yaw", "object_xy", "object_yaw", "object_vel", "goal_xy", "goal_yaw")


@dataclass
class StepLog:
    """Per high-level step t and world n: the reward's inputs, and whether the world was
    still in its first episode."""

    geometry: dict[str, torch.Tensor]  # GEOMETRY_FIELDS, each (T, N, ...)
    prev_d_bg: torch.Tensor  # (T, N)
    up_cos: torch.Tensor  # (T, N)
    terminated: torch.Tensor  # (T, N) bool
    running: torch.Tensor  # (T, N) bool: the step belongs to the first episode
    rewards: torch.Tensor  # (T, N) what the environment paid
    contact_distance: torch.Tensor  # (N,)
    dt: float


def record_rollout(env: PushingEnv, policy: Callable) -> tuple[list[dict], StepLog]:
    """`rollout_rows` of `policy`, with the reward's inputs logged at every step."""
    columns: dict[str, list[torch.Tensor]] = {name: [] for name in
                                              (*GEOMETRY_FIELDS, "prev_d_bg", "up_cos", "terminated", "running",
                                               "rewards")}
    running = torch.ones(env.num_envs, dtype=torch.bool)
    rewards_of, step = env._rewards, env.step

    def logged_rewards(terminated: torch.Tensor) -> torch.Tensor:
        for name in GEOMETRY_FIELDS:
            columns[name].append(getattr(env.geo, name).clone())
        columns["prev_d_bg"].append(env.prev_d_bg.clone())
        columns["up_cos"].append(env.state.up_cos.clone())
        columns["terminated"].append(terminated.clone())
        columns["running"].append(running.clone())
        rewards = rewards_of(terminated)
        columns["rewards"].append(rewards.clone())
        return rewards

    def counted_step(actions: torch.Tensor):
        out = step(actions)
        running.logical_and_(~out[2])
        return out

    env._rewards, env.step = logged_rewards, counted_step  # instance attributes over the methods
    try:
        records, _, _ = rollout_rows(env, policy)
    finally:
        del env._rewards, env.step
    stacked = {name: torch.stack(values).cpu() for name, values in columns.items()}
    log = StepLog(geometry={name: stacked[name] for name in GEOMETRY_FIELDS}, prev_d_bg=stacked["prev_d_bg"],
                  up_cos=stacked["up_cos"], terminated=stacked["terminated"], running=stacked["running"],
                  rewards=stacked["rewards"], contact_distance=env.contact_distance.cpu().clone(), dt=env.dt)
    return records, log


def replay(log: StepLog, pushing: dict) -> dict[str, torch.Tensor]:
    """Per world, the first episode's sum of each weighted term and of all ("return")
    under `pushing`'s reward_weights and reward_constants."""
    rc, weights = pushing["reward_constants"], pushing["reward_weights"]
    steps, worlds = log.running.shape
    dwell = torch.zeros(worlds, dtype=torch.long)
    sums: dict[str, torch.Tensor] = {"return": torch.zeros(worlds)}
    for t in range(steps):
        geo = terms.TaskGeometry(**{name: values[t] for name, values in log.geometry.items()})
        dwell = terms.dwell_update(dwell, geo, rc)
        values = terms.table_two_values(geo, log.prev_d_bg[t], dwell, log.up_cos[t], log.contact_distance, rc)
        counted = log.running[t].float()
        for name, part in terms.weighted_terms(values, weights, log.dt, log.terminated[t]).items():
            sums[name] = sums.get(name, torch.zeros(worlds)) + part * counted
            sums["return"] += part * counted
    return sums

