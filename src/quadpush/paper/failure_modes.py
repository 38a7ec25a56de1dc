"""Why episodes miss a criterion: position and yaw scored apart, from evaluation records.

Table III counts an episode as a success only when both the final position error and the
final yaw error are inside the tolerance. This splits the two: for each evaluated cell,
how many episodes end with the position inside, how many with the yaw inside, and how the
yaw error at the end compares with the yaw offset the episode started with (goal yaw
minus the object's initial yaw, from the variant columns of the record).

    python -m quadpush.paper.failure_modes results/eval --criterion C1
    python -m quadpush.paper.failure_modes results/eval --cell 'go1/teacher/id/cylinder' --split half_height/radius

`--split COLUMN` (a variant column of the records, or columns joined by `*` and `/`, read
left to right: `half_height/radius`, `friction*half_height/radius`) sorts each
cell's episodes by that value into `--bins` groups of equal size and prints, per group,
the success rate, the share of episodes that ended early and the share that ended by
the robot falling (part of the first): which objects
a policy fails on (docs/training_log.md, "Twenty-second step": Go1's tall cylinders tip).
"""

from __future__ import annotations

import argparse
import fnmatch
import math
import re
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


@dataclass(frozen=True)
class SplitGroup:
    """One group of a cell's episodes, sorted by a variant value; rates in percent."""

    low: float
    high: float
    episodes: int
    success: float
    ended_early: float
    fell: float
    rows: tuple[int, ...]  # the group's indices into the records split


def variant_value(record: Mapping, expression: str) -> float:
    """A record's column ("radius") or a product and quotient of columns, read left to right
    ("half_height/radius", "friction*half_height/radius")."""
    tokens = re.split(r"([*/])", expression)
    names = tokens[::2]
    if not all(names):
        raise ValueError(f"{expression!r}: give a column, or columns joined by * and /, A/B")
    missing = [n for n in names if n not in record]
    if missing:
        raise ValueError(f"no column {missing[0]!r} in the records; they have {sorted(record)}")
    value = float(record[names[0]])
    for operator, name in zip(tokens[1::2], names[1:]):
        value = value * float(record[name]) if operator == "*" else value / float(record[name])
    return value


def split_by(records: Sequence[Mapping], expression: str, criterion: Criterion, bins: int = 4) -> list[SplitGroup]:
    """`records` sorted by `variant_value` into `bins` groups of (nearly) equal size."""
    values = [variant_value(r, expression) for r in records]
    order = sorted(range(len(records)), key=values.__getitem__)
    groups = []
    for i in range(bins):
        rows = tuple(order[i * len(order) // bins:(i + 1) * len(order) // bins])
        if not rows:
            continue
        group, n = [records[row] for row in rows], len(rows)
        groups.append(SplitGroup(
            low=values[rows[0]], high=values[rows[-1]], episodes=n,
            success=100.0 * sum(succeeded(r, criterion) for r in group) / n,
            ended_early=100.0 * sum(bool(r["early_termination"]) for r in group) / n,
            fell=100.0 * sum(bool(r["fell"]) for r in group) / n, rows=rows))
    return groups


def split_markdown(cell: str, groups: Sequence[SplitGroup], expression: str, criterion: Criterion) -> str:
    lines = [f"{cell}, by {expression}:", "",
             f"| {expression} | episodes | {criterion.name} | ended early | ended by a fall |", "|" + " --- |" * 5]
    for g in groups:
        lines.append(f"| {g.low:.3g}-{g.high:.3g} | {g.episodes} | {g.success:.1f}% | {g.ended_early:.1f}% "
                     f"| {g.fell:.1f}% |")
    return "\n".join(lines)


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
    parser.add_argument("--cell", default="*", help="cells to read, a pattern over robot/policy/suite/family")
    parser.add_argument("--split", metavar="COLUMN", help="split each cell by a variant column, or columns joined by * and / (A/B, A*B/C)")
    parser.add_argument("--bins", type=int, default=4, help="groups of --split")
    args = parser.parse_args(argv)
    try:
        criterion = criterion_named(load_config(args.config)["evaluation"], args.criterion)
    except ValueError as error:
        parser.error(str(error))
    cells = {"/".join(f.parent.relative_to(args.eval_dir).parts): f for f in cell_files(args.eval_dir)}
    cells = {name: f for name, f in cells.items() if fnmatch.fnmatch(name, args.cell)}
    if not cells:
        parser.error(f"no <robot>/<policy>/<suite>/<family>/records.csv matching {args.cell!r} under {args.eval_dir}")
    if not args.split:
        print(markdown([failure_modes(name, read_records(f), criterion) for name, f in cells.items()], criterion))
        return
    try:
        tables = [split_markdown(name, split_by(read_records(f), args.split, criterion, args.bins), args.split,
                                 criterion) for name, f in cells.items()]
    except ValueError as error:
        parser.error(str(error))
    print("\n\n".join(tables))


if __name__ == "__main__":
    main()
