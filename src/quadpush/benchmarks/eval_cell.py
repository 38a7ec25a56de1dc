"""Wall time of one evaluation cell on the CPU backend, the unit Table III's cost is made of.

    python -m quadpush.benchmarks.eval_cell --robot go1 --family cuboid --rows 500 --threads 2
    python -m quadpush.benchmarks.eval_cell --robot go1 --policy teacher assets/pretrained/go1/teacher/policy.pt

Rolls `--rows` ID variants out exactly as the `evaluate` rule does (quadpush.evaluation.
pushing_eval). Without `--policy` the high-level command is a constant forward push, so
cells of robots without a shipped pushing policy can be timed too; the robot's shipped
walker is used either way. Prints the cell's seconds, episodes that ended early, and the
physics share of the time.
"""

from __future__ import annotations

import argparse
import time
import torch

from quadpush import rule_params
from quadpush.benchmarks.sim_throughput import accumulate_seconds
from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import load_policy, rollout_rows, shipped_walker, walker_env
from quadpush.objects.variants import sample_variant_table
from quadpush.training.session import torch_threads

def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--family", default="cuboid", choices=["cuboid", "cylinder"])
    parser.add_argument("--rows", type=int, default=500)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--walker", help="walker policy.pt (default: the robot's shipped walker)")
    parser.add_argument("--policy", nargs=2, metavar=("KIND", "PATH"), help="teacher|student and its policy.pt")
    args = parser.parse_args()
    config = load_config(args.config)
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


if __name__ == "__main__":
    main()
