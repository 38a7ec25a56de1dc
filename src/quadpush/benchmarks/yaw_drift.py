"""When a pushing policy loses the object's yaw: the yaw error over the episode.

    python -m quadpush.benchmarks.yaw_drift --robot go1 --family cuboid --episodes 200
    python -m quadpush.benchmarks.yaw_drift --robot go1 --goal-yaw object --policy teacher PATH

Rolls a policy (default: the robot's shipped teacher) out on the `evaluate` rule's MuJoCo C
environment and prints, at fixed times, the median position error, the median |yaw error|
and the share of running episodes inside the criterion's yaw tolerance; then the cell's
`failure_modes` row. `--goal-yaw object` sets every goal's yaw to the object's initial yaw,
so the task asks for no turn at all: whatever yaw error the episodes end with, the policy's
own pushing put there. Traces stop where an episode ended early.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from quadpush import rule_params
from quadpush.benchmarks.reference_pushers import add_suite_arguments, parse_suite_arguments
from quadpush.evaluation.pushing_eval import load_policy, rollout_rows, shipped_walker, walker_env
from quadpush.objects.variants import ObjectVariant, sample_variant_table
from quadpush.paper.failure_modes import failure_modes, markdown

TIMES_S = (1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0)


def goal_yaw_at_object(rows: Sequence[ObjectVariant]) -> list[ObjectVariant]:
    """The same episodes with each goal's yaw set to the object's initial yaw."""
    return [dataclasses.replace(row, goal_yaw=row.yaw) for row in rows]


def drift_table(traces: np.ndarray, dt: float, yaw_tolerance_deg: float,
                times_s: Sequence[float] = TIMES_S) -> str:
    """Markdown rows from rollout traces (N, T, 2: position [m], |yaw| [rad], NaN once ended)
    at each time in `times_s` within the horizon (the step ending nearest it)."""
    lines = ["| time [s] | episodes running | position error, median [m] | yaw error, median [deg] "
             f"| yaw inside {yaw_tolerance_deg:g} deg |", "|" + " --- |" * 5]
    for t in times_s:
        step = max(1, int(round(t / dt))) - 1
        if step >= traces.shape[1]:
            break
        position, yaw = traces[:, step, 0], np.degrees(traces[:, step, 1])
        running = ~np.isnan(yaw)
        if not running.any():
            break
        lines.append(f"| {(step + 1) * dt:.1f} | {int(running.sum())} | {np.median(position[running]):.2f} "
                     f"| {np.median(yaw[running]):.1f} | {100.0 * np.mean(yaw[running] < yaw_tolerance_deg):.1f}% |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_suite_arguments(parser)
    parser.add_argument("--policy", nargs=2, metavar=("KIND", "PATH"),
                        help="teacher|student and its policy.pt (default: the shipped teacher)")
    parser.add_argument("--goal-yaw", default="table", choices=["table", "object"],
                        help="table: the variant table's goal yaw; object: the object's initial yaw")
    args, config, criterion = parse_suite_arguments(parser, argv)
    kind, path = args.policy or ("teacher", Path("assets/pretrained") / args.robot / "teacher" / "policy.pt")
    rows = sample_variant_table(config["objects"], args.robot, args.suite, args.family, args.episodes,
                                config["simulation"]["seed"])
    if args.goal_yaw == "object":
        rows = goal_yaw_at_object(rows)
    cfg = rule_params.evaluation_params(config, args.robot)
    env = walker_env(args.robot, rows, {}, args.walker or shipped_walker(args.robot), cfg, args.threads)
    records, traces, _ = rollout_rows(env, load_policy(kind, path, env.device))
    print(drift_table(traces, env.dt, criterion.yaw_deg))
    cell = f"{args.robot}/{kind}/{args.suite}/{args.family}, goal yaw: {args.goal_yaw}"
    print()
    print(markdown([failure_modes(cell, records, criterion)], criterion))


if __name__ == "__main__":
    main()
