"""A run's checkpoints scored on Table III's ID cells: when did it pass the paper, after how long?

    python -m quadpush.benchmarks.checkpoint_scores anymal_c teacher DIR/train \\
        --walker assets/pretrained/anymal_c/walker/policy.pt --metrics DIR/metrics.csv --every 25

Each checkpoint `model_<K>.pt` in the folder whose K is a multiple of `--every`, and the
newest, is written as its deterministic policy (what `quadpush export-policy` writes) and
rolled out on the first `--rows` ID rows of each family, as `quadpush.benchmarks.eval_cell`
and the evaluate rule roll them (MuJoCo C). Prints one markdown row a checkpoint: its
iteration, the minutes of training up to it (with `--metrics`, the run's metrics.csv
covering every iteration up to them: `quadpush.benchmarks.training_time`, the iterations
named by `--compiled-at` counted at the median), C1 and C2 of each family, and whether all
four are at least the paper's (Table III's privileged policy). `--stop-above-paper` stops
after the first checkpoint that is, for a run that only needs its crossing found. A 500-row
cell takes minutes on one CPU thread: choose `--every` to bound how many are scored. A run
under `--max-minutes` also checkpoints at the end of each chunk (its first iteration plus
multiples of `save_interval`), which `--every` 25 skips unless they fall on multiples.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from quadpush import rule_params
from quadpush.benchmarks.training_time import training_time
from quadpush.benchmarks.training_windows import Run, load_run, report_missing
from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import cell_env, rollout_rows
from quadpush.objects.families import PRIMITIVE_FAMILIES
from quadpush.objects.variants import sample_variant_table
from quadpush.paper.scoring import criteria_from_config, successes
from quadpush.paper.table3 import PAPER
from quadpush.training.checkpoints import checkpoints_by_iteration
from quadpush.training.pushing import export_checkpoint


@dataclass(frozen=True)
class CheckpointScore:
    iteration: int
    minutes: float | None  # training time up to and with this iteration; None without metrics
    rates: Mapping[tuple[str, str], float]  # (family, criterion) -> success [%]

    @property
    def above_paper(self) -> bool:
        """At least (>=) the paper's ID success on every family and criterion it reports."""
        return all(self.rates[family, criterion] >= paper
                   for (suite, family), by_criterion in PAPER.items() if suite == "id"
                   for criterion, paper in by_criterion.items())


def selected_checkpoints(log_dir: str | Path, every: int) -> list[tuple[int, Path]]:
    """(iteration, path) of the checkpoints whose iteration is a multiple of `every`, and
    the newest, oldest first."""
    found = checkpoints_by_iteration(log_dir)
    return sorted((it, path) for n, (it, path) in enumerate(found) if n == 0 or it % every == 0)


def id_success(config: dict, robot: str, policy: str, policy_path: str | Path, walker: str | Path, rows: int,
               threads: int) -> dict[tuple[str, str], float]:
    """(family, criterion) -> success [%] of one exported policy on the first `rows` ID rows."""
    cfg = rule_params.evaluation_params(config, robot)
    criteria = criteria_from_config(config["evaluation"])
    rates = {}
    for family in PRIMITIVE_FAMILIES:
        table = sample_variant_table(config["objects"], robot, "id", family, rows, config["simulation"]["seed"])
        env, act = cell_env(robot, table, {}, walker, policy, policy_path, cfg, threads)
        records, _, _ = rollout_rows(env, act)
        for criterion in criteria:
            rates[family, criterion.name] = 100.0 * successes(records, criterion) / len(records)
    return rates


def score_checkpoint(config: dict, robot: str, policy: str, checkpoint: Path, iteration: int, walker: str | Path,
                     rows: int, threads: int, minutes: float | None) -> CheckpointScore:
    with tempfile.TemporaryDirectory() as tmp:
        exported = Path(tmp) / "policy.pt"
        with contextlib.redirect_stdout(sys.stderr):  # rsl-rl prints its models: keep stdout the table
            export_checkpoint(robot, policy, walker, rule_params.pushing_params(config, robot), checkpoint, exported)
        rates = id_success(config, robot, policy, exported, walker, rows, threads)
    return CheckpointScore(iteration, minutes, rates)


def minutes_up_to(metrics: Run, iteration: int, compiled_at: Sequence[int] | None) -> float:
    """Minutes of training over iterations 0..`iteration`, `compiled_at` counted at the median."""
    return training_time(metrics, last=iteration, compiled_at=compiled_at).without_compile_s / 60


def first_timed_iteration(metrics: Run) -> int | None:
    """The first iteration `training_time` counts (None if none): the minutes up to a
    checkpoint are a whole run's only when it is 0."""
    try:
        return training_time(metrics).first
    except ValueError:
        return None


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {value}")
    return value


def table_row(score: CheckpointScore) -> str:
    minutes = "" if score.minutes is None else f"{score.minutes:.1f}"
    families = " | ".join(" / ".join(f"{score.rates[family, c]:.1f}%" for c in ("C1", "C2"))
                          for family in PRIMITIVE_FAMILIES)
    return f"| {score.iteration} | {minutes} | {families} | {'yes' if score.above_paper else 'no'} |"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("robot")
    parser.add_argument("policy", choices=["teacher", "student"])
    parser.add_argument("log_dir", help="the run's training folder (its model_<K>.pt files)")
    parser.add_argument("--walker", required=True, help="the walker the run trained on")
    parser.add_argument("--every", type=_positive, default=25, help="score checkpoints at multiples of this iteration")
    parser.add_argument("--rows", type=int, default=500, help="ID rows a family (Table III: 500)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--metrics", help="the run's metrics.csv (or event folder), for the minutes column")
    parser.add_argument("--compiled-at", type=int, action="append", metavar="ITERATION",
                        help="repeatable; iterations that compiled kernels (default: the run's first)")
    parser.add_argument("--stop-above-paper", action="store_true",
                        help="stop at the first checkpoint at or above the paper on all four rates")
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override config.yaml")
    args = parser.parse_args(argv)
    if report_missing([p for p in (args.log_dir, args.walker, args.metrics) if p]):
        return 3
    found = selected_checkpoints(args.log_dir, args.every)
    if not found:
        print(f"no model_<iteration>.pt in {args.log_dir}", file=sys.stderr)
        return 1
    config = apply_overrides(load_config(args.config), args.set)
    metrics = load_run(args.metrics) if args.metrics else None
    if metrics is not None and (first := first_timed_iteration(metrics)) != 0:
        timed = "no iteration" if first is None else f"the iterations from {first}"
        print(f"{args.metrics} times {timed}, not from 0: give the whole run's metrics "
              "(a resumed run's rows appended to the earlier parts')", file=sys.stderr)
        return 1
    print("| iteration | minutes of training | " + " | ".join(f"{f} C1 / C2" for f in PRIMITIVE_FAMILIES)
          + " | above the paper |")
    print("| --- |" + " --- |" * (2 + len(PRIMITIVE_FAMILIES)))
    for iteration, path in found:
        minutes = None if metrics is None else minutes_up_to(metrics, iteration, args.compiled_at)
        score = score_checkpoint(config, args.robot, args.policy, path, iteration, args.walker, args.rows,
                                 args.threads, minutes)
        print(table_row(score), flush=True)
        if args.stop_above_paper and score.above_paper:
            break
    return 0


if __name__ == "__main__":
    sys.exit(main())
