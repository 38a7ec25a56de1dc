"""training_time: sums of a run's iteration times, with its compile iterations counted at the median."""

from __future__ import annotations

import csv

import pytest

from quadpush.benchmarks import training_time as tt


def _write_metrics(path, times: dict[int, tuple[float, float]]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["iteration", tt.COLLECTION, tt.UPDATE])
        for iteration, (collection, update) in times.items():
            writer.writerow([iteration, collection, update])


RUN = {tt.COLLECTION: {0: 100.0, 1: 2.0, 2: 2.5, 3: 3.0, 4: 8.0}, tt.UPDATE: {0: 1.0, 1: 0.5, 2: 0.5, 3: 0.5, 4: 0.5}}


def test_first_iteration_is_counted_at_the_median_by_default():
    t = tt.training_time(RUN)
    assert (t.first, t.last, t.compiled_at) == (0, 4, (0,))
    assert t.total_s == pytest.approx(118.5)
    assert t.median_iteration_s == pytest.approx(3.5)  # of 101, 2.5, 3, 3.5, 8.5
    assert t.without_compile_s == pytest.approx(3.5 + 2.5 + 3.0 + 3.5 + 8.5)


def test_range_and_explicit_compile_iterations():
    t = tt.training_time(RUN, first=1, last=3, compiled_at=[0, 3])
    assert (t.first, t.last, t.compiled_at) == (1, 3, (3,))  # iteration 0 is outside the range
    assert t.collection_s == pytest.approx(7.5) and t.update_s == pytest.approx(1.5)
    assert t.without_compile_s == pytest.approx(2.5 + 3.0 + 3.0)
    assert tt.training_time(RUN, compiled_at=[]).without_compile_s == pytest.approx(118.5)


def test_cli_prints_a_row_per_run_and_fails_clearly(tmp_path, capsys):
    _write_metrics(tmp_path / "metrics.csv", {0: (100.0, 1.0), 1: (2.0, 1.0), 2: (2.0, 1.0)})
    assert tt.main([str(tmp_path / "metrics.csv")]) == 0
    row = capsys.readouterr().out.splitlines()[-1]
    assert row.endswith("| 0-2 | 104.0 | 3.0 | 107.0 | 3.00 | 0 | 9.0 | 0.1 |")
    assert tt.main([str(tmp_path / "missing.csv")]) == 3
    assert tt.main([str(tmp_path / "metrics.csv"), "--first", "5"]) == 1
    assert "no iteration in range" in capsys.readouterr().err
