"""Training runs side by side: window means of their per-iteration metrics, and a takeoff check.

    python -m quadpush.benchmarks.training_windows assets/pretrained/go1/teacher/metrics.csv DIR/train
    python -m quadpush.benchmarks.training_windows DIR/train --takeoff 250:1.3

Each run is a metrics.csv (what a finished `train-policy` writes) or a training log folder
(its TensorBoard event files, readable while the run is going). Prints one markdown row per
window of `--window` iterations with each run's mean of every `--column`, runs separated by
" / ": the tables of docs/training_log.md. Iterations count only where every run logged the
column, so the runs' means cover the same iterations.

`--takeoff ITERATION:METRES` asks whether a pushing policy has left the standing-still
plateau: the mean final object-goal distance over the window before ITERATION must be
below METRES (docs/training_log.md: a run that never learned to push in 280 iterations
was at 1.34 m over iterations 225-249, while one that learned late, from about iteration
190, was at 1.30 m over 125-149 and 1.13 m over 200-224). Exits 1 if a run has not, 2 if it
has not logged that far yet, so a driver script can stop and reseed; 3 if a run's file or
folder does not exist.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from quadpush.training.metrics import scalars

Run = Mapping[str, Mapping[int, float]]  # column -> {iteration: value}

DEFAULT_COLUMNS = (
    "task/final_position_error", "task/final_yaw_error", "task/success_C1", "Train/mean_reward",
)
POSITION_COLUMN = "task/final_position_error"


def load_run(path: str | Path) -> Run:
    """A run's metrics from its metrics.csv or its folder of event files; empty cells are dropped."""
    path = Path(path)
    if path.is_dir():
        return scalars(path)
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    columns = [c for c in (rows[0] if rows else {}) if c != "iteration"]
    return {c: {int(r["iteration"]): float(r[c]) for r in rows if r[c] != ""} for c in columns}


def report_missing(paths: Sequence[str]) -> bool:
    """Whether any run's metrics.csv or folder is missing; names those on stderr."""
    missing = [path for path in paths if not Path(path).exists()]
    if missing:
        print(f"no such metrics.csv or training folder: {', '.join(missing)}", file=sys.stderr)
    return bool(missing)


def window_means(runs: Sequence[Run], column: str, first: int, last: int) -> tuple[list[int], list[float]]:
    """The iterations in [first, last] that every run logged `column` at, and each run's mean over them."""
    shared = sorted(set.intersection(*(set(run.get(column, {})) for run in runs)) & set(range(first, last + 1)))
    if not shared:
        return [], [math.nan] * len(runs)
    return shared, [sum(run[column][i] for i in shared) / len(shared) for run in runs]


def window_table(runs: Sequence[Run], columns: Sequence[str], window: int) -> list[str]:
    """Markdown rows: iteration range, then each column's means across runs."""
    last = max((max(run[c]) for run in runs for c in columns if run.get(c)), default=-1)
    lines = ["| iterations | " + " | ".join(columns) + " |", "| --- |" + " --- |" * len(columns)]
    for start in range(0, last + 1, window):
        cells, logged = [], []
        for column in columns:
            shared, means = window_means(runs, column, start, start + window - 1)
            logged += shared
            cells.append(" / ".join(_format(column, m) for m in means))
        if logged:
            lines.append(f"| {min(logged)}-{max(logged)} | " + " | ".join(cells) + " |")
    return lines


def _format(column: str, value: float) -> str:
    """Success rates as percentages (as docs/training_log.md's tables print them), the rest to 3 digits."""
    return f"{100 * value:.1f}%" if "success" in column else f"{value:.3g}"


def takeoff_window(iteration: int, window: int) -> tuple[int, int]:
    """The `window` iterations before `iteration`, first and last: a run of `iteration`
    iterations ends at `iteration` - 1."""
    return iteration - window, iteration - 1


def took_off(run: Run, iteration: int, metres: float, window: int) -> bool | None:
    """Whether the final-position-error mean over `takeoff_window` is below `metres`; None
    if the run has not logged that far yet."""
    first, last = takeoff_window(iteration, window)
    errors = run.get(POSITION_COLUMN, {})
    if not errors or max(errors) < last:
        return None
    _, (mean,) = window_means([run], POSITION_COLUMN, first, last)
    return mean < metres


def parse_takeoff(text: str) -> tuple[int, float]:
    iteration, sep, metres = text.partition(":")
    if not sep:
        raise argparse.ArgumentTypeError(f"--takeoff {text!r}: expected ITERATION:METRES, e.g. 250:1.3")
    return int(iteration), float(metres)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", nargs="+", help="metrics.csv files or training log folders")
    parser.add_argument("--window", type=int, default=25)
    parser.add_argument("--column", action="append", dest="columns",
                        help=f"repeatable; default: those of {', '.join(DEFAULT_COLUMNS)} logged")
    parser.add_argument("--takeoff", type=parse_takeoff, metavar="ITERATION:METRES")
    args = parser.parse_args(argv)
    if report_missing(args.runs):
        return 3
    runs = [load_run(path) for path in args.runs]
    columns = args.columns or [c for c in DEFAULT_COLUMNS if any(c in run for run in runs)]
    print("\n".join(window_table(runs, columns, args.window)))
    if args.takeoff is None:
        return 0
    iteration, metres = args.takeoff
    verdicts = [took_off(run, iteration, metres, args.window) for run in runs]
    first, last = takeoff_window(iteration, args.window)
    for path, verdict in zip(args.runs, verdicts, strict=True):
        state = {True: "took off", False: "still on the plateau", None: "not logged that far"}[verdict]
        print(f"{path}: {state} (final position error over iterations {first}-{last}, threshold {metres} m)")
    if None in verdicts:
        return 2
    return 0 if all(verdicts) else 1


if __name__ == "__main__":
    sys.exit(main())
