"""The benchmarks at tiny scale on the MuJoCo C backend: throughput breakdown, push stability,
reference pushers, reward replay and ranking, kernel reproduction, update cost, tip or slide,
training scaling over torchrun processes."""

from __future__ import annotations

import csv
import dataclasses

import pytest
import torch

from quadpush.benchmarks import sim_throughput
from quadpush.config import load_config
from quadpush.envs import pushing as pushing_module
from quadpush.envs.robot_state import read_robot_state
from snakemake_helpers import REPO


def test_step_breakdown_times_every_phase_inside_the_step_and_restores_the_env_module():
    config = load_config(REPO / "config.yaml")
    rows = sim_throughput._rows(config, "go1", 4)
    models = sim_throughput._models(config, "go1", rows, per_world=True)
    env = sim_throughput._pushing_env(config, "go1", rows, models, "mujoco", 1, "cpu")
    ms = sim_throughput.step_breakdown(env, 2)
    assert set(ms) == {*sim_throughput.BREAKDOWN_PHASES, "rest", "total"}
    assert all(ms[p] > 0.0 for p in sim_throughput.BREAKDOWN_PHASES)
    # the phases run inside env.step, so their sum stays below the step's wall time
    assert ms["rest"] > 0.0
    assert pushing_module.read_robot_state is read_robot_state


def test_push_stability_finds_no_blow_up_on_go1_and_flags_every_world_past_its_thresholds(monkeypatch):
    from quadpush.benchmarks.push_stability import blown_up_worlds

    monkeypatch.chdir(REPO)  # the benchmark loads the shipped walker from the repository root
    config = load_config(REPO / "config.yaml")
    config["pushing"]["episode_s"] = 1.0  # 10 high-level steps
    blown, rows = blown_up_worlds(config, "go1", 4, noise=0.5, max_speed=10.0, max_error=20.0, threads=1)
    assert [row.kind for row in rows] == ["box", "box", "cylinder", "cylinder"]
    assert blown == {}
    # a negative speed threshold counts every world, at the first step
    blown, _ = blown_up_worlds(config, "go1", 4, noise=0.5, max_speed=-1.0, max_error=20.0, threads=1)
    assert blown == {0: 0, 1: 0, 2: 0, 3: 0}


def test_push_stability_flags_a_world_whose_state_is_not_finite():
    from quadpush.benchmarks.push_stability import past_thresholds

    nan = float("nan")
    speed, error = torch.tensor([0.5, nan, 0.5, 11.0, 0.5]), torch.tensor([1.0, 1.0, nan, 1.0, 21.0])
    assert past_thresholds(speed, error, 10.0, 20.0).tolist() == [False, True, True, True, True]


def test_reference_still_controller_leaves_the_yaw_offset_and_unknown_controllers_are_refused(monkeypatch):
    from quadpush.benchmarks.reference_pushers import controller_records
    from quadpush.benchmarks.reward_replay import replay
    from quadpush.paper.failure_modes import initial_yaw_offset

    monkeypatch.chdir(REPO)  # the benchmark loads the shipped walker from the repository root
    config = load_config(REPO / "config.yaml")
    config["pushing"]["episode_s"] = 1.0  # 10 high-level steps
    records, log = controller_records(config, "go1", "id", "cuboid", 2, "still", threads=1)
    assert len(records) == 2 and log.running.shape == (10, 2)
    sums = replay(log, config["pushing"])
    # the replayed return is what the environment paid, and standing far from the goal costs
    assert torch.allclose(sums["return"], (log.rewards * log.running).sum(0), atol=1e-4)
    assert (sums["extrinsic"] < 0).all()
    for record in records:  # a robot that stands still leaves its object where it started
        assert record["final_yaw_error"] == pytest.approx(initial_yaw_offset(record), abs=1e-3)
        assert not record["early_termination"]
    with pytest.raises(ValueError, match="unknown controller 'spin'"):
        controller_records(config, "go1", "id", "cuboid", 2, "spin", threads=1)


