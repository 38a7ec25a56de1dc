"""What hand-written controllers reach on a suite, position and yaw scored apart.

    python -m quadpush.benchmarks.reference_pushers --robot go1 --family cuboid --episodes 64

Three references for the learned policies, on the robot's shipped walker (or `--walker`)
and the `evaluate` rule's MuJoCo C environment:
- `still`: a zero command all episode, so the object stays where it starts;
- `scripted`: reads the true geometry, walks to the point behind the object on the
  object-goal line, faces the goal and pushes along the line, correcting lateral drift.
  It never tries to turn the object;
- `steering`: the same, pushing beside the object's centre in proportion to the yaw error,
  so the push turns the object toward its goal yaw.
Prints one `failure_modes` row per controller: how often the position and the yaw end
inside the criterion, and how the final yaw error compares with the start's offset; then
the Table II return each controller earns, term by term, under config.yaml's reward. The
scripted pusher shows how much a push through the centre turns the object in this
physics; the steering one, that this walker can turn it where it should go.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import torch

from quadpush import rule_params
from quadpush.benchmarks.reward_replay import StepLog, record_rollout, replay
from quadpush.config import load_config
from quadpush.envs.pushing import PushingEnv
from quadpush.envs.rotations import wrap_angle
from quadpush.evaluation.pushing_eval import shipped_walker, walker_env
from quadpush.objects.variants import sample_variant_table
from quadpush.paper.failure_modes import FailureModes, failure_modes, markdown
from quadpush.paper.scoring import Criterion, criterion_named

PUSH_SPEED = 0.5  # [m/s]
STANDOFF = 0.15  # [m] beyond the contact distance, where the robot lines up behind the object
LINE_UP = 0.35  # [m] from the standoff point: close enough to push
LATERAL_TOLERANCE = 0.12  # [m] off the object-goal line: still pushing
ARRIVED = 0.08  # [m] object this close to the goal: stop
# Slowest approach command. Slowing in proportion to the gap, a robot could stall short of
# the push line with its body against the object (one Go1 cuboid: a 0.15 m/s command, no
# motion for its last 14 s); with the floor, 8 instead of 12 of 128 Go1 ID cuboids end more
# than 0.5 m from their goal under the centre-line pusher (docs/benchmarks.md).
MIN_APPROACH_SPEED = 0.3  # [m/s]
# Steering defaults: contact offset per radian of yaw error, and its cap. Picked on 64 Go1 ID
# cuboids with --steer-gain/--steer-cap among gains 0.3-4 m/rad and caps 0.1-0.3 m
# (docs/benchmarks.md, "Reference pushers").
STEER_GAIN = 2.0  # [m/rad]
STEER_CAP = 0.2  # [m]
CONTROLLERS = ("still", "scripted", "steering")


def scripted_command(env: PushingEnv, steer_gain: float = 0.0, steer_cap: float = STEER_CAP) -> torch.Tensor:
    """(N, 3) body-frame [vx, vy, wz]: walk to the point behind the object on the goal line,
    face the goal, then push along the line while correcting lateral drift.

    With `steer_gain` > 0 the robot pushes beside the object's centre instead, by
    -steer_gain * yaw error (at most steer_cap): a push right of the centre turns the
    object counter-clockwise, so the object turns toward its goal yaw on the way."""
    geo = env.geo
    line = geo.goal_xy - geo.object_xy
    line = line / line.norm(dim=-1, keepdim=True).clamp(min=1e-6)
    normal = torch.stack([-line[:, 1], line[:, 0]], -1)  # left of the push direction
    offset = (-steer_gain * geo.yaw_error).clamp(-steer_cap, steer_cap)
    contact = geo.object_xy + offset[:, None] * normal
    standoff = contact - line * (env.contact_distance[:, None] + STANDOFF)
    to_standoff = standoff - geo.robot_xy
    gap = to_standoff.norm(dim=-1)
    relative = geo.robot_xy - contact
    lateral = (relative * normal).sum(-1)
    pushing = ((relative * line).sum(-1) < 0) & (lateral.abs() < LATERAL_TOLERANCE) & (gap < LINE_UP)
    approach = to_standoff / gap[:, None].clamp(min=1e-6) * gap.clamp(MIN_APPROACH_SPEED, 0.6)[:, None]
    push = PUSH_SPEED * line - 2.0 * lateral[:, None] * normal
    world = torch.where(pushing[:, None], push, approach)
    world = torch.where((geo.d_bg < ARRIVED)[:, None], torch.zeros_like(world), world)
    cos, sin = torch.cos(geo.robot_yaw), torch.sin(geo.robot_yaw)
    heading_error = wrap_angle(torch.atan2(line[:, 1], line[:, 0]) - geo.robot_yaw)
    return torch.stack([cos * world[:, 0] + sin * world[:, 1], -sin * world[:, 0] + cos * world[:, 1],
                        1.5 * heading_error], -1)


def suite_env(config: dict, robot: str, suite: str, family: str, episodes: int, threads: int, seed: int = 0,
              walker: str | None = None) -> PushingEnv:
    """The `evaluate` rule's MuJoCo C environment on `episodes` sampled rows of (suite, family),
    one per world, with its reward, on `walker` (a policy.pt; default the robot's shipped walker)."""
    rows = sample_variant_table(config["objects"], robot, suite, family, episodes, seed)
    return walker_env(robot, rows, {}, walker or shipped_walker(robot), rule_params.scored_evaluation_params(config, robot),
                      threads)


def controller_records(config: dict, robot: str, suite: str, family: str, episodes: int, controller: str,
                       threads: int, seed: int = 0, steer_gain: float = STEER_GAIN,
                       steer_cap: float = STEER_CAP, walker: str | None = None) -> tuple[list[dict], StepLog]:
    """Records and the reward's step log (`reward_replay.record_rollout`) of `episodes`
    sampled rows of (suite, family), one per world, on `walker` (a policy.pt; default the
    robot's shipped walker); the steer settings apply to `steering` only."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; choose from {CONTROLLERS}")
    env = suite_env(config, robot, suite, family, episodes, threads, seed, walker)
    still = torch.zeros(episodes, 3)
    gain = steer_gain if controller == "steering" else 0.0
    return record_rollout(env, lambda obs: still if controller == "still" else scripted_command(env, gain, steer_cap))


def add_suite_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the benchmarks that roll these controllers out: which rows, how many,
    scored under which criterion, the steering cap and the MuJoCo threads."""
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--suite", default="id", choices=["id", "ood_geometry", "ood_physics"])
    parser.add_argument("--family", default="cuboid", choices=["cuboid", "cylinder"])
    parser.add_argument("--episodes", type=int, default=64)
    parser.add_argument("--criterion", default="C1", help="a criterion of config.yaml's evaluation.criteria")
    parser.add_argument("--steer-cap", type=float, default=STEER_CAP, help="[m] largest steering contact offset")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--walker", help="walker policy.pt (default: the robot's shipped walker)")


def parse_suite_arguments(parser: argparse.ArgumentParser,
                          argv: Sequence[str] | None) -> tuple[argparse.Namespace, dict, Criterion]:
    """The parsed arguments, the config they name and its criterion (a usage error if the
    config has no such criterion); torch on one thread, as the rollouts are MuJoCo's."""
    args = parser.parse_args(argv)
    config = load_config(args.config)
    try:
        criterion = criterion_named(config["evaluation"], args.criterion)
    except ValueError as error:
        parser.error(str(error))
    torch.set_num_threads(1)
    return args, config, criterion


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_suite_arguments(parser)
    parser.add_argument("--steer-gain", type=float, default=STEER_GAIN, help="[m/rad] steering contact offset")
    parser.add_argument("--controllers", nargs="+", default=list(CONTROLLERS), choices=CONTROLLERS)
    args, config, criterion = parse_suite_arguments(parser, argv)
    rows: list[FailureModes] = []
    reward_rows: list[str] = []
    for controller in args.controllers:
        records, log = controller_records(config, args.robot, args.suite, args.family, args.episodes, controller,
                                          args.threads, steer_gain=args.steer_gain, steer_cap=args.steer_cap,
                                          walker=args.walker)
        sums = replay(log, config["pushing"])
        rows.append(failure_modes(f"{args.robot}/{controller}/{args.suite}/{args.family}", records, criterion))
        names = ["return", *(name for name in sums if name != "return")]
        reward_rows.append(f"| {controller} | " + " | ".join(f"{sums[name].mean():.1f}" for name in names) + " |")
    print(markdown(rows, criterion))
    print("\nEpisode sums of the reward terms, mean over episodes:\n")
    print("| controller | " + " | ".join(names) + " |")
    print("|" + " --- |" * (len(names) + 1))
    print("\n".join(reward_rows))


if __name__ == "__main__":
    main()
