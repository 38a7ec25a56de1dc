"""Row-by-row comparison of two evaluations (quadpush.paper.paired) on hand-built records."""

import dataclasses
import math
from pathlib import Path

import pytest

from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import read_records, write_records
from quadpush.objects.variants import sample_variant_table
from quadpush.paper.paired import main, mcnemar_exact, paired_count
from quadpush.paper.scoring import Criterion

C1 = Criterion("C1", 0.15, 15.0)
REPO = Path(__file__).resolve().parents[1]


VARIANTS = sample_variant_table(load_config(REPO / "config.yaml")["objects"], "go1", "id", "cylinder", 4, 0)


def row(index: int, position: float, early: bool = False) -> dict:
    """A record of variant `index`: its table row plus the outcome."""
    return {**dataclasses.asdict(VARIANTS[index]), "final_position_error": position,
            "final_yaw_error": math.radians(5.0), "early_termination": early}


def test_mcnemar_exact_is_the_two_sided_binomial_tail_of_the_discordant_rows():
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(0, 5) == pytest.approx(2 / 32)
    assert mcnemar_exact(3, 3) == 1.0  # capped at 1
    assert mcnemar_exact(5, 119) == mcnemar_exact(119, 5) == pytest.approx(2.2085107929633282e-29, rel=1e-9)


def test_paired_count_counts_the_rows_each_evaluation_alone_wins():
    before = [row(0, 0.05), row(1, 0.05), row(2, 0.50), row(3, 0.05, early=True)]
    after = [row(0, 0.05), row(1, 0.30), row(2, 0.05), row(3, 0.05)]
    count = paired_count(before, after, C1)
    assert (count.rows, count.before, count.after, count.only_before, count.only_after) == (4, 2, 3, 1, 2)
    assert count.line() == "C1: 2 -> 3 of 4; only before 1, only after 2, exact McNemar p = 1"


def test_paired_count_refuses_evaluations_of_different_rows():
    with pytest.raises(ValueError, match="2 and 1 rows"):
        paired_count([row(0, 0.05), row(1, 0.05)], [row(0, 0.05)], C1)
    other = dict(row(0, 0.05), goal_yaw=1.0)
    with pytest.raises(ValueError, match="row 0 differs"):
        paired_count([row(0, 0.05)], [other], C1)


def test_main_prints_one_line_per_criterion_of_the_config(tmp_path, capsys):
    path = tmp_path / "records.csv"
    write_records([dict(row(0, 0.05), fell=False, steps=200, episode_s=20.0)], path)
    assert read_records(path)[0]["early_termination"] is False
    main([str(path), str(path), "--config", str(REPO / "config.yaml")])
    assert capsys.readouterr().out.splitlines() == [
        "C1: 1 -> 1 of 1; only before 0, only after 0, exact McNemar p = 1",
        "C2: 1 -> 1 of 1; only before 0, only after 0, exact McNemar p = 1",
    ]
