"""Why episodes miss a criterion: position and yaw scored apart, from evaluation records.

Table III counts an episode as a success only when both the final position error and the
final yaw error are inside the tolerance. This splits the two: for each evaluated cell,
how many episodes end with the position inside, how many with the yaw inside, and how the
yaw error at the end compares with the yaw offset the episode started with (goal yaw
minus the object's initial yaw, from the variant columns of the record).

    python -m quadpush.paper.failure_modes results/eval --criterion C1
"""

from __future__ import annotations

import argparse
import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import read_records
from quadpush.paper.scoring import Criterion, criterion_named, succeeded


@dataclass(frozen=True)
class FailureModes:
    """Percentages over one cell's episodes; yaw angles in degrees."""

    cell: str
    episodes: int
    success: float
    position_inside: float
    yaw_inside: float
    early_terminations: float
    initial_yaw_offset_median: float
    final_yaw_error_median: float
    yaw_error_grew: float


def initial_yaw_offset(record: Mapping) -> float:
    """|goal yaw - initial object yaw|, wrapped to [0, pi]."""
    return abs(math.remainder(record["goal_yaw"] - record["yaw"], math.tau))


def failure_modes(cell: str, records: Sequence[Mapping], criterion: Criterion) -> FailureModes:
    """Each half is scored by the success rule with the other tolerance lifted, so an
    episode that ended early counts for neither, as in Table III."""
    position_only = Criterion(criterion.name, criterion.position, math.inf)
    yaw_only = Criterion(criterion.name, math.inf, criterion.yaw_deg)
    n = len(records)

    def percent(count: int) -> float:
        return 100.0 * count / n

    return FailureModes(
        cell=cell,
        episodes=n,
        success=percent(sum(succeeded(r, criterion) for r in records)),
        position_inside=percent(sum(succeeded(r, position_only) for r in records)),
        yaw_inside=percent(sum(succeeded(r, yaw_only) for r in records)),
        early_terminations=percent(sum(bool(r["early_termination"]) for r in records)),
        initial_yaw_offset_median=math.degrees(statistics.median(initial_yaw_offset(r) for r in records)),
        final_yaw_error_median=math.degrees(statistics.median(r["final_yaw_error"] for r in records)),
        yaw_error_grew=percent(sum(r["final_yaw_error"] > initial_yaw_offset(r) for r in records)),
    )


def cell_files(eval_dir: str | Path) -> list[Path]:
    """records.csv of every cell under `eval_dir` (<robot>/<policy>/<suite>/<family>/)."""
    return sorted(Path(eval_dir).glob("*/*/*/*/records.csv"))


def markdown(rows: Sequence[FailureModes], criterion: Criterion) -> str:
    tol = f"{100 * criterion.position:.0f} cm, {criterion.yaw_deg:.0f} deg"
    header = ["cell", "episodes", f"{criterion.name} ({tol})", "position inside", "yaw inside",
              "early terminations", "initial yaw offset, median", "final yaw error, median", "yaw error grew"]
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    for r in rows:
        lines.append(f"| {r.cell} | {r.episodes} | {r.success:.1f}% | {r.position_inside:.1f}% | {r.yaw_inside:.1f}% "
                     f"| {r.early_terminations:.1f}% | {r.initial_yaw_offset_median:.1f} deg "
                     f"| {r.final_yaw_error_median:.1f} deg | {r.yaw_error_grew:.1f}% |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("eval_dir", type=Path, help="the evaluate stage's output folder, e.g. results/eval")
    parser.add_argument("--criterion", default="C1", help="a criterion of config.yaml's evaluation.criteria")
    parser.add_argument("--config", type=Path, default=Path("config.yaml"))
    args = parser.parse_args(argv)
    try:
        criterion = criterion_named(load_config(args.config)["evaluation"], args.criterion)
    except ValueError as error:
        parser.error(str(error))
    files = cell_files(args.eval_dir)
    if not files:
        parser.error(f"no <robot>/<policy>/<suite>/<family>/records.csv under {args.eval_dir}")
    rows = [failure_modes("/".join(f.parent.relative_to(args.eval_dir).parts), read_records(f), criterion)
            for f in files]
    print(markdown(rows, criterion))


if __name__ == "__main__":
    main()
