"""Figures 3 and 4: learning curves and final-error distributions.

Figures are built on `matplotlib.figure.Figure` (no pyplot state) and returned, so tests
can read back what was drawn; `save` writes the PDF and PNG.
"""

from __future__ import annotations

import csv
import math
from itertools import cycle
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator, StrMethodFormatter

from quadpush.evaluation.pushing_eval import read_records
from quadpush.objects.families import PRIMITIVE_FAMILIES, PRIMITIVE_SUITES
from quadpush.paper.scoring import Criterion, criteria_from_config
from quadpush.paper.table3 import SUITE_NAMES

STYLE = {
    "font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8, "legend.fontsize": 7,
    "xtick.labelsize": 7, "ytick.labelsize": 7, "axes.spines.top": False, "axes.spines.right": False,
    "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.5, "lines.linewidth": 1.2,
    "pdf.fonttype": 42, "savefig.bbox": "tight", "savefig.pad_inches": 0.02,
}
ROBOT_NAMES = {"go1": "Go1", "anymal_c": "ANYmal-C", "spot": "Spot"}
PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b")
# (metrics.csv column, panel title, y label, factor to the plotted unit, y scale). The
# position error is drawn on a log axis: an iteration whose episodes include an object
# launched by a solver failure averages to metres or more and would flatten the rest.
CURVES = (
    ("Train/mean_reward", "Total reward", "mean episode return", 1.0, "linear"),
    ("task/final_position_error", "Object-to-goal position error", r"$e_\mathrm{pos}$ [m]", 1.0, "log"),
    ("task/final_yaw_error", "Yaw error", r"$e_\psi$ [deg]", 180.0 / math.pi, "linear"),
)
SMOOTH_POINTS = 50  # long runs are drawn as a moving average over ~1/50 of the run, raw faint behind
# Figure 4's rows: ErrorSample field, y label, and where its log axis starts (a final
# error of exactly 0 has no place on a log axis; it is drawn there).
ERROR_ROWS = (("position", r"final $e_\mathrm{pos}$ [m]", 1e-3), ("yaw_deg", r"final $e_\psi$ [deg]", 1e-2))
CRITERION_DASHES = ("--", ":", "-.")


def display_name(robot: str) -> str:
    return ROBOT_NAMES.get(robot, robot)


def robot_colors(robots: Sequence[str]) -> dict[str, str]:
    return {robot: PALETTE[i % len(PALETTE)] for i, robot in enumerate(robots)}


def save(fig: Figure, *paths: str | Path) -> None:
    """Write `fig` to each path (format from the suffix), creating parent folders. A PDF
    carries no creation date, so the same figure gives the same bytes (the archive's
    checksums, a rerun that changed nothing)."""
    for path in paths:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        metadata = {"CreationDate": None} if Path(path).suffix == ".pdf" else None
        with rc_context(STYLE):
            fig.savefig(path, dpi=300, metadata=metadata)


# -- Figure 3 ---------------------------------------------------------------------------
def read_metrics(path: str | Path) -> dict[str, np.ndarray]:
    """metrics.csv as column -> float array (empty cells NaN: no episode ended that iteration)."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {key: np.array([float(r[key]) if r[key] != "" else np.nan for r in rows]) for key in rows[0]}


def _curve(metrics: Mapping[str, np.ndarray], column: str, factor: float, offset: float) -> tuple[np.ndarray, np.ndarray]:
    if column not in metrics:
        raise ValueError(f"metrics have no {column!r} column (have {sorted(metrics)})")
    x, y = metrics["iteration"] + offset, metrics[column] * factor
    keep = ~np.isnan(y)
    return x[keep], y[keep]


def _plot_curve(ax: Axes, x: np.ndarray, y: np.ndarray, color: str, style: str) -> bool:
    """Draw one run; short runs get markers (True if drawn), long ones a moving average."""
    window = len(y) // SMOOTH_POINTS
    if window <= 1:
        ax.plot(x, y, color=color, linestyle=style, marker="o", markersize=3,
                markerfacecolor=color if style == "-" else "white")
        return True
    ax.plot(x, y, color=color, linestyle=style, alpha=0.2, linewidth=0.6)
    smooth = np.convolve(y, np.ones(window) / window, mode="valid")
    ax.plot(x[window - 1:], smooth, color=color, linestyle=style)
    return False


def figure3(teacher: Mapping[str, str | Path], student: Mapping[str, str | Path] | None = None) -> Figure:
    """Learning curves: one colour per robot (keys of `teacher`, in order), teacher solid,
    student dashed after the teacher's last iteration (the student adapts after it)."""
    student = student or {}
    markers = False
    colors = robot_colors(list(teacher))
    with rc_context(STYLE):
        fig = Figure(figsize=(7.16, 2.3), layout="constrained")
        axes = fig.subplots(1, len(CURVES), sharex=True)
        for robot, path in teacher.items():
            runs = [(read_metrics(path), "-", 0.0)]
            if robot in student:
                after = float(np.nanmax(runs[0][0]["iteration"])) + 1 if runs[0][0] else 0.0
                runs.append((read_metrics(student[robot]), "--", after))
            for metrics, style, offset in runs:
                if not metrics:
                    continue
                for ax, (column, _, _, factor, _) in zip(axes, CURVES, strict=True):
                    markers |= _plot_curve(ax, *_curve(metrics, column, factor, offset), colors[robot], style)
        for ax, (_, title, ylabel, _, yscale) in zip(axes, CURVES, strict=True):
            ax.set(title=title, xlabel="training iteration", ylabel=ylabel, yscale=yscale)
            ax.xaxis.set_major_locator(MaxNLocator(nbins=5, integer=True))
        marker = {"marker": "o", "markersize": 3} if markers else {}
        handles = [Line2D([], [], color=colors[r], label=display_name(r)) for r in teacher]
        handles.append(Line2D([], [], color="0.3", label="teacher", **marker))
        if student:
            handles.append(Line2D([], [], color="0.3", linestyle="--", label="student (after teacher)",
                                  markerfacecolor="white", **marker))
        fig.legend(handles=handles, loc="outside upper center", ncol=len(handles), frameon=False)
    return fig