def test_replay_pays_what_the_environment_paid_and_a_variant_changes_only_its_term(monkeypatch):
    from quadpush.benchmarks.reference_pushers import controller_records
    from quadpush.benchmarks.reward_ranking import variant_config
    from quadpush.benchmarks.reward_replay import replay

    monkeypatch.chdir(REPO)
    config = load_config(REPO / "config.yaml")
    config["pushing"]["episode_s"] = 2.0  # 20 high-level steps: the scripted pusher reaches its object
    _, log = controller_records(config, "go1", "id", "cuboid", 2, "scripted", threads=1)
    paid = (log.rewards * log.running).sum(0)
    as_configured = replay(log, config["pushing"])
    assert torch.allclose(as_configured["return"], paid, atol=1e-4)
    planar = replay(log, variant_config(config, "extrinsic_yaw_length=0")["pushing"])
    posed = replay(log, variant_config(config, "extrinsic_yaw_length=1.5")["pushing"])
    assert (posed["extrinsic"] < planar["extrinsic"]).all()  # the objects start off their goal yaw
    for name in planar:
        if name not in ("extrinsic", "return"):
            assert torch.equal(posed[name], planar[name]), name


def test_reward_ranking_counts_pairs_ordered_as_success_and_builds_validated_variants():
    from quadpush.benchmarks.reward_ranking import concordant_pairs, variant_config
    from quadpush.config import ConfigError

    # success 0.1 < 0.3 < 0.5: the return puts the middle one last, so one pair of three is reversed
    assert concordant_pairs([0.1, 0.3, 0.5], [2.0, 1.0, 3.0]) == (2, 3)
    assert concordant_pairs([0.0, 0.0, 0.5], [5.0, 1.0, 3.0]) == (1, 2)  # ties in success are not pairs
    config = load_config(REPO / "config.yaml")
    changed = variant_config(config, "extrinsic_yaw_length=1, success_dwell=40")["pushing"]
    assert changed["reward_constants"]["extrinsic_yaw_length"] == 1.0
    assert changed["reward_weights"]["success_dwell"] == 40.0
    assert config["pushing"]["reward_weights"]["success_dwell"] == 20.0  # the original is left alone
    for bad in ("extrinsic_yaw_length", "sigma_zz=1"):
        with pytest.raises(ValueError, match="expected name=value"):
            variant_config(config, bad)
    with pytest.raises(ConfigError, match="sigma_psi"):  # validated like --set
        variant_config(config, "sigma_psi=-1")


def test_reward_ranking_prints_every_controller_under_every_reward(monkeypatch, tmp_path, capsys):
    import yaml

    from quadpush.benchmarks.reward_ranking import main

    monkeypatch.chdir(REPO)
    config = load_config(REPO / "config.yaml")
    config["pushing"]["episode_s"] = 1.0  # 10 high-level steps
    short = tmp_path / "config.yaml"
    short.write_text(yaml.safe_dump(config))
    with pytest.raises(SystemExit):  # an unknown reward name is refused, by name
        main(["--config", str(short), "--variant", "sigma_zz=1"])
    assert "sigma_zz" in capsys.readouterr().err
    main(["--config", str(short), "--episodes", "2", "--gains", "1", "--variant", "extrinsic_yaw_length=1.0",
          "--threads", "1"])
    out = capsys.readouterr().out
    for row in ("| still |", "| scripted |", "| steering 1 |", f"| {short} |", "| extrinsic_yaw_length=1.0 |"):
        assert row in out, row


def test_kernel_reproduction_compares_world_by_world():
    from quadpush.benchmarks.kernel_reproduction import compare_reports

    reference = {"commands": [[0.1, 0.0, 0.2], [0.5, -0.1, 0.0], [0.0, 0.3, -0.4]],
                 "per_world_planar_speed_error": [0.05, 0.08, 0.11], "per_world_yaw_rate_error": [0.1, 0.2, 0.3],
                 "fell": [False, True, False]}
    assert compare_reports(reference, reference) == {
        "worlds": 3, "identical_worlds": 3, "max_error_difference": 0.0, "falls_here": [1], "falls_reference": [1]}
    drifted = {**reference, "per_world_yaw_rate_error": [0.1, 0.2, 0.3 + 1e-12], "fell": [True, True, False]}
    result = compare_reports(drifted, reference)
    assert (result["identical_worlds"], result["falls_here"]) == (1, [0, 1])
    assert 0 < result["max_error_difference"] < 1e-11
    with pytest.raises(ValueError, match="different commands"):
        compare_reports({**reference, "commands": reference["commands"][::-1]}, reference)


