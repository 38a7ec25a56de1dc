"""Robots: registry, Menagerie loading, fitted colliders, and standing still on a floor."""

from __future__ import annotations

import functools

import mujoco
import numpy as np
import pytest
from scipy.spatial import ConvexHull

from quadpush.robots.colliders import Primitive, fit_capsule, fit_primitive
from quadpush.robots.loading import robot_spec, standing_qpos
from quadpush.robots.registry import ROBOTS, get_robot

VARIANTS = ("primitive", "original")
DT = 0.005
FLOOR = "floor"
# Menagerie's Spot lower-leg collision mesh reaches to 6 mm above its foot-sphere centre,
# so with the soft feet sunk ~1.5 cm the shank tip grazes the floor too (it does so at
# Menagerie's own gains and dt as well). A contact this close to a foot centre counts
# as the foot.
FOOT_TIP_SLACK = 0.015


@functools.cache
def floor_model(name: str, colliders: str) -> mujoco.MjModel:
    spec = robot_spec(name, colliders)
    spec.option.timestep = DT
    spec.worldbody.add_geom(
        name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05], friction=[1.0, 0.005, 0.0001]
    )
    return spec.compile()


def standing_data(model: mujoco.MjModel, name: str) -> mujoco.MjData:
    cfg = get_robot(name)
    data = mujoco.MjData(model)
    data.qpos[:] = standing_qpos(cfg)
    data.ctrl[:] = cfg.default_joint_pos
    mujoco.mj_forward(model, data)
    return data


def foot_bottoms(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> np.ndarray:
    return np.array([data.geom(g).xpos[2] - model.geom(g).size[0] for g in get_robot(name).foot_geoms])


def is_foot_contact(model: mujoco.MjModel, data: mujoco.MjData, name: str, geom: int, point: np.ndarray) -> bool:
    """A foot sphere, or another collider of a foot body within FOOT_TIP_SLACK of its sphere."""
    cfg = get_robot(name)
    if model.geom(geom).name in cfg.foot_geoms:
        return True
    for foot in cfg.foot_geoms:
        foot_id = model.geom(foot).id
        if model.geom_bodyid[foot_id] == model.geom_bodyid[geom]:
            reach = model.geom_size[foot_id, 0] + FOOT_TIP_SLACK
            return bool(np.linalg.norm(point - data.geom_xpos[foot_id]) < reach)
    return False


def support(model: mujoco.MjModel, data: mujoco.MjData, geom: int, direction: np.ndarray) -> float:
    """max over the geom's points p of p . direction (world frame)."""
    centre, rot, size = data.geom_xpos[geom], data.geom_xmat[geom].reshape(3, 3), model.geom_size[geom]
    local = rot.T @ direction
    kind = model.geom_type[geom]
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        extent = size[0]
    elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        extent = abs(local[2]) * size[1] + size[0]
    elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        extent = abs(local[2]) * size[1] + size[0] * np.sqrt(max(0.0, 1.0 - local[2] ** 2))
    elif kind == mujoco.mjtGeom.mjGEOM_BOX:
        extent = np.abs(local) @ size
    elif kind == mujoco.mjtGeom.mjGEOM_MESH:
        vertices = mesh_vertices(model, geom)
        extent = float(np.max(vertices @ local))
    else:
        raise AssertionError(f"unexpected collider type {kind}")
    return float(centre @ direction + extent)


def mesh_vertices(model: mujoco.MjModel, geom: int) -> np.ndarray:
    mesh = model.geom_dataid[geom]
    start = model.mesh_vertadr[mesh]
    return model.mesh_vert[start : start + model.mesh_vertnum[mesh]].astype(float)


def colliders(model: mujoco.MjModel) -> list[int]:
    return [g for g in range(model.ngeom) if model.geom_contype[g] or model.geom_conaffinity[g]]


def quat_to_mat(quat: np.ndarray) -> np.ndarray:
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, quat)
    return rot.reshape(3, 3)


def in_body_frame(model: mujoco.MjModel, geom: int, points: np.ndarray) -> np.ndarray:
    return points @ quat_to_mat(model.geom_quat[geom]).T + model.geom_pos[geom]


def test_unknown_robot_lists_valid_names():
    with pytest.raises(KeyError) as error:
        get_robot("atlas")
    for name in ROBOTS:
        assert name in str(error.value)
    with pytest.raises(KeyError, match="go1"):
        robot_spec("atlas")


