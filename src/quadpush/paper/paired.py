"""Two evaluations of the same Table III rows, compared row by row: exact McNemar per criterion.

    python -m quadpush.paper.paired BEFORE/records.csv AFTER/records.csv

Both files must hold the same rows (every variant-table column equal), as two
policies, checkpoints or physics settings evaluated on one cell do. Only the rows where
the two disagree carry information about which is better: under the null hypothesis that
neither is, each such row is a fair coin, so the two-sided exact p-value is the binomial
tail of the smaller count. Prints one line per criterion of config.yaml.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import read_records
from quadpush.objects.variants import COLUMNS
from quadpush.paper.scoring import Criterion, criteria_from_config, succeeded


@dataclass(frozen=True)
class PairedCount:
    criterion: str
    rows: int
    before: int  # successes of the first evaluation
    after: int
    only_before: int  # rows the first succeeds on and the second fails
    only_after: int

    @property
    def p_value(self) -> float:
        return mcnemar_exact(self.only_before, self.only_after)

    def line(self) -> str:
        return (f"{self.criterion}: {self.before} -> {self.after} of {self.rows}; only before {self.only_before}, "
                f"only after {self.only_after}, exact McNemar p = {self.p_value:.2g}")


def mcnemar_exact(only_before: int, only_after: int) -> float:
    """Two-sided exact McNemar p-value: 2 P(X <= min) for X ~ Binomial(discordant, 1/2), at most 1."""
    n = only_before + only_after
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(min(only_before, only_after) + 1))
    return min(1.0, 2.0 * tail / 2**n)


def check_same_rows(before: Sequence[Mapping], after: Sequence[Mapping]) -> None:
    """ValueError unless both evaluations hold the same rows in the same order."""
    if len(before) != len(after):
        raise ValueError(f"the evaluations hold {len(before)} and {len(after)} rows")
    for a, b in zip(before, after):
        if any(a[k] != b[k] for k in COLUMNS):
            raise ValueError(f"row {a['index']} differs between the evaluations: not the same cell's rows")


def paired_count(before: Sequence[Mapping], after: Sequence[Mapping], criterion: Criterion) -> PairedCount:
    check_same_rows(before, after)
    wins_before = [succeeded(r, criterion) for r in before]
    wins_after = [succeeded(r, criterion) for r in after]
    return PairedCount(criterion.name, len(before), sum(wins_before), sum(wins_after),
                       sum(a and not b for a, b in zip(wins_before, wins_after)),
                       sum(b and not a for a, b in zip(wins_before, wins_after)))


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("before", help="records.csv of the first evaluation")
    parser.add_argument("after", help="records.csv of the second, on the same rows")
    parser.add_argument("--config", default="config.yaml", help="where the criteria come from")
    args = parser.parse_args(argv)
    before, after = read_records(args.before), read_records(args.after)
    for criterion in criteria_from_config(load_config(args.config)["evaluation"]):
        print(paired_count(before, after, criterion).line())


if __name__ == "__main__":
    main()
