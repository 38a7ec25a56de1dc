"""training_windows: window means over runs that logged different iterations, and the takeoff check."""

from __future__ import annotations

import csv

import pytest
from torch.utils.tensorboard import SummaryWriter

from quadpush.benchmarks import training_windows as tw

POSITION = tw.POSITION_COLUMN


def _write_csv(path, errors: dict[int, float | str]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["iteration", POSITION, "Train/mean_reward"])
        for iteration, error in errors.items():
            writer.writerow([iteration, error, -40.0 + iteration])


def test_csv_and_event_folder_load_alike_and_empty_cells_are_dropped(tmp_path):
    _write_csv(tmp_path / "metrics.csv", {0: 1.5, 1: "", 2: 1.25})
    writer = SummaryWriter(log_dir=str(tmp_path / "train"))
    writer.add_scalar(POSITION, 1.5, 0)
    writer.add_scalar(POSITION, 1.25, 2)
    writer.close()
    from_csv = tw.load_run(tmp_path / "metrics.csv")
    assert from_csv[POSITION] == {0: 1.5, 2: 1.25}
    assert tw.load_run(tmp_path / "train")[POSITION] == from_csv[POSITION]


def test_windows_average_only_the_iterations_every_run_logged():
    a = {POSITION: {0: 1.0, 1: 2.0, 2: 3.0, 3: 4.0}}
    b = {POSITION: {1: 10.0, 3: 30.0}}
    shared, means = tw.window_means([a, b], POSITION, 0, 3)
    assert shared == [1, 3]
    assert means == [3.0, 20.0]
    rows = tw.window_table([a, b], [POSITION], window=2)
    assert rows[2:] == ["| 1-1 | 2 / 10 |", "| 3-3 | 4 / 30 |"]
    success = {"task/success_C1": {0: 0.25, 1: 0.5}}
    assert tw.window_table([success], ["task/success_C1"], window=2)[2] == "| 0-1 | 37.5% |"


def test_takeoff_reads_the_window_before_the_iteration_and_waits_for_it():
    falling = {i: 1.5 - i / 400 for i in range(150)}  # a 150-iteration run: 1.13-1.19 m over 125-149
    assert tw.took_off({POSITION: falling}, 150, 1.3, 25) is True
    assert tw.took_off({POSITION: {i: 1.4 for i in range(150)}}, 150, 1.3, 25) is False
    assert tw.took_off({POSITION: falling}, 151, 1.3, 25) is None
    assert tw.took_off({POSITION: {**falling, 124: 100.0}}, 150, 1.3, 25) is True  # outside 125-149


def test_main_exit_status_says_which_runs_took_off(tmp_path, capsys):
    _write_csv(tmp_path / "up.csv", {i: 1.5 - i / 50 for i in range(20)})
    _write_csv(tmp_path / "flat.csv", {i: 1.45 for i in range(20)})
    assert tw.main([str(tmp_path / "up.csv"), "--window", "5", "--takeoff", "20:1.3"]) == 0
    assert tw.main([str(tmp_path / "up.csv"), str(tmp_path / "flat.csv"), "--window", "5", "--takeoff", "20:1.3"]) == 1
    assert tw.main([str(tmp_path / "up.csv"), "--window", "5", "--takeoff", "21:1.3"]) == 2
    out = capsys.readouterr().out
    assert "| 15-19 | 1.16 / 1.45 | -23 / -23 |" in out
    assert "flat.csv: still on the plateau" in out
    with pytest.raises(SystemExit):
        tw.main([str(tmp_path / "up.csv"), "--takeoff", "150"])


def test_main_names_a_missing_run_instead_of_a_traceback(tmp_path, capsys):
    assert tw.main([str(tmp_path / "nothing.csv")]) == 3
    assert "nothing.csv" in capsys.readouterr().err
