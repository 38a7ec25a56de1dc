"""Where a walker meets the object it pushes: which of its bodies carry the contact, how high
it walks, how high on the object it pushes, and how a push fares on objects whose top is
below the underside of its base.

    python -m quadpush.benchmarks.push_contacts --robot anymal_c --family cuboid --episodes 128 [--walker POLICY]
    python -m quadpush.benchmarks.push_contacts --robot go1 --family cylinder --episodes 500 \
        --policy teacher assets/pretrained/go1/teacher/policy.pt --split half_height/radius

The centre-line scripted pusher of `reference_pushers` (or, with `--policy`, a trained
pushing policy) on the `evaluate` rule's MuJoCo C environment. Prints the walker's base
height walking free at the push speed, the height of its base colliders' underside, the
share of the robot-object contact impulse each robot body carries, and the share of objects
ending within the criterion's distance, split by whether the object's top is below that
underside (only the legs can push those). Two walkers that track equally well can differ
here (docs/walkers.md, "ANYmal-C's walker from scratch on one GPU"). `--split COLUMN`
adds the rows in `--bins` groups of a variant value (as `quadpush.paper.failure_modes
--split` groups them), each with the impulse-weighted height of the contacts over the
object's height: whether slender objects are pushed high, where a push tips them. On the
first 500 rows these are Table III's ID rows, so a policy's successes repeat its cell's.
"""

from __future__ import annotations

import argparse
import copy
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import torch

from quadpush import rule_params
from quadpush.benchmarks.reference_pushers import (PUSH_SPEED, add_suite_arguments, parse_suite_arguments,
                                                   scripted_command, suite_env)
from quadpush.benchmarks.reward_replay import record_rollout
from quadpush.envs.pushing import PushingEnv
from quadpush.evaluation.pushing_eval import load_policy, shipped_walker
from quadpush.paper.failure_modes import split_by
from quadpush.paper.scoring import Criterion
from quadpush.training.walker import walker_env as locomotion_env

SETTLE_S = 2.0  # [s] from standing to the commanded speed, left out of the height


def walking_height(config: dict, robot: str, walker: str, worlds: int = 8, seconds: float = 8.0,
                   speed: float = PUSH_SPEED) -> float:
    """Mean base height [m] walking straight ahead at `speed` on MuJoCo C, no pushes or forces."""
    cfg = copy.deepcopy(rule_params.walker_params(config, robot))
    cfg.update(episode_s=seconds, command_resample_s=1e9)
    cfg["push"]["interval_s"] = cfg["force"]["interval_s"] = [1e9, 1e9]
    cfg["force"]["max_per_kg"] = 0.0  # the first draw, at reset, would otherwise hold all episode
    env = locomotion_env(robot, cfg, {**config["simulation"], "backend": "mujoco", "device": "cpu"}, worlds, 1,
                         config["simulation"]["seed"], "cpu")
    policy = torch.jit.load(walker, map_location="cpu").eval()
    command = torch.tensor([speed, 0.0, 0.0])
    env.io.command[:] = command
    obs = env.refresh_observations()
    heights = []
    with torch.inference_mode():
        for step in range(env.max_episode_length - 1):
            obs, *_ = env.step(policy(obs["policy"]))
            env.io.command[:] = command  # a reset would clear it
            if step * env.dt >= SETTLE_S:
                heights.append(env.state.base_pos[:, 2].clone())
    return float(torch.stack(heights).mean())


def base_underside(model: mujoco.MjModel, base_body: int) -> float:
    """How far [m] the base's colliders reach below the base origin, in the model's default pose
    (level base): the lowest corner of their bounding boxes."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    lowest = np.inf
    for geom in range(model.ngeom):
        if model.geom_bodyid[geom] != base_body or not (model.geom_contype[geom] or model.geom_conaffinity[geom]):
            continue
        rotation = data.geom_xmat[geom].reshape(3, 3)
        centre, half = model.geom_aabb[geom, :3], model.geom_aabb[geom, 3:]
        lowest = min(lowest, (data.geom_xpos[geom] + rotation @ centre)[2] - np.abs(rotation[2]) @ half)
    return float(data.xpos[base_body][2] - lowest)


@dataclass
class StepContacts:
    by_body: dict[str, np.ndarray]  # robot body name -> (N,) normal contact impulse on the object [N s]
    height_moment: np.ndarray  # (N,) sum of impulse x contact height above the floor [N s m]


def contact_impulse_meter(env: PushingEnv) -> tuple[Callable[[], None], list[StepContacts]]:
    """A callable that adds, for the state the worlds are in now, each robot body's normal
    contact force on the object times the high-level step, per world, and that impulse times
    the contact's height; and the list it fills, one StepContacts per call."""
    backend = env.backend
    object_geoms = set(backend.layout.object_geoms)
    datas = [mujoco.MjData(model) for model in backend.models]
    force = np.zeros(6)
    steps: list[StepContacts] = []

    def measure() -> None:
        step = StepContacts({}, np.zeros(env.num_envs))
        for world, (model, data) in enumerate(zip(backend.models, datas)):
            data.qpos[:], data.qvel[:] = backend.qpos[world].numpy(), backend.qvel[world].numpy()
            data.ctrl[:] = backend.ctrl[world].numpy()
            data.xfrc_applied[:] = backend.xfrc_applied[world].numpy()
            mujoco.mj_forward(model, data)
            for index in range(data.ncon):
                contact = data.contact[index]
                if (contact.geom1 in object_geoms) == (contact.geom2 in object_geoms):
                    continue
                other = contact.geom2 if contact.geom1 in object_geoms else contact.geom1
                body = model.geom_bodyid[other]
                if body == 0:  # the floor
                    continue
                mujoco.mj_contactForce(model, data, index, force)
                impulse = abs(force[0]) * env.dt
                name = model.body(body).name
                step.by_body.setdefault(name, np.zeros(env.num_envs))[world] += impulse
                step.height_moment[world] += impulse * contact.pos[2]
        steps.append(step)

    return measure, steps


