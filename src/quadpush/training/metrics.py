"""Per-iteration training metrics: TensorBoard scalars exported to CSV for the paper stage."""

from __future__ import annotations

import csv
from pathlib import Path

from tensorboard.backend.event_processing.event_accumulator import EventAccumulator


def scalars(log_dir: str | Path) -> dict[str, dict[int, float]]:
    """tag -> {iteration: value} over every event file in `log_dir` (resumed runs included)."""
    merged: dict[str, dict[int, float]] = {}
    for events in sorted(Path(log_dir).glob("events.out.tfevents.*")):
        acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
        acc.Reload()
        for tag in acc.Tags()["scalars"]:
            merged.setdefault(tag, {}).update({e.step: e.value for e in acc.Scalars(tag)})
    return merged


def write_metrics_csv(log_dir: str | Path, out: str | Path) -> int:
    """One row per iteration, one column per tag; returns the number of rows."""
    data = {tag: values for tag, values in scalars(log_dir).items() if "/time" not in tag}
    iterations = sorted({it for values in data.values() for it in values})
    tags = sorted(data)
    with Path(out).open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["iteration", *tags])
        for it in iterations:
            writer.writerow([it, *(data[t].get(it, "") for t in tags)])
    return len(iterations)