def test_unknown_collider_variant():
    with pytest.raises(ValueError, match="primitive"):
        robot_spec("go1", colliders="convex")


def test_robot_spec_returns_independent_copies():
    first = robot_spec("go1")
    first.worldbody.add_geom(name=FLOOR, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05])
    assert robot_spec("go1").geom(FLOOR) is None


@pytest.mark.parametrize("name", ROBOTS)
def test_every_robot_integrates_with_euler(name):
    # Spot's Menagerie model asks for implicitfast, which blows up in contact with a
    # pushed object; the registry overrides it (Go1 and ANYmal-C use Euler already).
    assert floor_model(name, "primitive").opt.integrator == mujoco.mjtIntegrator.mjINT_EULER


@pytest.mark.parametrize("name", ROBOTS)
def test_spec_has_servos_named_feet_and_no_keyframes(name):
    cfg = get_robot(name)
    model = floor_model(name, "original")
    assert model.nkey == 0
    assert model.nu == len(cfg.joint_names) == len(cfg.default_joint_pos) == len(cfg.effort_limit) == 12
    for index, joint in enumerate(cfg.joint_names):
        joint_range = model.jnt_range[model.joint(joint).id]
        assert model.joint(model.actuator_trnid[index, 0]).name == joint
        np.testing.assert_allclose(model.actuator_gainprm[index, 0], cfg.kp)
        np.testing.assert_allclose(model.actuator_biasprm[index, :3], [0.0, -cfg.kp, -cfg.kd])
        effort = cfg.effort_limit[index]
        np.testing.assert_allclose(model.actuator_forcerange[index], [-effort, effort])
        np.testing.assert_allclose(model.actuator_ctrlrange[index], joint_range)
        assert joint_range[0] <= cfg.default_joint_pos[index] <= joint_range[1]
    for geom, body in zip(cfg.foot_geoms, cfg.foot_bodies, strict=True):
        assert model.geom(geom).type == mujoco.mjtGeom.mjGEOM_SPHERE
        assert model.body(model.geom_bodyid[model.geom(geom).id]).name == body
    for body in (cfg.base_body, *cfg.contact_bodies):
        model.body(body)  # raises KeyError if missing


@pytest.mark.parametrize("name", ROBOTS)
def test_standing_height_puts_feet_on_the_floor(name):
    model = floor_model(name, "original")
    bottoms = foot_bottoms(model, standing_data(model, name), name)
    assert abs(bottoms.min()) < 1e-3
    assert bottoms.max() < 1e-3


@pytest.mark.parametrize("colliders_variant", VARIANTS)
@pytest.mark.parametrize("name", ROBOTS)
def test_front_reach_matches_collision_geometry(name, colliders_variant):
    model = floor_model(name, colliders_variant)
    data = standing_data(model, name)
    forward = data.body(get_robot(name).base_body).xmat.reshape(3, 3)[:, 0]
    base = data.body(get_robot(name).base_body).xpos
    floor = model.geom(FLOOR).id
    reach = max(support(model, data, g, forward) for g in colliders(model) if g != floor) - base @ forward
    assert reach == pytest.approx(get_robot(name).front_reach, abs=5e-3)


@pytest.mark.parametrize("colliders_variant", VARIANTS)
@pytest.mark.parametrize("name", ROBOTS)
def test_holds_default_pose_for_5_seconds(name, colliders_variant):
    cfg = get_robot(name)
    model = floor_model(name, colliders_variant)
    data = standing_data(model, name)
    floor = model.geom(FLOOR).id
    contact_bodies = {model.body(body).id for body in cfg.contact_bodies}
    base = model.body(cfg.base_body).id
    for _ in range(round(5.0 / DT)):
        mujoco.mj_step(model, data)
        tilt = np.degrees(np.arccos(np.clip(data.xmat[base][8], -1.0, 1.0)))
        assert tilt < 10.0, f"base tilted {tilt:.1f} deg at t={data.time:.2f}"
        for contact in data.contact:
            if floor not in contact.geom:
                continue
            other = int(contact.geom[0] if contact.geom[1] == floor else contact.geom[1])
            body = model.geom_bodyid[other]
            assert body not in contact_bodies, f"{model.body(body).name} on the floor at t={data.time:.2f}"
            assert is_foot_contact(model, data, name, other, contact.pos), (
                f"geom {other} on {model.body(body).name} touches the floor at t={data.time:.2f}"
            )
    assert data.qpos[2] == pytest.approx(cfg.standing_height, rel=0.15)