@dataclass
class PushContacts:
    records: list[dict]  # one `rollout_rows` record per row
    object_heights: np.ndarray  # (N,) [m]
    impulse: Counter  # robot body name -> normal contact impulse on the objects [N s], all rows
    base_depth: float  # [m] the base colliders' reach below the base origin
    contact_height: np.ndarray  # (N,) [m] impulse-weighted mean contact height per row; NaN without contact


def pushed_objects(config: dict, robot: str, suite: str, family: str, episodes: int, threads: int,
                   walker: str, policy: tuple[str, str] | None = None) -> PushContacts:
    """The centre-line pusher, or `policy` (teacher|student, its policy.pt), on `episodes`
    rows of (suite, family), the rows `reference_pushers` draws, with the contact impulse each
    robot body puts on the objects over their episodes and where on the objects it lands."""
    env = suite_env(config, robot, suite, family, episodes, threads, walker=walker)
    measure, steps = contact_impulse_meter(env)
    command = (lambda obs: scripted_command(env)) if policy is None else load_policy(*policy, env.device)

    def pusher(obs):
        measure()
        return command(obs)

    records, log = record_rollout(env, pusher)
    running = log.running.numpy()  # (T, N): the step belongs to the row's episode
    impulse: Counter = Counter()
    per_row, moment = np.zeros(env.num_envs), np.zeros(env.num_envs)
    for step, contacts in enumerate(steps[: len(running)]):
        for body, per_world in contacts.by_body.items():
            impulse[body] += float((per_world * running[step]).sum())
            per_row += per_world * running[step]
        moment += contacts.height_moment * running[step]
    with np.errstate(invalid="ignore", divide="ignore"):
        height = np.where(per_row > 0, moment / per_row, np.nan)
    return PushContacts(records, 2 * env.pool.objects.half_extents[:, 2].cpu().numpy(), impulse,
                        base_underside(env.backend.models[0], env.backend.layout.base_body), height)


def report(contacts: PushContacts, height: float, distance: float, split: float | None = None) -> str:
    """Markdown: the walking height and underside, impulse shares, and success split by whether
    the object's top is below `split` (default: the base's underside)."""
    underside = height - contacts.base_depth
    split = underside if split is None else split
    total = sum(contacts.impulse.values()) or 1.0
    lines = [f"Walking height {height:.3f} m; base underside {underside:.3f} m above the floor.", "",
             "| robot body | share of the contact impulse on the objects |", "| --- | --- |"]
    lines += [f"| {body} | {value / total:.1%} |" for body, value in contacts.impulse.most_common()]
    lines += ["", f"| object top | rows | ending within {distance * 100:.0f} cm |", "| --- | --- | --- |"]
    inside = np.array([r["final_position_error"] < distance for r in contacts.records])
    for label, rows in ((f"below {split:.3f} m", contacts.object_heights < split),
                        ("at or above it", contacts.object_heights >= split)):
        share = f"{inside[rows].mean():.1%}" if rows.any() else "-"
        lines.append(f"| {label} | {int(rows.sum())} | {share} |")
    return "\n".join(lines)


def contact_height_table(contacts: PushContacts, expression: str, criterion: Criterion, bins: int = 4) -> str:
    """Markdown: the rows in failure_modes' `bins` groups of `expression`, each with its mean
    contact height over the object's height, success and early endings."""
    lines = [f"| {expression} | rows | contact height / object height | contact height | {criterion.name} "
             "| ended early |", "|" + " --- |" * 6]
    for group in split_by(contacts.records, expression, criterion, bins):
        rows = np.array(group.rows)
        height = contacts.contact_height[rows]
        touched = ~np.isnan(height)
        share = (f"{np.mean(height[touched] / contacts.object_heights[rows][touched]):.2f}"
                 if touched.any() else "-")
        metres = f"{np.mean(height[touched]):.3f} m" if touched.any() else "-"
        lines.append(f"| {group.low:.3g}-{group.high:.3g} | {group.episodes} | {share} | {metres} "
                     f"| {group.success:.1f}% | {group.ended_early:.1f}% |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_suite_arguments(parser)
    parser.add_argument("--split-height", type=float,
                        help="[m] split the rows at this object height (default: the walker's base underside), "
                             "to compare two walkers on the same rows")
    parser.add_argument("--policy", nargs=2, metavar=("KIND", "PATH"),
                        help="teacher|student and its policy.pt, pushing instead of the scripted pusher")
    parser.add_argument("--split", metavar="COLUMN", help="also group the rows by this variant value: a column, "
                        "or columns joined by * and / (A/B, A*B/C), as failure_modes reads it")
    parser.add_argument("--bins", type=int, default=4, help="groups of --split")
    args, config, criterion = parse_suite_arguments(parser, argv)
    walker = args.walker or shipped_walker(args.robot)
    contacts = pushed_objects(config, args.robot, args.suite, args.family, args.episodes, args.threads, walker,
                              tuple(args.policy) if args.policy else None)
    print(report(contacts, walking_height(config, args.robot, walker), criterion.position, args.split_height))
    if args.split:
        print()
        print(contact_height_table(contacts, args.split, criterion, args.bins))


if __name__ == "__main__":
    main()
