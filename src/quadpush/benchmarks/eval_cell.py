"""Wall time of one evaluation cell on the CPU backend, the unit Table III's cost is made of.

    python -m quadpush.benchmarks.eval_cell --robot go1 --family cuboid --rows 500 --threads 2
    python -m quadpush.benchmarks.eval_cell --robot go1 --policy teacher assets/pretrained/go1/teacher/policy.pt \
        --threads 1 --records DIR
    python -m quadpush.benchmarks.eval_cell --robot go1 --policy teacher assets/pretrained/go1/teacher/policy.pt \
        --threads 1 --records DIR --set simulation.solver_iterations=10

Rolls `--rows` ID variants out exactly as the `evaluate` rule does (quadpush.evaluation.
pushing_eval). Without `--policy` the high-level command is a constant forward push, so
cells of robots without a shipped pushing policy can be timed too; the robot's shipped
walker is used either way. Prints the cell's seconds, episodes that ended early, and the
physics share of the time; with `--policy`, also its successes under each of config.yaml's
criteria, so a candidate policy can be scored on Table III's ID rows before it ships.
`--records DIR` writes the episodes to DIR/<robot>/<kind>/id/<family>/records.csv, the
layout `python -m quadpush.paper.failure_modes DIR` reads. `--set KEY=VALUE` overrides
config.yaml as the CLI's does, so a cell can be scored under other physics too (compare
the records row by row with `python -m quadpush.paper.paired`).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Mapping, Sequence
from pathlib import Path

import torch

from quadpush import rule_params
from quadpush.benchmarks.sim_throughput import accumulate_seconds
from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import load_policy, rollout_rows, shipped_walker, walker_env, write_records
from quadpush.objects.variants import sample_variant_table
from quadpush.paper.scoring import Criterion, criteria_from_config, successes
from quadpush.training.session import torch_threads


def success_summary(records: Sequence[Mapping], criteria: Sequence[Criterion]) -> str:
    """'C1 267/500 (53.4%), C2 ...': the cell's successes as Table III counts them."""
    counts = [(c.name, successes(records, c)) for c in criteria]
    return ", ".join(f"{name} {n}/{len(records)} ({100 * n / len(records):.1f}%)" for name, n in counts)


def cell_records_path(out_dir: str | Path, robot: str, kind: str, family: str) -> Path:
    """Where an ID cell's records go under `out_dir`, in the evaluate rule's layout."""
    return Path(out_dir) / robot / kind / "id" / family / "records.csv"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--family", default="cuboid", choices=["cuboid", "cylinder"])
    parser.add_argument("--rows", type=int, default=500)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--walker", help="walker policy.pt (default: the robot's shipped walker)")
    parser.add_argument("--policy", nargs=2, metavar=("KIND", "PATH"), help="teacher|student and its policy.pt")
    parser.add_argument("--records", metavar="DIR", help="write the episodes under DIR (with --policy)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override config.yaml")
    args = parser.parse_args()
    if args.records and not args.policy:
        parser.error("--records needs --policy")
    config = apply_overrides(load_config(args.config), args.set)
    cfg = rule_params.evaluation_params(config, args.robot)
    torch_threads("mujoco", args.threads)
    rows = sample_variant_table(config["objects"], args.robot, "id", args.family, args.rows, config["simulation"]["seed"])
    began = time.perf_counter()
    env = walker_env(args.robot, rows, {}, args.walker or shipped_walker(args.robot), cfg, args.threads)
    built = time.perf_counter() - began
    if args.policy:
        policy = load_policy(args.policy[0], args.policy[1], env.device)
    else:
        forward = torch.tensor([[0.5, 0.0, 0.0]]).expand(len(rows), 3)
        policy = lambda obs: forward  # noqa: E731
    seconds: dict[str, float] = {}
    accumulate_seconds(env.backend, "step", seconds, "physics")
    start = time.perf_counter()
    records, _, _ = rollout_rows(env, policy)
    rollout = time.perf_counter() - start
    early = sum(r["early_termination"] for r in records)
    print(f"| {args.robot} | {args.family} | {len(rows)} | {args.policy[0] if args.policy else 'constant push'} "
          f"| {args.threads} | {built:.1f} | {rollout:.1f} | {early} | {seconds['physics'] / rollout:.0%} |")
    if args.policy:
        print(success_summary(records, criteria_from_config(config["evaluation"])))
    if args.records:
        path = cell_records_path(args.records, args.robot, args.policy[0], args.family)
        write_records(records, path)
        print(f"records: {path}")


if __name__ == "__main__":
    main()