def test_update_cost_times_each_setting_in_a_process_of_its_own_where_the_setting_wins(tmp_path):
    import os
    from argparse import ArgumentTypeError, Namespace

    import yaml

    from quadpush.benchmarks import update_cost
    from quadpush.numerics import KERNEL_PINS

    config = yaml.safe_load((REPO / "config.yaml").read_text())
    config["walker"]["train"].update(num_envs=16, hidden_dims=[8])
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    args = Namespace(config=str(tmp_path / "config.yaml"), threads=1, repeats=1)
    pinned = update_cost.run_setting({}, args)
    unpinned = update_cost.run_setting({"MKL_CBWR": "AUTO", "ONEDNN_MAX_CPU_ISA": "SSE41"}, args)
    assert pinned["kernels"] == {name: os.environ.get(name, "") for name in KERNEL_PINS}  # as this process
    assert (unpinned["kernels"]["MKL_CBWR"], unpinned["kernels"]["ONEDNN_MAX_CPU_ISA"]) == ("AUTO", "SSE41")
    assert pinned["seconds"] > 0 and unpinned["seconds"] > 0
    assert update_cost.parse_setting("MKL_CBWR=AUTO,A=b=c") == {"MKL_CBWR": "AUTO", "A": "b=c"}
    with pytest.raises(ArgumentTypeError, match="NAME=VALUE"):
        update_cost.parse_setting("MKL_CBWR")


def test_reference_pushers_walk_on_the_walker_given(monkeypatch):
    from quadpush.benchmarks.reference_pushers import controller_records

    monkeypatch.chdir(REPO)
    config = load_config(REPO / "config.yaml")
    config["pushing"]["episode_s"] = 1.0
    shipped, _ = controller_records(config, "go1", "id", "cuboid", 2, "scripted", threads=1)
    candidate, _ = controller_records(config, "go1", "id", "cuboid", 2, "scripted", threads=1,
                                      walker=str(REPO / "assets/candidates/go1/walker/policy.pt"))
    assert [r["index"] for r in candidate] == [r["index"] for r in shipped]  # the same rows
    assert [r["final_position_error"] for r in candidate] != [r["final_position_error"] for r in shipped]


def test_base_underside_is_the_lowest_corner_of_the_base_colliders_alone():
    import mujoco

    from quadpush.benchmarks.push_contacts import base_underside

    model = mujoco.MjModel.from_xml_string("""
    <mujoco><worldbody><body name="base" pos="0 0 0.5"><freejoint/>
      <geom type="box" size="0.2 0.1 0.05" pos="0 0 -0.02"/>
      <geom type="sphere" size="0.03" pos="0.1 0 -0.06"/>
      <geom type="sphere" size="0.03" pos="0 0 -0.4" contype="0" conaffinity="0"/>
      <body name="leg" pos="0 0 -0.1"><joint type="hinge"/><geom type="capsule" size="0.02 0.2"/></body>
    </body></worldbody></mujoco>""")
    assert base_underside(model, model.body("base").id) == pytest.approx(0.09)


