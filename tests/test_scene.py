"""Scene assembly: every robot with every object family compiles and steps."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
import yaml

from quadpush.objects.decompose import build_prototype
from quadpush.objects.families import PRIMITIVE_FAMILIES
from quadpush.objects.shapes import prototype_params
from quadpush.objects.variants import sample_variant_table
from quadpush.robots.loading import standing_qpos
from quadpush.robots.registry import get_robot
from quadpush.scene import GOAL_BODY, OBJECT_BODY, build_scene
from quadpush.sim.layout import scene_layout
from snakemake_helpers import REPO

OBJECTS = yaml.safe_load((REPO / "config.yaml").read_text())["objects"]
FAST_COACD = {"threshold": 0.1, "max_convex_hull": 8, "preprocess_resolution": 20, "mcts_iterations": 10, "seed": 0}


@pytest.fixture(scope="module")
def chair():
    params = prototype_params("chair", OBJECTS["unseen"]["shapes"]["chair"], 0, 0)
    return build_prototype("chair", params, FAST_COACD)


def _step_scene(spec: mujoco.MjSpec, robot: str, seconds: float = 0.5) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = spec.compile()
    data = mujoco.MjData(model)
    cfg = get_robot(robot)
    data.qpos[:19] = standing_qpos(cfg)
    data.qpos[0] = -1.0  # a metre behind the object
    data.ctrl[:] = cfg.default_joint_pos
    for _ in range(int(seconds / model.opt.timestep)):
        mujoco.mj_step(model, data)
    assert np.all(np.isfinite(data.qpos))
    return model, data


@pytest.mark.parametrize("robot", ["go1", "anymal_c", "spot"])
@pytest.mark.parametrize("family", PRIMITIVE_FAMILIES)
def test_primitive_scene_compiles_and_steps(robot, family):
    variant = sample_variant_table(OBJECTS, robot, "id", family, 1, 0)[0]
    model, data = _step_scene(build_scene(robot, variant), robot)
    layout = scene_layout(model, get_robot(robot).base_body)
    assert layout.object_qpos == 19 and layout.has_primitive_pair and layout.goal_mocap == 0
    active = layout.box_geom if family == "cuboid" else layout.cylinder_geom
    assert model.geom_size[active][0] > 0.05
    # The object rests on the floor: its centre stays at its half height.
    half_height = variant.hz if family == "cuboid" else variant.half_height
    assert data.qpos[21] == pytest.approx(half_height, abs=5e-3)
    assert model.body_mass[model.body(OBJECT_BODY).id] == pytest.approx(variant.mass)


@pytest.mark.parametrize("family", PRIMITIVE_FAMILIES)
@pytest.mark.parametrize("object_friction", ["max", "own"])
def test_object_friction_decides_the_friction_of_the_object_floor_contact(family, object_friction):
    variant = sample_variant_table(OBJECTS, "go1", "id", family, 1, 0)[0]
    assert variant.friction < 1.0  # below the floor's, so the two settings differ
    model, data = _step_scene(build_scene("go1", variant, object_friction=object_friction), "go1")
    layout = scene_layout(model, get_robot("go1").base_body)
    active, inactive = ((layout.box_geom, layout.cylinder_geom) if family == "cuboid"
                        else (layout.cylinder_geom, layout.box_geom))
    floor = model.geom("floor").id
    frictions = [data.contact[i].friction[0] for i in range(data.ncon)
                 if {data.contact[i].geom1, data.contact[i].geom2} == {floor, active}]
    assert frictions
    expected = 1.0 if object_friction == "max" else variant.friction
    assert frictions == pytest.approx([expected] * len(frictions))
    # the 1 mm collider of the other family carries the same priority, for when a world switches
    assert model.geom_priority[inactive] == model.geom_priority[active]
    robot_priorities = model.geom_priority[model.geom_bodyid != model.body(OBJECT_BODY).id]
    assert (model.geom_priority[active] > robot_priorities.max()) == (object_friction == "own")


def test_unknown_object_friction_setting_is_refused():
    variant = sample_variant_table(OBJECTS, "go1", "id", "cuboid", 1, 0)[0]
    with pytest.raises(ValueError, match="object_friction"):
        build_scene("go1", variant, object_friction="min")


@pytest.mark.parametrize("robot", ["go1", "anymal_c", "spot"])
def test_decomposed_chair_scene_compiles_and_steps(robot, chair):
    footprints = {f"chair_{k}": chair.footprint_radius() for k in range(OBJECTS["unseen"]["prototypes_per_shape"])}
    rows = sample_variant_table(OBJECTS, robot, "unseen", "chair", 10, 0, footprints)
    variant = next(r for r in rows if r.prototype == "chair_0")
    model, data = _step_scene(build_scene(robot, variant, chair), robot)
    body = model.body(OBJECT_BODY).id
    colliders = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]
    assert len(colliders) == len(chair.parts) >= 3
    assert all(model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in colliders)
    assert data.xpos[body][2] == pytest.approx(model.body_pos[body][2], abs=0.01)  # resting, not falling


def test_goal_marker_has_no_contacts():
    variant = sample_variant_table(OBJECTS, "go1", "id", "cuboid", 1, 0)[0]
    model = build_scene("go1", variant).compile()
    goal = model.body(GOAL_BODY).id
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == goal]
    assert geoms and all(model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0 for g in geoms)


def test_locomotion_scene_without_visuals_is_small():
    full = build_scene("go1").compile()
    bare = build_scene("go1", visual=False).compile()
    assert full.nmesh > 0 and bare.nmesh == 0
    assert scene_layout(bare, "trunk").object_body is None
    assert len(scene_layout(bare, "trunk").foot_sensor_adr) == 4


def test_solver_settings_from_config_reach_the_compiled_model_and_default_to_the_models_own():
    from quadpush.cli import apply_overrides
    from quadpush.config import load_config
    from quadpush.scene import physics_options

    config = load_config(REPO / "config.yaml")
    default = build_scene("go1", visual=False, **physics_options(config["simulation"])).compile()
    assert (default.opt.iterations, default.opt.ls_iterations) == (100, 50)  # Menagerie's
    capped_cfg = apply_overrides(config, ["simulation.solver_iterations=10", "simulation.ls_iterations=8"])
    capped = build_scene("go1", visual=False, **physics_options(capped_cfg["simulation"])).compile()
    assert (capped.opt.iterations, capped.opt.ls_iterations) == (10, 8)
    assert capped.opt.timestep == default.opt.timestep == config["simulation"]["timestep"]
    assert (default.opt.solver, default.opt.tolerance) == (mujoco.mjtSolver.mjSOL_NEWTON, 1e-8)
    cg_cfg = apply_overrides(config, ["simulation.solver=cg", "simulation.solver_tolerance=1.0e-5"])
    cg = build_scene("go1", visual=False, **physics_options(cg_cfg["simulation"])).compile()
    assert (cg.opt.solver, cg.opt.tolerance) == (mujoco.mjtSolver.mjSOL_CG, 1e-5)
    assert (cg.opt.iterations, cg.opt.ls_iterations) == (100, 50)
    assert default.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC  # Menagerie's
    pyramidal_cfg = apply_overrides(config, ["simulation.cone=pyramidal"])
    pyramidal = build_scene("go1", visual=False, **physics_options(pyramidal_cfg["simulation"])).compile()
    assert pyramidal.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