def make_figure3(robots: Sequence[str], teacher: Sequence[str], student: Sequence[str], out_pdf: str | Path,
                 out_png: str | Path) -> Figure:
    """Figure 3 from each robot's teacher (and, if given, student) metrics.csv."""
    fig = figure3(dict(zip(robots, teacher, strict=True)),
                  dict(zip(robots, student, strict=True)) if student else None)
    save(fig, out_pdf, out_png)
    return fig


# -- Figure 4 ---------------------------------------------------------------------------
@dataclass(frozen=True)
class ErrorSample:
    """Final errors of every episode of one (robot, suite, family) cell."""

    position: np.ndarray  # [m]
    yaw_deg: np.ndarray  # [deg], absolute


def error_sample(records: Sequence[Mapping]) -> ErrorSample:
    return ErrorSample(np.array([r["final_position_error"] for r in records], float),
                       np.degrees(np.array([r["final_yaw_error"] for r in records], float)))


def _tolerance(criterion: Criterion, field: str) -> float:
    """A criterion's tolerance on an ErrorSample field, in that field's unit."""
    return criterion.position if field == "position" else criterion.yaw_deg


def _box_group(ax: Axes, samples: Sequence[np.ndarray], centre: float, colors: Sequence[str], floor: float) -> None:
    width = 0.8 / len(samples)
    positions = centre + width * (np.arange(len(samples)) - (len(samples) - 1) / 2)
    parts = ax.boxplot([np.maximum(s, floor) for s in samples], positions=positions, widths=0.8 * width,
                       patch_artist=True, manage_ticks=False,
                       medianprops={"color": "black", "linewidth": 1.0, "gid": "median"},  # gid: findable
                       flierprops={"marker": ".", "markersize": 2, "alpha": 0.5},
                       whiskerprops={"linewidth": 0.8}, capprops={"linewidth": 0.8})
    for box, color in zip(parts["boxes"], colors, strict=True):
        box.set(facecolor=color, alpha=0.75, linewidth=0.8)


def figure4(samples: Mapping[tuple[str, str, str], ErrorSample], criteria: Sequence[Criterion],
            robots: Sequence[str]) -> Figure:
    """Final position (top) and yaw (bottom) errors per family (columns) and suite (groups),
    one box per robot; criteria drawn as dashed tolerance lines. `samples` is keyed by
    (robot, suite, family). Log axes: errors span millimetres to metres."""
    colors = robot_colors(robots)
    suites = [s for s in PRIMITIVE_SUITES if any(k[1] == s for k in samples)]
    families = [f for f in PRIMITIVE_FAMILIES if any(k[2] == f for k in samples)]
    with rc_context(STYLE):
        fig = Figure(figsize=(7.16, 3.6), layout="constrained")
        axes = fig.subplots(len(ERROR_ROWS), len(families), sharex=True, sharey="row", squeeze=False)
        for (field, ylabel, floor), row in zip(ERROR_ROWS, axes, strict=True):
            for family, ax in zip(families, row, strict=True):
                for i, suite in enumerate(suites):
                    present = [r for r in robots if (r, suite, family) in samples]
                    values = [getattr(samples[(r, suite, family)], field) for r in present]
                    _box_group(ax, values, i, [colors[r] for r in present], floor)
                for c, dash in zip(criteria, cycle(CRITERION_DASHES)):
                    ax.axhline(_tolerance(c, field), color="0.25", linestyle=dash, linewidth=0.9, label=c.name)
                ax.set_yscale("log")
                ax.yaxis.set_major_formatter(StrMethodFormatter("{x:g}"))
                ax.set_xticks(range(len(suites)), [SUITE_NAMES[s] for s in suites])
                ax.set_xlim(-0.5, len(suites) - 0.5)
                ax.grid(axis="x", visible=False)
                if field == "position":
                    ax.set_title(family.capitalize())
            row[0].set_ylabel(ylabel)
        handles = [Patch(facecolor=colors[r], alpha=0.75, label=display_name(r)) for r in robots]
        handles += [Line2D([], [], color="0.25", linestyle=dash, linewidth=0.9,
                           label=f"{c.name} ({100 * c.position:g} cm, {c.yaw_deg:g}°)")
                    for c, dash in zip(criteria, cycle(CRITERION_DASHES))]
        fig.legend(handles=handles, loc="outside upper center", ncol=len(handles), frameon=False, handlelength=2.2)
    return fig


def make_figure4(cells: Sequence[Sequence[str]], records: Sequence[str], evaluation_cfg: Mapping,
                 out_pdf: str | Path, out_png: str | Path) -> Figure:
    """Figure 4 from the records of (robot, suite, family) `cells`; tolerances from
    evaluation_cfg["criteria"]."""
    samples = {tuple(cell): error_sample(read_records(path)) for cell, path in zip(cells, records, strict=True)}
    robots = list(dict.fromkeys(cell[0] for cell in cells))
    fig = figure4(samples, criteria_from_config(evaluation_cfg), robots)
    save(fig, out_pdf, out_png)
    return fig