def test_anymal_standing_pose_is_settled():
    model = floor_model("anymal_c", "primitive")
    data = standing_data(model, "anymal_c")
    mujoco.mj_step(model, data, nstep=round(1.0 / DT))
    assert np.all(np.abs(foot_bottoms(model, data, "anymal_c")) < 0.02)


@pytest.mark.parametrize("name", ["go1", "anymal_c"])
def test_go1_and_anymal_already_collide_through_primitives(name):
    primitive, original = floor_model(name, "primitive"), floor_model(name, "original")
    assert not any(original.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in colliders(original))
    np.testing.assert_array_equal(primitive.geom_type, original.geom_type)
    np.testing.assert_allclose(primitive.geom_size, original.geom_size)


def test_primitive_spot_has_no_mesh_colliders():
    primitive, original = floor_model("spot", "primitive"), floor_model("spot", "original")
    assert not any(primitive.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in colliders(primitive))
    assert sum(original.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in colliders(original)) == 9
    # Visual meshes stay; the now unused collision meshes are dropped.
    visual = [g for g in range(original.ngeom) if g not in colliders(original)]
    np.testing.assert_array_equal(primitive.geom_type[visual], original.geom_type[visual])
    assert primitive.nmesh == original.nmesh - 5
    assert primitive.body_subtreemass[1] == pytest.approx(original.body_subtreemass[1])
    kept = ("geom_bodyid", "geom_friction", "geom_contype", "geom_conaffinity", "geom_condim", "geom_priority")
    for attribute in kept:
        np.testing.assert_array_equal(getattr(primitive, attribute), getattr(original, attribute))


def test_primitive_spot_covers_original_meshes():
    primitive, original = floor_model("spot", "primitive"), floor_model("spot", "original")
    rng = np.random.default_rng(0)
    for geom in colliders(original):
        if original.geom_type[geom] != mujoco.mjtGeom.mjGEOM_MESH:
            continue
        vertices = in_body_frame(original, geom, mesh_vertices(original, geom))
        fitted = Primitive(
            mujoco.mjtGeom(primitive.geom_type[geom]),
            primitive.geom_size[geom],
            primitive.geom_pos[geom],
            quat_to_mat(primitive.geom_quat[geom]),
        )
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        corners = fitted.corners()
        sides = np.minimum(hi, corners.max(axis=0)) - np.maximum(lo, corners.min(axis=0))
        overlap = np.prod(np.clip(sides, 0.0, None))
        assert overlap / np.prod(hi - lo) > 0.8
        hull = ConvexHull(vertices)
        samples = lo + (hi - lo) * rng.random((20000, 3))
        inside = np.all(samples @ hull.equations[:, :3].T + hull.equations[:, 3] <= 0, axis=1)
        assert np.mean(fitted.contains(samples[inside])) > 0.9
        assert primitive_volume(fitted) < 2.0 * hull.volume


def primitive_volume(primitive: Primitive) -> float:
    if primitive.type == mujoco.mjtGeom.mjGEOM_BOX:
        return float(8 * np.prod(primitive.size))
    radius, half_length = primitive.size[:2]
    return float(np.pi * radius**2 * (2 * half_length + 4 * radius / 3))


def test_fit_primitive_picks_the_matching_shape():
    rng = np.random.default_rng(1)
    # A long round rod is a capsule; a flat slab is a box.
    angle = rng.uniform(0, 2 * np.pi, 400)
    rod = np.column_stack([0.05 * np.cos(angle), 0.05 * np.sin(angle), rng.uniform(-0.3, 0.3, 400)])
    slab = rng.uniform(-1, 1, (400, 3)) * [0.3, 0.2, 0.02]
    assert fit_primitive(rod).type == mujoco.mjtGeom.mjGEOM_CAPSULE
    assert fit_primitive(slab).type == mujoco.mjtGeom.mjGEOM_BOX
    capsule = fit_capsule(rod)
    assert capsule.size[0] == pytest.approx(0.05, abs=5e-3)
    assert capsule.size[0] + capsule.size[1] == pytest.approx(0.3, abs=1e-2)
