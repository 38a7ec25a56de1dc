"""Table III: success rates per robot, policy, suite and family, beside the paper's.

Cells are success percentages over the suite's episodes (500 by default) with 95%
Wilson intervals. The paper reports one (privileged) policy on one robot platform
pipeline; its numbers stand beside our teacher and student for every robot.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadpush.evaluation.pushing_eval import read_records
from quadpush.paper.scoring import Criterion, score, wilson_interval

SUITE_NAMES = {"id": "ID", "ood_geometry": "OOD-Geometry", "ood_physics": "OOD-Physics", "unseen": "Unseen"}
PAPER = {  # Table III of the paper (privileged policy), percent
    ("id", "cuboid"): {"C1": 86.69, "C2": 79.38}, ("id", "cylinder"): {"C1": 82.33, "C2": 79.56},
    ("ood_geometry", "cuboid"): {"C1": 59.20, "C2": 35.40}, ("ood_geometry", "cylinder"): {"C1": 73.50, "C2": 64.50},
    ("ood_physics", "cuboid"): {"C1": 67.50, "C2": 38.12}, ("ood_physics", "cylinder"): {"C1": 51.00, "C2": 47.50},
}


@dataclass(frozen=True)
class CellInput:
    robot: str
    policy: str
    suite: str
    family: str
    records: str
    traces: str


@dataclass(frozen=True)
class Cell:
    robot: str
    policy: str
    suite: str
    family: str
    criterion: str
    episodes: int
    successes: int

    @property
    def rate(self) -> float:
        return 100.0 * self.successes / self.episodes

    @property
    def interval(self) -> tuple[float, float]:
        low, high = wilson_interval(self.successes, self.episodes)
        return 100.0 * low, 100.0 * high

    @property
    def paper(self) -> float | None:
        return PAPER.get((self.suite, self.family), {}).get(self.criterion)


def compute_cells(inputs: Sequence[CellInput], criteria: Sequence[Criterion]) -> tuple[list[Cell], dict[str, list[dict]]]:
    """Cells of the table, and the scored records of every input (keyed by its records path)."""
    cells, scored_by_file = [], {}
    for item in inputs:
        records = read_records(item.records)
        traces = np.load(item.traces)
        scored = score(records, traces["errors"], float(traces["dt"]), criteria)
        scored_by_file[item.records] = scored
        for c in criteria:
            successes = sum(bool(r[f"success_{c.name}"]) for r in scored)
            cells.append(Cell(item.robot, item.policy, item.suite, item.family, c.name, len(scored), successes))
    return cells, scored_by_file


def _fmt(cell: Cell | None, latex: bool = False) -> str:
    if cell is None:
        return "-"
    low, high = cell.interval
    return f"{cell.rate:.1f} [{low:.1f}, {high:.1f}]" if not latex else f"{cell.rate:.1f} \\scriptsize[{low:.1f}, {high:.1f}]"


def _rows(cells: Sequence[Cell], criteria: Sequence[Criterion]) -> tuple[list[str], list[list[str]], list[list[str]]]:
    index = {(c.robot, c.policy, c.suite, c.family, c.criterion): c for c in cells}
    primitive = [s for s in ("id", "ood_geometry", "ood_physics")]
    header = ["robot", "policy", "suite"] + [f"{fam} {c.name}" for fam in ("cuboid", "cylinder") for c in criteria]
    paper_rows = [["paper (IsaacLab)", "privileged", SUITE_NAMES[s]]
                  + [f"{PAPER[(s, fam)][c.name]:.2f}" if c.name in PAPER[(s, fam)] else "-"
                     for fam in ("cuboid", "cylinder") for c in criteria] for s in primitive]
    ours = []
    for robot in dict.fromkeys(c.robot for c in cells):
        for policy in dict.fromkeys(c.policy for c in cells if c.robot == robot):
            for s in primitive:
                cols = [index.get((robot, policy, s, fam, c.name)) for fam in ("cuboid", "cylinder") for c in criteria]
                if any(cols):
                    ours.append([robot, policy, SUITE_NAMES[s], *cols])
    return header, paper_rows, ours


def unseen_rows(cells: Sequence[Cell], criteria: Sequence[Criterion]) -> list[list]:
    index = {(c.robot, c.policy, c.family, c.criterion): c for c in cells if c.suite == "unseen"}
    keys = dict.fromkeys((c.robot, c.policy, c.family) for c in cells if c.suite == "unseen")
    return [[robot, policy, family, *(index.get((robot, policy, family, c.name)) for c in criteria)]
            for robot, policy, family in keys]


def write_table3(cells: Sequence[Cell], criteria: Sequence[Criterion], ranges_note: str, out_md: str | Path,
                 out_tex: str | Path, out_csv: str | Path) -> None:
    header, paper_rows, ours = _rows(cells, criteria)
    crit = ", ".join(f"{c.name} = ({100 * c.position:.0f} cm, {c.yaw_deg:.0f} deg)" for c in criteria)
    episodes = sorted({c.episodes for c in cells})
    lines = ["# Table III: success rates", "",
             f"Success at the episode's end under {crit}; percent over {'/'.join(map(str, episodes))} episodes "
             "per cell, with 95% Wilson intervals. The paper's numbers (one privileged policy, IsaacLab) stand first.",
             "", "| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in paper_rows]
    lines += ["| " + " | ".join(row[:3] + [_fmt(c) for c in row[3:]]) + " |" for row in ours]
    unseen = unseen_rows(cells, criteria)
    if unseen:
        lines += ["", "Unseen geometries (not in the paper's table):", "",
                  "| robot | policy | shape | " + " | ".join(c.name for c in criteria) + " |",
                  "|" + " --- |" * (3 + len(criteria))]
        lines += ["| " + " | ".join(row[:3] + [_fmt(c) for c in row[3:]]) + " |" for row in unseen]
    lines += ["", f"Variant ranges: {ranges_note}", ""]
    Path(out_md).write_text("\n".join(lines))

    tex = ["% Table III, generated by quadpush.paper.table3", "\\begin{tabular}{lll" + "r" * (len(header) - 3) + "}",
           "\\toprule", " & ".join(h.replace("_", "\\_") for h in header) + " \\\\", "\\midrule"]
    tex += [" & ".join(row) + " \\\\" for row in paper_rows]
    tex += ["\\midrule"] + [" & ".join(row[:3] + [_fmt(c, latex=True) for c in row[3:]]).replace("_", "\\_") + " \\\\"
                            for row in ours]
    tex += ["\\bottomrule", "\\end{tabular}", ""]
    Path(out_tex).write_text("\n".join(tex))

    with Path(out_csv).open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["robot", "policy", "suite", "family", "criterion", "episodes", "successes", "rate",
                         "ci_low", "ci_high", "paper_rate"])
        for c in cells:
            low, high = c.interval
            writer.writerow([c.robot, c.policy, c.suite, c.family, c.criterion, c.episodes, c.successes,
                             f"{c.rate:.2f}", f"{low:.2f}", f"{high:.2f}", "" if c.paper is None else c.paper])


def ranges_note(objects_cfg: Mapping) -> str:
    """One line: the variant ranges each suite sampled (Go1 scale; sizes and masses scaled per robot)."""
    parts = []
    for family, suites in objects_cfg["families"].items():
        for suite, ranges in suites.items():
            desc = ", ".join(f"{k} {v}" for k, v in ranges.items())
            parts.append(f"{family} {SUITE_NAMES[suite]}: {desc}" + (" (outside ID)" if suite != "id" else ""))
    scales = ", ".join(f"{r} x{s['size_scale']} size, x{s['mass_scale']} mass"
                       for r, s in objects_cfg["robot_scale"].items())
    return "; ".join(parts) + f". Go1 scale; {scales}."


def make_table3(cells: Sequence[Sequence[str]], records: Sequence[str], traces: Sequence[str], evaluation_cfg: Mapping,
                objects_cfg: Mapping, out_md: str | Path, out_tex: str | Path, out_csv: str | Path) -> None:
    """Score every evaluation cell under the configured criteria and write Table III."""
    from quadpush.paper.scoring import criteria_from_config

    inputs = [CellInput(*cell, rec, tr) for cell, rec, tr in zip(cells, records, traces, strict=True)]
    criteria = criteria_from_config(evaluation_cfg)
    table, _ = compute_cells(inputs, criteria)
    write_table3(table, criteria, ranges_note(objects_cfg), out_md, out_tex, out_csv)
