"""Figures 3-5 from small synthetic inputs: files written, drawn data equal to the input.

The rendering test runs in a fresh process, which imports this module before MuJoCo
binds its OpenGL backend: quadpush modules that import MuJoCo are imported inside the
tests, so that a missing backend surfaces as render's GLUnavailable (a skip).
"""

from __future__ import annotations

import csv
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
import yaml

from snakemake_helpers import REPO

OBJECTS = yaml.safe_load((REPO / "config.yaml").read_text())["objects"]
CRITERIA = {"criteria": {"C1": {"position": 0.15, "yaw_deg": 15.0}, "C2": {"position": 0.10, "yaw_deg": 10.0}}}
FAST_COACD = {"threshold": 0.1, "max_convex_hull": 8, "preprocess_resolution": 20, "mcts_iterations": 10, "seed": 0}
COLUMNS = ("iteration", "Train/mean_reward", "task/final_position_error", "task/final_yaw_error")


def _write_metrics(path, rows) -> str:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow([*COLUMNS, "Loss/value"])
        writer.writerows([[*row, 0.1] for row in rows])
    return str(path)


def _assert_written(*paths) -> None:
    for path in paths:
        assert path.is_file() and path.stat().st_size > 1000, path


def test_figure3_draws_each_metrics_column(tmp_path):
    from quadpush.paper.figures import make_figure3

    go1 = [(0, -1.0, 1.5, 0.5), (1, 0.5, 1.0, 0.25), (2, 2.0, "", ""), (3, 3.0, 0.5, 0.1)]
    spot = [(0, -2.0, 2.0, 0.6), (1, -1.0, 1.8, 0.4), (2, 0.0, 1.2, 0.3), (3, 1.0, 0.9, 0.2)]
    student = [(0, 2.5, 0.6, 0.2), (1, 2.8, 0.55, 0.15)]
    teacher = [_write_metrics(tmp_path / r / "teacher.csv", rows) for r, rows in (("go1", go1), ("spot", spot))]
    students = [_write_metrics(tmp_path / "go1" / "student.csv", student),
                _write_metrics(tmp_path / "spot" / "student.csv", [])]
    pdf, png = tmp_path / "paper" / "figure3.pdf", tmp_path / "paper" / "figure3.png"

    fig = make_figure3(["go1", "spot"], teacher, students, pdf, png)

    _assert_written(pdf, png)
    assert b"/CreationDate" not in pdf.read_bytes()  # the same figure, the same bytes
    reward, position, yaw = fig.axes
    go1_teacher, go1_student, spot_teacher = reward.lines  # an empty student file draws nothing
    np.testing.assert_array_equal(go1_teacher.get_xdata(), [0, 1, 2, 3])
    np.testing.assert_array_equal(go1_teacher.get_ydata(), [-1.0, 0.5, 2.0, 3.0])
    np.testing.assert_array_equal(spot_teacher.get_ydata(), [-2.0, -1.0, 0.0, 1.0])
    # The student adapts after the teacher's last iteration and is dashed.
    np.testing.assert_array_equal(go1_student.get_xdata(), [4, 5])
    np.testing.assert_array_equal(go1_student.get_ydata(), [2.5, 2.8])
    assert go1_student.get_linestyle() == "--" and go1_teacher.get_linestyle() == "-"
    assert go1_student.get_color() == go1_teacher.get_color() != spot_teacher.get_color()
    # Iterations without a finished episode leave a gap; yaw is drawn in degrees.
    np.testing.assert_array_equal(position.lines[0].get_xdata(), [0, 1, 3])
    np.testing.assert_array_equal(position.lines[0].get_ydata(), [1.5, 1.0, 0.5])
    np.testing.assert_allclose(yaw.lines[0].get_ydata(), np.degrees([0.5, 0.25, 0.1]))
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["Go1", "Spot", "teacher", "student (after teacher)"]
    assert "[deg]" in yaw.get_ylabel() and "[m]" in position.get_ylabel()


def _records(position, yaw):
    return [{"final_position_error": p, "final_yaw_error": y, "fell": False, "early_termination": False,
             "steps": 200, "episode_s": 20.0} for p, y in zip(position, yaw, strict=True)]


def test_figure4_boxes_hold_the_records_and_the_tolerances(tmp_path):
    from quadpush.evaluation.pushing_eval import write_records
    from quadpush.paper.figures import make_figure4

    robots, suites, families = ("go1", "anymal_c"), ("id", "ood_geometry", "ood_physics"), ("cuboid", "cylinder")
    cells, paths, medians = [], [], {}
    for k, (robot, family, suite) in enumerate((r, f, s) for r in robots for f in families for s in suites):
        position = 0.02 * (k + 1) * np.array([1.0, 2.0, 3.0, 4.0, 5.0])
        yaw = np.radians([1.0 + k, 5.0, 20.0, 40.0, 0.0])  # 0: drawn at the log axis' floor
        path = tmp_path / robot / suite / family / "records.csv"
        write_records(_records(position, yaw), path)
        cells.append([robot, suite, family])
        paths.append(str(path))
        medians[(robot, suite, family)] = (float(np.median(position)), float(np.degrees(np.median(yaw))))
    pdf, png = tmp_path / "figure4.pdf", tmp_path / "figure4.png"

    fig = make_figure4(cells, paths, CRITERIA, pdf, png)

    _assert_written(pdf, png)
    axes = np.array(fig.axes).reshape(2, 2)  # rows: position, yaw; columns: cuboid, cylinder
    for row, field in enumerate(("position", "yaw")):
        for col, family in enumerate(families):
            ax = axes[row, col]
            drawn = [line.get_ydata()[0] for line in ax.lines if line.get_gid() == "median"]
            expected = [medians[(r, s, family)][row] for s in suites for r in robots]
            np.testing.assert_allclose(drawn, expected)
            tolerances = {line.get_label(): line.get_ydata()[0] for line in ax.lines
                          if line.get_label() in CRITERIA["criteria"]}
            key = "position" if field == "position" else "yaw_deg"
            assert tolerances == {name: c[key] for name, c in CRITERIA["criteria"].items()}
            assert ax.get_yscale() == "log"
    for ax in axes[1]:  # the x axis is shared: only the bottom row is labelled
        assert [t.get_text() for t in ax.get_xticklabels()] == ["ID", "OOD-Geometry", "OOD-Physics"]
    assert axes[0, 0].get_title() == "Cuboid" and axes[0, 1].get_title() == "Cylinder"
    assert [t.get_text() for t in fig.legends[0].get_texts()] == \
        ["Go1", "ANYmal-C", "C1 (15 cm, 15°)", "C2 (10 cm, 10°)"]


