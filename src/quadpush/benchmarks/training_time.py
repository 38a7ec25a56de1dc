"""A run's training time from its metrics.csv: the sum of its iterations' collection and update times.

    python -m quadpush.benchmarks.training_time assets/pretrained/go1/teacher/metrics.csv
    python -m quadpush.benchmarks.training_time DIR/metrics.csv --last 591 --compiled-at 0

The first iteration on a machine without Warp's kernel cache also compiles the kernels
(278.5 s for Go1's paper-scale teacher on an H100; README, "Training on a GPU, a cluster,
several GPUs"); a run on a filled kernel cache, or on the CPU, does not.
The time "without the compile" counts each `--compiled-at` iteration (default: the run's
first) at the run's median iteration time instead, which is how docs/training_log.md
reports the 30-minute target. Excluded: environment setup and checkpoint writes, which
train-policy.log's "trained N iterations in S s" lines include.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from collections.abc import Sequence
from dataclasses import dataclass

from quadpush.benchmarks.training_windows import Run, load_run, report_missing

COLLECTION = "Perf/collection_time"
UPDATE = "Perf/learning_time"


@dataclass(frozen=True)
class TrainingTime:
    first: int
    last: int
    collection_s: float
    update_s: float
    median_iteration_s: float
    compiled_at: tuple[int, ...]
    without_compile_s: float

    @property
    def total_s(self) -> float:
        return self.collection_s + self.update_s


def training_time(run: Run, first: int | None = None, last: int | None = None,
                  compiled_at: Sequence[int] | None = None) -> TrainingTime:
    """Sums over the iterations in [first, last] that logged both times; `compiled_at`
    (default: the first such iteration) are counted at the median iteration time."""
    collection, update = run.get(COLLECTION, {}), run.get(UPDATE, {})
    iterations = sorted(i for i in set(collection) & set(update)
                        if (first is None or i >= first) and (last is None or i <= last))
    if not iterations:
        raise ValueError(f"no iteration in range logged both {COLLECTION} and {UPDATE}")
    per_iteration = {i: collection[i] + update[i] for i in iterations}
    median = statistics.median(per_iteration.values())
    compiled = tuple(iterations[:1] if compiled_at is None else (i for i in compiled_at if i in per_iteration))
    without = sum(median if i in compiled else t for i, t in per_iteration.items())
    return TrainingTime(iterations[0], iterations[-1], sum(collection[i] for i in iterations),
                        sum(update[i] for i in iterations), median, compiled, without)


def table(paths: Sequence[str], times: Sequence[TrainingTime]) -> list[str]:
    lines = ["| run | iterations | collection [s] | update [s] | total [s] | median iteration [s] "
             "| counted at the median | without the compile [s] | [min] |",
             "| --- |" + " --- |" * 8]
    for path, t in zip(paths, times, strict=True):
        compiled = ", ".join(map(str, t.compiled_at)) or "none"
        lines.append(f"| {path} | {t.first}-{t.last} | {t.collection_s:.1f} | {t.update_s:.1f} | {t.total_s:.1f} "
                     f"| {t.median_iteration_s:.2f} | {compiled} | {t.without_compile_s:.1f} "
                     f"| {t.without_compile_s / 60:.1f} |")
    return lines


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="metrics.csv files or training log folders")
    parser.add_argument("--first", type=int, help="first iteration counted (default: the first logged)")
    parser.add_argument("--last", type=int, help="last iteration counted (default: the last logged)")
    parser.add_argument("--compiled-at", type=int, action="append", metavar="ITERATION",
                        help="repeatable; iterations that compiled kernels (default: the first counted)")
    args = parser.parse_args(argv)
    if report_missing(args.runs):
        return 3
    try:
        times = [training_time(load_run(path), args.first, args.last, args.compiled_at) for path in args.runs]
    except ValueError as error:
        print(error, file=sys.stderr)
        return 1
    print("\n".join(table(args.runs, times)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