def test_push_contacts_meter_the_robot_bodies_on_the_object_and_split_rows_by_height(monkeypatch):
    from collections import Counter

    import numpy as np

    from quadpush.benchmarks.push_contacts import PushContacts, pushed_objects, report
    from quadpush.objects.variants import sample_variant_table
    from quadpush.scene import build_scene

    monkeypatch.chdir(REPO)
    config = load_config(REPO / "config.yaml")
    config["pushing"]["episode_s"] = 2.0  # 20 high-level steps: the scripted pusher reaches its object
    walker = str(REPO / "assets/pretrained/go1/walker/policy.pt")
    contacts = pushed_objects(config, "go1", "id", "cuboid", 2, 1, walker)
    rows = sample_variant_table(config["objects"], "go1", "id", "cuboid", 2, 0)  # reference_pushers' rows
    np.testing.assert_allclose(contacts.object_heights, [2 * row.hz for row in rows], rtol=1e-6)
    model = build_scene("go1", visual=False).compile()
    robot_bodies = {model.body(b).name for b in range(1, model.nbody)} - {"object"}
    assert contacts.impulse and set(contacts.impulse) <= robot_bodies
    assert all(value > 0 for value in contacts.impulse.values())
    touched = ~np.isnan(contacts.contact_height)
    assert touched.any()  # a contact lands between the floor and the object's top
    assert np.all(contacts.contact_height[touched] > 0)
    assert np.all(contacts.contact_height[touched] < contacts.object_heights[touched] + 0.01)
    teacher = ("teacher", str(REPO / "assets/pretrained/go1/teacher/policy.pt"))
    pushed = pushed_objects(config, "go1", "id", "cuboid", 2, 1, walker, policy=teacher)
    assert [r["final_position_error"] for r in pushed.records] != [r["final_position_error"] for r in contacts.records]

    made_up = PushContacts(records=[{"final_position_error": e} for e in (0.05, 0.3, 0.1)],
                           object_heights=np.array([0.1, 0.2, 0.4]), impulse=Counter(base=3.0, FL_calf=1.0),
                           base_depth=0.05, contact_height=np.array([0.05, np.nan, 0.3]))
    text = report(made_up, height=0.3, distance=0.15)  # underside 0.25 m: rows 1 and 2 below it
    assert "| base | 75.0% |" in text and "| FL_calf | 25.0% |" in text
    assert "| below 0.250 m | 2 | 50.0% |" in text and "| at or above it | 1 | 100.0% |" in text
    assert "| below 0.150 m | 1 | 100.0% |" in report(made_up, height=0.3, distance=0.15, split=0.15)


def test_contact_height_table_groups_rows_as_failure_modes_does_with_the_pushes_height_on_the_object():
    from collections import Counter

    import numpy as np

    from quadpush.benchmarks.push_contacts import PushContacts, contact_height_table
    from quadpush.paper.scoring import Criterion

    def record(radius, half_height, error, early):
        return {"radius": radius, "half_height": half_height, "final_position_error": error,
                "final_yaw_error": 0.0, "early_termination": early, "fell": False}

    # slenderness 0.5, 2.0, 1.0, 3.0: the squat pair is rows 0 and 2, the slender pair rows 1 and 3
    records = [record(0.2, 0.1, 0.05, False), record(0.1, 0.2, 0.5, True),
               record(0.2, 0.2, 0.05, False), record(0.1, 0.3, 0.05, False)]
    contacts = PushContacts(records=records, object_heights=np.array([0.2, 0.4, 0.4, 0.6]), impulse=Counter(),
                            base_depth=0.0, contact_height=np.array([0.1, 0.3, 0.1, np.nan]))
    lines = contact_height_table(contacts, "half_height/radius", Criterion("C1", 0.15, 180.0),
                                 bins=2).splitlines()
    assert lines[2] == "| 0.5-1 | 2 | 0.38 | 0.100 m | 100.0% | 0.0% |"  # (0.1/0.2 + 0.1/0.4) / 2
    assert lines[3] == "| 2-3 | 2 | 0.75 | 0.300 m | 50.0% | 50.0% |"  # the untouched row is left out


def test_yaw_drift_table_reads_each_time_from_running_episodes_only():
    import numpy as np

    from quadpush.benchmarks.yaw_drift import drift_table

    # 3 episodes, 4 steps of 0.5 s; the third ends after its second step
    position = np.array([[1.0, 0.8, 0.4, 0.1], [1.0, 0.6, 0.2, 0.1], [1.0, 0.9, np.nan, np.nan]])
    yaw_deg = np.array([[0.0, 5.0, 20.0, 30.0], [0.0, 10.0, 10.0, 10.0], [0.0, 40.0, np.nan, np.nan]])
    traces = np.stack([position, np.radians(yaw_deg)], -1)
    lines = drift_table(traces, 0.5, 15.0, times_s=(1.0, 2.0, 5.0)).splitlines()
    assert lines[2] == "| 1.0 | 3 | 0.80 | 10.0 | 66.7% |"
    assert lines[3] == "| 2.0 | 2 | 0.10 | 20.0 | 50.0% |"
    assert len(lines) == 4  # 5 s is past the horizon