def _render_go1_chair(height: int, width: int) -> tuple[np.ndarray, list[float]] | str:
    """Two frames of a Go1 behind a decomposed chair, the second 0.3 m closer; or why
    there is no OpenGL. Runs in a fresh process: MuJoCo binds its backend at import."""
    try:
        return _render(height, width)
    except RuntimeError as err:
        if type(err).__name__ != "GLUnavailable":  # its class cannot travel back if render failed to import
            raise
        return str(err)


def _render(height: int, width: int) -> tuple[np.ndarray, list[float]]:
    from quadpush.paper.render import Rollout, offscreen_renderer, render_frames, visual_model  # first: GL

    import mujoco

    from quadpush.objects.decompose import build_prototype
    from quadpush.objects.shapes import prototype_params
    from quadpush.objects.variants import sample_variant_table
    from quadpush.robots.loading import standing_qpos
    from quadpush.robots.registry import get_robot

    chair = build_prototype("chair", prototype_params("chair", OBJECTS["unseen"]["shapes"]["chair"], 0, 0), FAST_COACD)
    footprints = {f"chair_{k}": chair.footprint_radius() for k in range(OBJECTS["unseen"]["prototypes_per_shape"])}
    row = sample_variant_table(OBJECTS, "go1", "unseen", "chair", 1, 0, footprints)[0]
    model = visual_model("go1", row, chair, "primitive")
    start = mujoco.MjData(model).qpos.copy()
    start[:19] = standing_qpos(get_robot("go1"))
    start[0] = -0.9
    closer = start.copy()
    closer[0] += 0.3
    rollout = Rollout(np.array([0.0, 0.1]), np.stack([start, closer]), (1.5, 0.0, 0.0))
    try:  # a bad argument is checked before any OpenGL: it must not pass for "no OpenGL" (a skip)
        offscreen_renderer(model, height, 100 * model.vis.global_.offwidth)
    except Exception as err:
        assert isinstance(err, ValueError) and "framebuffer width" in str(err), f"{type(err).__name__}: {err}"
    else:
        raise AssertionError("a frame wider than the offscreen buffer was accepted")
    with offscreen_renderer(model, height, width) as renderer:
        return render_frames(renderer, model, "go1", rollout, [0, 1], 1.0), list(rollout.times)


def test_figure5_renders_go1_and_chair(tmp_path, monkeypatch):
    from quadpush.paper.figures import save
    from quadpush.paper.render import figure5

    monkeypatch.setenv("MUJOCO_GL", os.environ.get("MUJOCO_GL") or "egl")  # as workflow/scripts/figure5.py
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        rendered = pool.submit(_render_go1_chair, 72, 96).result()
    if isinstance(rendered, str):
        pytest.skip(rendered)
    frames, times = rendered

    assert frames.shape == (2, 72, 96, 3) and frames.dtype == np.uint8
    r, g, b = (frames[..., i].astype(int) for i in range(3))
    chair = (r > g + 40) & (g > b + 30)  # the orange object
    goal = (g > r + 60) & (g > b + 60)  # the green goal marker
    assert chair[0].sum() > 20 and goal[0].sum() > 3
    assert not np.array_equal(frames[0], frames[1])  # the robot moved

    fig = figure5(frames, times)
    pdf, png = tmp_path / "figure5.pdf", tmp_path / "figure5.png"
    save(fig, pdf, png)
    _assert_written(pdf, png)
    assert [ax.get_title() for ax in fig.axes if ax.images] == ["t = 0.0 s", "t = 0.1 s"]


def test_resimulation_must_match_the_log():
    from quadpush.paper.render import Rollout, check_against_log

    qpos = np.zeros((3, 26))
    qpos[:, 19] = [0.0, 0.1, 0.2]  # object x
    rollout = Rollout(np.array([0.0, 0.1, 0.2]), qpos, (1.0, 0.0, 0.0))
    logged = {"robot": np.zeros((2, 7)), "object": np.zeros((2, 7))}
    logged["object"][:, 0] = [0.1, 0.2]
    assert check_against_log(rollout, logged, 19) == pytest.approx(0.0)
    logged["object"][1, 0] = 0.25
    with pytest.raises(ValueError, match="departs from the logged one by 0.05 m"):
        check_against_log(rollout, logged, 19)
    with pytest.raises(ValueError, match="ran 2 steps, the logged one 1"):
        check_against_log(rollout, {k: v[:1] for k, v in logged.items()}, 19)
