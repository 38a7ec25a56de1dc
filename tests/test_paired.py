"""Row-by-row comparison of two evaluations (quadpush.paper.paired) on hand-built records."""

import math
from pathlib import Path

import pytest

from quadpush.evaluation.pushing_eval import read_records
from quadpush.paper.paired import main, mcnemar_exact, paired_count
from quadpush.paper.scoring import Criterion

C1 = Criterion("C1", 0.15, 15.0)
REPO = Path(__file__).resolve().parents[1]


def row(index: int, position: float, early: bool = False) -> dict:
    return {"robot": "go1", "suite": "id", "family": "cylinder", "index": index, "kind": "cylinder", "mass": 2.0,
            "friction": 0.5, "radius": 0.2, "hx": 0.0, "final_position_error": position,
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
    other = dict(row(0, 0.05), friction=0.7)
    with pytest.raises(ValueError, match="row 0 differs"):
        paired_count([row(0, 0.05)], [other], C1)


def test_main_prints_one_line_per_criterion_of_the_config(tmp_path, capsys):
    path = tmp_path / "records.csv"
    header = ("robot,suite,family,index,seed,kind,hx,hy,hz,radius,half_height,prototype,scale,mass,friction,cx,cy,cz,"
              "yaw,robot_x,robot_y,robot_yaw,goal_x,goal_y,goal_yaw,final_position_error,final_yaw_error,fell,"
              "early_termination,steps,episode_s")
    line = "go1,id,cylinder,0,7,cylinder,0,0,0,0.2,0.15,,0,2.0,0.5,0,0,0,0,0,0,0,1,0,0,0.05,0.01,False,False,200,20.0"
    path.write_text(f"{header}\n{line}\n")
    assert read_records(path)[0]["early_termination"] is False
    main([str(path), str(path), "--config", str(REPO / "config.yaml")])
    assert capsys.readouterr().out.splitlines() == [
        "C1: 1 -> 1 of 1; only before 0, only after 0, exact McNemar p = 1",
        "C2: 1 -> 1 of 1; only before 0, only after 0, exact McNemar p = 1",
    ]