def test_yaw_drift_goal_yaw_at_object_changes_only_the_goal_yaw():
    from quadpush.benchmarks.yaw_drift import goal_yaw_at_object
    from quadpush.objects.variants import sample_variant_table

    config = load_config(REPO / "config.yaml")
    rows = sample_variant_table(config["objects"], "go1", "id", "cuboid", 3, 0)
    turned = goal_yaw_at_object(rows)
    assert [r.goal_yaw for r in turned] == [r.yaw for r in rows]
    assert all(r.goal_yaw != r.yaw for r in rows)
    assert [dataclasses.replace(t, goal_yaw=r.goal_yaw) for t, r in zip(turned, rows)] == rows


def test_eval_cell_scores_records_as_table3_and_writes_them_where_failure_modes_reads(tmp_path):
    from quadpush.benchmarks.eval_cell import cell_records_path, success_summary
    from quadpush.evaluation.pushing_eval import write_records
    from quadpush.paper.failure_modes import cell_files
    from quadpush.paper.scoring import Criterion

    def record(position: float, yaw: float, early: bool = False) -> dict:
        return {"final_position_error": position, "final_yaw_error": yaw, "early_termination": early}

    records = [record(0.05, 0.1), record(0.12, 0.2), record(0.05, 0.1, early=True), record(0.5, 0.0)]
    criteria = [Criterion("C1", 0.15, 15.0), Criterion("C2", 0.10, 10.0)]
    assert success_summary(records, criteria) == "C1 2/4 (50.0%), C2 1/4 (25.0%)"
    path = cell_records_path(tmp_path, "go1", "teacher", "cuboid")
    write_records(records, path)
    assert cell_files(tmp_path) == [path]


def _cylinder_row(radius: float, half_height: float, friction: float):
    from quadpush.objects.variants import sample_variant_table

    config = load_config(REPO / "config.yaml")
    row = sample_variant_table(config["objects"], "go1", "id", "cylinder", 1, 0)[0]
    return dataclasses.replace(row, radius=radius, half_height=half_height, friction=friction, cx=0.0, cy=0.0, cz=0.0)


@pytest.mark.parametrize("rule, tips", [("max", True), ("own", False)])
def test_tip_or_slide_tips_a_cylinder_the_floor_grips_and_slides_it_on_its_own_friction(rule, tips):
    from quadpush.benchmarks.tip_or_slide import push_until_moved

    # lever (a - c_x) / h = 0.15 / 0.25 = 0.6: below the floor's 1.0, above the object's 0.4
    row = _cylinder_row(radius=0.15, half_height=0.15, friction=0.4)
    outcome = push_until_moved(row, rule, height=0.25, ramp_s=0.1, tilt=0.1, slide=0.02, timestep=0.005)
    assert outcome.lever_ratio == pytest.approx(0.6)
    assert outcome.friction == (1.0 if rule == "max" else 0.4)
    assert outcome.tipped is tips and outcome.predicted_tip is tips


def test_tip_or_slide_caps_the_push_at_the_object_top_and_slides_a_squat_cylinder_under_both_rules():
    from quadpush.benchmarks.tip_or_slide import push_until_moved, summary_rows

    row = _cylinder_row(radius=0.28, half_height=0.10, friction=0.6)  # 0.20 m high, pushed at its top
    outcomes = [push_until_moved(row, rule, height=0.5, ramp_s=0.1, tilt=0.1, slide=0.02, timestep=0.005)
                for rule in ("max", "own")]
    assert [o.lever_ratio for o in outcomes] == [pytest.approx(1.4)] * 2
    assert not any(o.tipped or o.predicted_tip for o in outcomes)
    assert summary_rows(outcomes) == ["| max | 1 | 0 (0.0%) | 0 (0.0%) | 100.0% |",
                                      "| own | 1 | 0 (0.0%) | 0 (0.0%) | 100.0% |"]


