"""Parameter ranges from the config and the two ways of sampling them.

In-distribution keys sample uniformly inside a `Range`; out-of-distribution keys
sample from the part of an outer range that lies outside the in-distribution range
(`Outside`), so an OOD episode never repeats a training condition.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

# Keys whose values are counts; they sample integers, bounds inclusive.
INTEGER_KEYS = frozenset({"points"})


@dataclass(frozen=True)
class Range:
    """Closed interval [low, high]; `integer` ranges sample integers, bounds inclusive."""

    low: float
    high: float
    integer: bool = False

    def sample(self, rng: np.random.Generator) -> float | int:
        if self.integer:
            return int(rng.integers(int(self.low), int(self.high) + 1))
        return float(rng.uniform(self.low, self.high))

    def scaled(self, factor: float) -> Range:
        return Range(self.low * factor, self.high * factor, self.integer)


@dataclass(frozen=True)
class Outside:
    """Uniform over [outer.low, inner.low) ∪ [inner.high, outer.high), weighted by length."""

    outer: Range
    inner: Range

    def sample(self, rng: np.random.Generator) -> float:
        below = self.inner.low - self.outer.low
        above = self.outer.high - self.inner.high
        u = float(rng.uniform(0.0, below + above))
        return self.outer.low + u if u < below else self.inner.high + (u - below)

    def scaled(self, factor: float) -> Outside:
        return Outside(self.outer.scaled(factor), self.inner.scaled(factor))


Sampler = Range | Outside


def parse_range(key: str, value: Sequence[float]) -> Range:
    """Range from a config pair [low, high]; ValueError naming `key` if it is empty."""
    if len(value) != 2:
        raise ValueError(f"range {key!r} must be [low, high], got {value!r}")
    low, high = (float(v) for v in value)
    if not low < high:
        raise ValueError(f"range {key!r} is empty: low {low} >= high {high}")
    integer = key in INTEGER_KEYS
    if integer and not (low.is_integer() and high.is_integer()):
        raise ValueError(f"range {key!r} is integer-valued, got {value!r}")
    return Range(low, high, integer)


def outside(key: str, outer: Range, inner: Range) -> Outside:
    """OOD sampler; ValueError naming `key` unless `outer` extends past `inner` on both sides."""
    if outer.integer or inner.integer:
        raise ValueError(f"range {key!r}: OOD sampling is defined for real-valued keys only")
    if not (outer.low < inner.low and inner.high < outer.high):
        raise ValueError(
            f"OOD range {key!r} [{outer.low}, {outer.high}] must extend beyond the "
            f"in-distribution range [{inner.low}, {inner.high}] on both sides"
        )
    return Outside(outer, inner)
