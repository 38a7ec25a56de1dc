"""Position and yaw scored apart (quadpush.paper.failure_modes) on hand-built records."""

import math
from pathlib import Path

import pytest

from quadpush.evaluation.pushing_eval import write_records
from quadpush.paper.failure_modes import failure_modes, initial_yaw_offset, main, split_by, variant_value
from quadpush.paper.scoring import Criterion

C1 = Criterion("C1", 0.15, 15.0)
REPO = Path(__file__).resolve().parents[1]


def record(position: float, yaw_deg: float, offset_deg: float, early: bool = False) -> dict:
    return {"final_position_error": position, "final_yaw_error": math.radians(yaw_deg), "early_termination": early,
            "fell": early, "yaw": 3.0, "goal_yaw": 3.0 + math.radians(offset_deg), "steps": 200, "episode_s": 20.0}


RECORDS = [
    record(0.05, 5.0, 10.0),     # success; yaw error shrank
    record(0.05, 40.0, 10.0),    # position inside, yaw outside and grown
    record(0.50, 5.0, 20.0),     # yaw inside, position outside
    record(0.05, 5.0, 30.0, early=True),  # inside at the end but terminated early: counts for neither
]


def test_initial_yaw_offset_wraps_across_pi():
    assert initial_yaw_offset({"yaw": math.pi - 0.1, "goal_yaw": -math.pi + 0.1}) == pytest.approx(0.2)


def test_failure_modes_splits_position_and_yaw():
    modes = failure_modes("go1/teacher/id/cuboid", RECORDS, C1)
    assert modes.episodes == 4
    assert modes.success == 25.0
    assert modes.position_inside == 50.0
    assert modes.yaw_inside == 50.0
    assert modes.early_terminations == 25.0
    assert modes.initial_yaw_offset_median == pytest.approx(15.0)
    assert modes.final_yaw_error_median == pytest.approx(5.0)
    assert modes.yaw_error_grew == 25.0


def test_main_prints_one_row_per_cell(tmp_path, capsys):
    write_records(RECORDS, tmp_path / "go1" / "teacher" / "id" / "cuboid" / "records.csv")
    main([str(tmp_path), "--criterion", "C1", "--config", str(REPO / "config.yaml")])
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| go1/")]
    assert rows == ["| go1/teacher/id/cuboid | 4 | 25.0% | 50.0% | 50.0% | 25.0% | 15.0 deg | 5.0 deg | 25.0% |"]


def test_main_names_an_unknown_criterion(tmp_path, capsys):
    with pytest.raises(SystemExit):
        main([str(tmp_path), "--criterion", "C9", "--config", str(REPO / "config.yaml")])
    assert "unknown criterion 'C9'" in capsys.readouterr().err


def test_split_groups_episodes_by_a_ratio_of_variant_columns():
    def tipped(radius: float, half_height: float, early: bool, fell: bool = False) -> dict:
        return {**record(0.05, 5.0, 10.0, early=early), "fell": fell, "radius": radius, "half_height": half_height}

    records = [tipped(0.2, 0.1, False), tipped(0.25, 0.1, False), tipped(0.15, 0.15, True),
               tipped(0.16, 0.16, True, fell=True)]
    squat, tall = split_by(records, "half_height/radius", C1, bins=2)
    assert (squat.low, squat.high, squat.episodes, squat.success, squat.ended_early) == (0.4, 0.5, 2, 100.0, 0.0)
    assert (tall.low, tall.high, tall.success, tall.ended_early, tall.fell) == (1.0, 1.0, 0.0, 100.0, 50.0)
    with pytest.raises(ValueError, match="no column 'height'"):
        variant_value(records[0], "height/radius")
    assert variant_value({"friction": 0.5, "half_height": 0.3, "radius": 0.2}, "friction*half_height/radius") == pytest.approx(0.75)
    assert variant_value({"a": 8.0, "b": 2.0, "c": 4.0}, "a/b*c") == pytest.approx(16.0)  # left to right
    with pytest.raises(ValueError, match="columns joined by"):
        variant_value(records[0], "radius*")


def test_main_splits_the_cells_its_pattern_selects(tmp_path, capsys):
    for cell in ("go1/teacher/id/cuboid", "go1/student/id/cuboid"):
        write_records([{**r, "radius": 0.1 * (i + 1)} for i, r in enumerate(RECORDS)],
                      tmp_path / cell / "records.csv")
    main([str(tmp_path), "--cell", "*/teacher/*", "--split", "radius", "--bins", "2",
          "--config", str(REPO / "config.yaml")])
    out = capsys.readouterr().out
    assert "go1/teacher/id/cuboid, by radius:" in out and "student" not in out
    assert "| 0.1-0.2 | 2 | 50.0% | 0.0% | 0.0% |" in out
    assert "| 0.3-0.4 | 2 | 0.0% | 50.0% | 50.0% |" in out