def test_training_scaling_trains_each_count_through_the_cli_and_reads_every_ranks_samples(tmp_path, capsys):
    from quadpush.benchmarks import training_scaling

    training_scaling.main(["walker", "go1", "--processes", "1", "2", "--iterations", "4", "--skip", "1",
                           "--weak", "--config", str(REPO / "config.yaml"), "--out", str(tmp_path),
                           "--set", "walker.train.num_envs=8", "--set", "walker.train.num_steps_per_env=4",
                           "--set", "walker.train.hidden_dims=[16]"])
    rows = capsys.readouterr().out.strip().splitlines()
    assert rows[0] == "| processes | samples/s | speed-up | efficiency |"
    assert rows[2].startswith("| 1 | ") and rows[2].endswith(" | 1.00x | 100% |") and rows[3].startswith("| 2 | ")
    # --weak: 8 worlds per rank, 16 in all; the log of rank 0 says its share
    assert "go1 walker: 8 envs" in (tmp_path / "p2" / "train-walker.log").read_text()
    with open(tmp_path / "p2" / "metrics.csv") as f:
        fps = [float(row["Perf/total_fps"]) for row in csv.DictReader(f)]
    assert training_scaling.samples_per_second(tmp_path / "p2" / "metrics.csv", 1) == sorted(fps[1:])[1]  # of 3
    with pytest.raises(SystemExit, match="exists: give a new --out"):
        training_scaling.main(["walker", "go1", "--processes", "1", "--iterations", "3", "--out", str(tmp_path)])


def test_training_scaling_table_gives_speed_up_and_efficiency_over_the_first_count():
    from quadpush.benchmarks.training_scaling import scaling_table

    table = scaling_table([(1, 1000.0), (2, 1800.0), (4, 2000.0)]).splitlines()
    assert table[2:] == ["| 1 | 1,000 | 1.00x | 100% |", "| 2 | 1,800 | 1.80x | 90% |", "| 4 | 2,000 | 2.00x | 50% |"]


def test_physics_kernels_sums_each_kernels_time_per_physics_step_slowest_first():
    from quadpush.benchmarks.physics_kernels import kernel_times

    rows = kernel_times([("solve", 2.0), ("collide", 1.0), ("solve", 4.0), ("integrate", 0.5)], physics_steps=2)
    assert [(r.name, r.ms_per_step, r.launches_per_step) for r in rows] == [
        ("solve", 3.0, 1.0), ("collide", 0.5, 0.5), ("integrate", 0.25, 0.5)]


def test_physics_kernels_solver_settings_become_config_overrides_and_malformed_ones_are_refused():
    import argparse

    from quadpush.benchmarks.physics_kernels import solver_overrides

    assert solver_overrides("model") == []
    assert solver_overrides("10/50") == ["simulation.solver_iterations=10", "simulation.ls_iterations=50"]
    assert solver_overrides("cg,tol=1e-5") == ["simulation.solver=cg", "simulation.solver_tolerance=1.000e-05"]
    assert solver_overrides("10/50,tol=0.0001") == [
        "simulation.solver_iterations=10", "simulation.ls_iterations=50", "simulation.solver_tolerance=1.000e-04"]
    assert solver_overrides("pyramidal,10/50") == [
        "simulation.cone=pyramidal", "simulation.solver_iterations=10", "simulation.ls_iterations=50"]
    for bad in ("10", "10/x", "fast", "tol=", "cg,fast", "model,cg"):
        with pytest.raises(argparse.ArgumentTypeError):
            solver_overrides(bad)


def test_physics_kernels_profiles_the_training_env_on_warps_cpu_device(monkeypatch, capsys):
    from quadpush.benchmarks import physics_kernels

    monkeypatch.chdir(REPO)  # the shipped walker and teacher are read from the repository root
    physics_kernels.main(["--robot", "go1", "--worlds", "2", "--device", "cpu", "--solver", "model",
                          "--warm", "1", "--steps", "1", "--profile-steps", "2"])
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("| go1 |")]
    assert len(rows) == 1
    row = [cell.strip() for cell in rows[0].strip("|").split("|")]
    assert row[:3] == ["go1", "2", "model"] and float(row[3]) > 0.0 and row[4] == "1.00x"
    newton_mean, newton_max = (float(x) for x in row[7].split("/"))
    assert 1.0 <= newton_mean <= newton_max <= 100.0  # Menagerie's cap; kernel timing records CUDA only
    assert 0.0 <= float(row[8].rstrip("%")) <= 100.0
