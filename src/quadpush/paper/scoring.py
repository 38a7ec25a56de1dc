"""Success under a criterion, from evaluation records and error traces.

An episode succeeds under (eps_xy, eps_psi) when it ran to its time-out (no fall, the
object neither knocked over nor pushed away) and its final position error < eps_xy and
final |yaw error| < eps_psi. Time to success: when the object entered the tolerance for
the last time, i.e. from then on it stayed inside until the end.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Criterion:
    name: str
    position: float  # [m]
    yaw_deg: float

    @property
    def yaw(self) -> float:
        return math.radians(self.yaw_deg)


def criteria_from_config(evaluation_cfg: Mapping) -> list[Criterion]:
    return [Criterion(name, c["position"], c["yaw_deg"]) for name, c in evaluation_cfg["criteria"].items()]


def criterion_named(evaluation_cfg: Mapping, name: str) -> Criterion:
    """The criterion `name` of config.yaml's evaluation.criteria; ValueError naming the others."""
    criteria = {c.name: c for c in criteria_from_config(evaluation_cfg)}
    if name not in criteria:
        raise ValueError(f"unknown criterion {name!r}; config.yaml has {sorted(criteria)}")
    return criteria[name]


def succeeded(record: Mapping, criterion: Criterion) -> bool:
    return (not record["early_termination"]
            and record["final_position_error"] < criterion.position
            and record["final_yaw_error"] < criterion.yaw)


def successes(records: Sequence[Mapping], criterion: Criterion) -> int:
    """How many of `records` succeeded under `criterion`."""
    return sum(succeeded(r, criterion) for r in records)


def time_to_success(trace: np.ndarray, dt: float, criterion: Criterion) -> float:
    """Seconds until the object entered the tolerance for good; NaN if it never did."""
    steps = trace[~np.isnan(trace[:, 0])]
    inside = (steps[:, 0] < criterion.position) & (steps[:, 1] < criterion.yaw)
    if not len(inside) or not inside[-1]:
        return math.nan
    outside = np.flatnonzero(~inside)
    first_for_good = 0 if not len(outside) else int(outside[-1]) + 1
    return (first_for_good + 1) * dt


def score(records: Sequence[Mapping], traces: np.ndarray, dt: float, criteria: Sequence[Criterion]) -> list[dict]:
    """Records with success and time to success under each criterion added."""
    scored = []
    for record, trace in zip(records, traces, strict=True):
        row = dict(record)
        for c in criteria:
            row[f"success_{c.name}"] = succeeded(record, c)
            row[f"time_to_success_{c.name}"] = time_to_success(trace, dt, c) if row[f"success_{c.name}"] else math.nan
        scored.append(row)
    return scored


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95% Wilson score interval of a success rate."""
    if n == 0:
        return (math.nan, math.nan)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (centre - half, centre + half)
