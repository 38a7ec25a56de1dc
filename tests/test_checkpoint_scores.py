"""A run's checkpoints scored on the ID cells (quadpush.benchmarks.checkpoint_scores)."""

from __future__ import annotations

import re

from snakemake_helpers import REPO
from test_cli import TINY, WALKER, _sets

from quadpush.benchmarks import checkpoint_scores
from quadpush.benchmarks.checkpoint_scores import (CheckpointScore, main, minutes_up_to, selected_checkpoints,
                                                  table_row)
from quadpush.benchmarks.training_time import COLLECTION, UPDATE, training_time
from quadpush.benchmarks.training_windows import load_run
from quadpush.cli import main as cli_main
from quadpush.paper.table3 import PAPER

AT_PAPER = {(family, criterion): rate for (suite, family), by in PAPER.items() if suite == "id"
            for criterion, rate in by.items()}


def test_above_the_paper_takes_all_four_rates():
    assert CheckpointScore(0, None, AT_PAPER).above_paper
    for cell in AT_PAPER:
        assert not CheckpointScore(0, None, {**AT_PAPER, cell: AT_PAPER[cell] - 0.01}).above_paper


def test_selects_the_multiples_and_the_newest(tmp_path):
    for iteration in (0, 1, 2, 3, 5):
        (tmp_path / f"model_{iteration}.pt").touch()
    (tmp_path / "model_x.pt").touch()
    assert [it for it, _ in selected_checkpoints(tmp_path, 2)] == [0, 2, 5]


def test_scores_each_checkpoint_of_a_run(tmp_path, capsys):
    config = ["--config", str(REPO / "config.yaml")]
    run = tmp_path / "teacher"
    cli_main([*config, *_sets(TINY), "train-policy", "go1", "teacher", "--walker", str(WALKER), "--out", str(run)])
    capsys.readouterr()
    assert main(["go1", "teacher", str(run / "train"), "--walker", str(WALKER), "--every", "2", "--rows", "2",
                 "--metrics", str(run / "metrics.csv"), *config]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if re.match(r"\| \d", line)]
    assert [row.split(" | ")[0] for row in rows] == ["| 0", "| 1"]  # model_0 (a multiple of 2), model_1 (the newest)
    metrics = load_run(run / "metrics.csv")
    for row in rows:
        cells = row.strip("| ").split(" | ")
        minutes = training_time(metrics, last=int(cells[0])).without_compile_s / 60
        assert cells[1] == f"{minutes:.1f}"
        assert all(rate in {"0.0%", "50.0%", "100.0%"} for cell in cells[2:4] for rate in cell.split(" / "))
        assert cells[4] in {"yes", "no"}


def test_a_folder_without_checkpoints_is_refused(tmp_path, capsys):
    assert main(["go1", "teacher", str(tmp_path), "--walker", str(WALKER), "--config", str(REPO / "config.yaml")]) == 1
    assert "no model_<iteration>.pt" in capsys.readouterr().err


def test_a_row_puts_each_rate_in_its_column():
    rates = {("cuboid", "C1"): 1.0, ("cuboid", "C2"): 2.0, ("cylinder", "C1"): 3.0, ("cylinder", "C2"): 4.0}
    assert table_row(CheckpointScore(7, 12.34, rates)) == "| 7 | 12.3 | 1.0% / 2.0% | 3.0% / 4.0% | no |"
    assert table_row(CheckpointScore(7, None, AT_PAPER)).endswith("|  | 86.7% / 79.4% | 82.3% / 79.6% | yes |")


def test_minutes_sum_the_iterations_up_to_the_checkpoint():
    metrics = {COLLECTION: {0: 50.0, 1: 20.0, 2: 30.0}, UPDATE: {0: 10.0, 1: 4.0, 2: 6.0}}
    assert minutes_up_to(metrics, 1, compiled_at=[]) == (60.0 + 24.0) / 60
    assert minutes_up_to(metrics, 2, compiled_at=None) == (36.0 + 24.0 + 36.0) / 60  # iteration 0 at the median


def test_stops_at_the_first_checkpoint_at_the_paper(tmp_path, monkeypatch, capsys):
    for iteration in range(4):
        (tmp_path / f"model_{iteration}.pt").touch()
    below = {cell: rate - 1.0 for cell, rate in AT_PAPER.items()}
    monkeypatch.setattr(checkpoint_scores, "score_checkpoint",
                        lambda *args: CheckpointScore(args[4], args[-1], AT_PAPER if args[4] >= 2 else below))
    assert main(["go1", "teacher", str(tmp_path), "--walker", str(WALKER), "--every", "1", "--stop-above-paper",
                 "--config", str(REPO / "config.yaml")]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if re.match(r"\| \d", line)]
    assert [(row.split(" | ")[0], row.endswith("yes |")) for row in rows] == [("| 0", False), ("| 1", False),
                                                                            ("| 2", True)]


def test_metrics_of_part_of_a_run_are_refused(tmp_path, capsys):
    (tmp_path / "model_5.pt").touch()
    metrics = tmp_path / "metrics.csv"
    metrics.write_text(f"iteration,{COLLECTION},{UPDATE}\n5,1.0,0.5\n")
    assert main(["go1", "teacher", str(tmp_path), "--walker", str(WALKER), "--metrics", str(metrics),
                 "--config", str(REPO / "config.yaml")]) == 1
    assert "from 5, not from 0" in capsys.readouterr().err
