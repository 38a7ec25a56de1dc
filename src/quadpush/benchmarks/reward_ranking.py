"""Does a reward rank controllers as their success does? One rollout per controller,
scored under config.yaml's reward and under variants of it.

    python -m quadpush.benchmarks.reward_ranking --robot go1 --family cuboid --episodes 128 \\
        --gains 0.5 1 2 --variant extrinsic_yaw_length=0

The controllers are `reference_pushers`': standing still, the centre-line pusher and the
steering pusher at each of `--gains`. Each is rolled out once (`reward_replay`) and its
first episodes replayed under every reward. Prints per controller its C1, position and yaw
inside, and mean return under each reward; then, per reward, how many of the controller
pairs that differ in success it orders the same way. PPO climbs the return, so a reward
that prefers a pusher with less success steers the policy away from success.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from itertools import combinations

from quadpush.benchmarks.reference_pushers import add_suite_arguments, controller_records, parse_suite_arguments
from quadpush.benchmarks.reward_replay import replay
from quadpush.cli import apply_overrides
from quadpush.paper.failure_modes import FailureModes, failure_modes
from quadpush.paper.scoring import Criterion


def variant_config(config: dict, text: str) -> dict:
    """`config` with the reward weights or constants of 'name=value[,name=value...]'
    replaced, through the CLI's `--set` (so it is validated like any config)."""
    pushing = config["pushing"]
    assignments = []
    for assignment in text.split(","):
        name, sep, value = (part.strip() for part in assignment.partition("="))
        section = next((s for s in ("reward_weights", "reward_constants") if name in pushing[s]), None)
        if not sep or section is None:
            raise ValueError(f"variant {text!r}: expected name=value[,name=value...], each name a "
                             "pushing.reward_weights or pushing.reward_constants key")
        assignments.append(f"pushing.{section}.{name}={value}")
    return apply_overrides(config, assignments)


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
    args, config, criterion = parse_suite_arguments(parser, argv)
    try:
        rewards = {args.config: config["pushing"]}
        for text in args.variant:
            rewards[text] = variant_config(config, text)["pushing"]
    except ValueError as error:
        parser.error(str(error))
    labels, modes, logs = [], [], []
    for label, controller, gain in controllers(args.gains):
        records, log = controller_records(config, args.robot, args.suite, args.family, args.episodes, controller,
                                          args.threads, steer_gain=gain, steer_cap=args.steer_cap,
                                          walker=args.walker)
        labels.append(label)
        modes.append(failure_modes(label, records, criterion))
        logs.append(log)
    returns = {name: [float(replay(log, pushing)["return"].mean()) for log in logs]
               for name, pushing in rewards.items()}
    print_tables(f"{args.robot}/{args.suite}/{args.family}", criterion, labels, modes, returns)


def print_tables(title: str, criterion: Criterion, labels: list[str], modes: list[FailureModes],
                 returns: dict[str, list[float]]) -> None:
    names = list(returns)
    print(f"{title}, mean return of the first episodes under each reward:\n")
    print(f"| controller | {criterion.name} | position inside | yaw inside | " + " | ".join(names) + " |")
    print("|" + " --- |" * (4 + len(names)))
    for k, label in enumerate(labels):
        shares = (modes[k].success, modes[k].position_inside, modes[k].yaw_inside)
        print(f"| {label} | " + " | ".join(f"{share:.1f}%" for share in shares) + " | "
              + " | ".join(f"{returns[name][k]:.1f}" for name in names) + " |")
    success = [mode.success for mode in modes]
    best = max(range(len(labels)), key=lambda k: success[k])
    print(f"\n| reward | pairs ordered as {criterion.name} | highest return | its {criterion.name} |")
    print("| --- | --- | --- | --- |")
    for name in names:
        alike, pairs = concordant_pairs(success, returns[name])
        top = max(range(len(labels)), key=lambda k: returns[name][k])
        print(f"| {name} | {alike} of {pairs} | {labels[top]} | {success[top]:.1f}% |")
    print(f"\n(highest {criterion.name}: {labels[best]}, {success[best]:.1f}%)")


if __name__ == "__main__":
    main()
