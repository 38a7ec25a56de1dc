"""Does a reward rank controllers as their success does? One rollout per controller,
scored under config.yaml's reward and under variants of it.

    python -m quadpush.benchmarks.reward_ranking --robot go1 --family cuboid --episodes 128 \\
        --gains 0.5 1 2 --variant extrinsic_yaw_length=1.0

The controllers are `reference_pushers`': standing still, the centre-line pusher and the
steering pusher at each of `--gains`. Each is rolled out once (`reward_replay`) and its
first episodes replayed under every reward. Prints per controller its C1, position and yaw
inside, and mean return under each reward; then, per reward, how many of the controller
pairs that differ in success it orders the same way. PPO climbs the return, so a reward
that prefers a pusher with less success steers the policy away from success.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Sequence
from itertools import combinations

import torch

from quadpush.benchmarks.reference_pushers import add_suite_arguments, controller_records
from quadpush.benchmarks.reward_replay import replay, with_overrides
from quadpush.config import load_config
from quadpush.paper.scoring import Criterion, criterion_named, succeeded


def parse_variant(text: str) -> dict[str, float]:
    """'name=value[,name=value...]' into {name: value}."""
    overrides = {}
    for assignment in text.split(","):
        name, sep, value = assignment.partition("=")
        if not sep or not name.strip():
            raise ValueError(f"variant {text!r}: expected name=value[,name=value...]")
        overrides[name.strip()] = float(value)
    return overrides


def success_shares(records: list[dict], criterion: Criterion) -> tuple[float, float, float]:
    """Shares of the episodes inside `criterion`, inside its position alone, its yaw alone."""
    position_only = dataclasses.replace(criterion, yaw_deg=math.inf)
    yaw_only = dataclasses.replace(criterion, position=math.inf)
    return tuple(sum(succeeded(r, c) for r in records) / len(records) for c in (criterion, position_only, yaw_only))


def concordant_pairs(success: Sequence[float], returns: Sequence[float]) -> tuple[int, int]:
    """(pairs ordered alike by success and return, pairs that differ in success)."""
    pairs = [(i, j) for i, j in combinations(range(len(success)), 2) if success[i] != success[j]]
    alike = sum((success[i] - success[j]) * (returns[i] - returns[j]) > 0 for i, j in pairs)
    return alike, len(pairs)


def controllers(gains: Sequence[float]) -> list[tuple[str, str, float]]:
    """(label, reference_pushers controller, steer gain) for still, scripted and each gain."""
    return [("still", "still", 0.0), ("scripted", "scripted", 0.0),
            *((f"steering {gain:g}", "steering", gain) for gain in gains)]


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_suite_arguments(parser)
    parser.add_argument("--gains", type=float, nargs="+", default=[0.5, 1.0, 2.0],
                        help="[m/rad] steering gains, one controller each")
    parser.add_argument("--variant", action="append", default=[],
                        help="reward weights or constants to change, name=value[,name=value...]; repeatable")
    args = parser.parse_args(argv)
    config = load_config(args.config)
    try:
        criterion = criterion_named(config["evaluation"], args.criterion)
        rewards = {"config.yaml": config["pushing"]}
        for text in args.variant:
            rewards[text] = with_overrides(config["pushing"], parse_variant(text))
    except ValueError as error:
        parser.error(str(error))
    torch.set_num_threads(1)
    labels, shares, logs = [], [], []
    for label, controller, gain in controllers(args.gains):
        records, log = controller_records(config, args.robot, args.suite, args.family, args.episodes, controller,
                                          args.threads, steer_gain=gain, steer_cap=args.steer_cap)
        labels.append(label)
        shares.append(success_shares(records, criterion))
        logs.append(log)
    returns = {name: [float(replay(log, pushing)["return"].mean()) for log in logs]
               for name, pushing in rewards.items()}
    print_tables(f"{args.robot}/{args.suite}/{args.family}", criterion, labels, shares, returns)


def print_tables(title: str, criterion: Criterion, labels: list[str], shares: list[tuple[float, float, float]],
                 returns: dict[str, list[float]]) -> None:
    names = list(returns)
    print(f"{title}, mean return of the first episodes under each reward:\n")
    print(f"| controller | {criterion.name} | position inside | yaw inside | " + " | ".join(names) + " |")
    print("|" + " --- |" * (4 + len(names)))
    for k, label in enumerate(labels):
        print(f"| {label} | " + " | ".join(f"{share:.1%}" for share in shares[k]) + " | "
              + " | ".join(f"{returns[name][k]:.1f}" for name in names) + " |")
    success = [share[0] for share in shares]
    best = max(range(len(labels)), key=lambda k: success[k])
    print(f"\n| reward | pairs ordered as {criterion.name} | highest return | its {criterion.name} |")
    print("| --- | --- | --- | --- |")
    for name in names:
        alike, pairs = concordant_pairs(success, returns[name])
        top = max(range(len(labels)), key=lambda k: returns[name][k])
        print(f"| {name} | {alike} of {pairs} | {labels[top]} | {success[top]:.1%} |")
    print(f"\n(highest {criterion.name}: {labels[best]}, {success[best]:.1%})")


if __name__ == "__main__":
    main()
