"""Object families, variant tables, shapes, CoACD prototypes and the MuJoCo object body."""

from __future__ import annotations

import copy
from pathlib import Path

import mujoco
import numpy as np
import pytest
import trimesh
import yaml

from quadpush.objects.decompose import Prototype, build_prototype, load_prototype, save_prototype
from quadpush.objects.families import (
    PRIMITIVE_FAMILIES,
    PRIMITIVE_SUITES,
    UNSEEN_SUITE,
    prototype_ids,
    sampling_spec,
    suite_families,
    unseen_families,
)
from quadpush.objects.mjcf import add_object
from quadpush.objects.ranges import Range, outside, parse_range
from quadpush.objects.shapes import build_shape, load_user_mesh, prototype_params, sample_shape_params
from quadpush.objects.variants import (
    COLUMNS,
    ObjectVariant,
    read_variant_table,
    sample_variant_table,
    write_variant_table,
)

ROOT = Path(__file__).parents[1]
CONFIG = yaml.safe_load(open(ROOT / "config.yaml"))
OBJECTS = CONFIG["objects"]
FOOTPRINTS = {f"{f}_{k}": 0.3 for f in unseen_families(OBJECTS) for k in range(OBJECTS["unseen"]["prototypes_per_shape"])}
# Much cheaper than the config's settings (about 1.5 s instead of 6 s for a chair).
FAST_COACD = dict(OBJECTS["coacd"], preprocess_resolution=20, mcts_iterations=10)


def test_outside_samples_lie_outside_id_and_inside_outer() -> None:
    rng = np.random.default_rng(0)
    sampler = outside("k", Range(0.18, 0.80), Range(0.30, 0.55))
    x = np.array([sampler.sample(rng) for _ in range(5000)])
    assert np.all((x >= 0.18) & (x <= 0.80))
    assert not np.any((x > 0.30) & (x < 0.55))
    # Lengths-weighted: 0.12 below vs 0.25 above.
    assert abs(np.mean(x < 0.30) - 0.12 / 0.37) < 0.03


@pytest.mark.parametrize("robot", CONFIG["robots"])
def test_ood_tables_sample_outside_scaled_id_ranges(robot: str) -> None:
    scale = OBJECTS["robot_scale"][robot]
    cub = OBJECTS["families"]["cuboid"]
    geo = sample_variant_table(OBJECTS, robot, "ood_geometry", "cuboid", 300, 1)
    lo, hi = (v * scale["size_scale"] for v in cub["id"]["size_x"])
    olo, ohi = (v * scale["size_scale"] for v in cub["ood_geometry"]["size_x"])
    sx = np.array([2 * r.hx for r in geo])
    assert np.all((sx >= olo - 1e-12) & (sx <= ohi + 1e-12)) and not np.any((sx > lo) & (sx < hi))
    mlo, mhi = (v * scale["mass_scale"] for v in cub["id"]["mass"])
    assert all(mlo <= r.mass <= mhi for r in geo)

    phys = sample_variant_table(OBJECTS, robot, "ood_physics", "cuboid", 300, 1)
    assert not any(mlo < r.mass < mhi for r in phys)
    flo, fhi = cub["id"]["friction"]
    assert not any(flo < r.friction < fhi for r in phys)
    assert all(lo <= 2 * r.hx <= hi for r in phys)


def test_empty_range_error_names_key() -> None:
    with pytest.raises(ValueError, match="size_x"):
        parse_range("size_x", [0.5, 0.5])
    cfg = copy.deepcopy(OBJECTS)
    cfg["families"]["cylinder"]["id"]["mass"] = [4.0, 1.0]
    with pytest.raises(ValueError, match="cylinder.id.mass"):
        sample_variant_table(cfg, "go1", "id", "cylinder", 5, 0)


def test_ood_range_must_extend_past_id() -> None:
    cfg = copy.deepcopy(OBJECTS)
    cfg["families"]["cuboid"]["ood_geometry"]["size_y"] = [0.30, 0.80]
    with pytest.raises(ValueError, match="cuboid.ood_geometry.size_y"):
        sampling_spec(cfg, "cuboid", "ood_geometry", "go1")


def test_integer_keys_sample_inclusive_integers() -> None:
    rng = np.random.default_rng(0)
    star = OBJECTS["unseen"]["shapes"]["star_prism"]
    points = {sample_shape_params(star, rng)["points"] for _ in range(50)}
    assert points == {5, 6}


def test_families_per_suite() -> None:
    for suite in PRIMITIVE_SUITES:
        assert suite_families(OBJECTS, suite) == list(PRIMITIVE_FAMILIES)
    cfg = copy.deepcopy(OBJECTS)
    cfg["unseen"]["meshes"] = {"zz_mug": {"path": "m.obj", "scale": 1.0}, "a_vase": {"path": "v.stl", "scale": 1.0}}
    assert unseen_families(cfg) == ["chair", "l_block", "star_prism", "a_vase", "zz_mug"]
    assert suite_families(cfg, UNSEEN_SUITE) == unseen_families(cfg)
    assert prototype_ids(cfg, "a_vase") == ["a_vase_0", "a_vase_1", "a_vase_2"]


def test_unseen_com_offset_scaled() -> None:
    cfg = copy.deepcopy(OBJECTS)
    cfg["unseen"]["com_offset"] = [-0.03, 0.03]
    rows = sample_variant_table(cfg, "spot", UNSEEN_SUITE, "chair", 200, 0, FOOTPRINTS)
    com = np.array([[r.cx, r.cy, r.cz] for r in rows])
    assert np.all(np.abs(com) <= 0.03 * 1.6) and np.abs(com).max() > 0.03


def test_tables_deterministic_per_seed() -> None:
    a = sample_variant_table(OBJECTS, "go1", "id", "cuboid", 50, 3)
    assert a == sample_variant_table(OBJECTS, "go1", "id", "cuboid", 50, 3)
    assert a != sample_variant_table(OBJECTS, "go1", "id", "cuboid", 50, 4)
    # Rows do not depend on the table length.
    assert a[:10] == sample_variant_table(OBJECTS, "go1", "id", "cuboid", 10, 3)


def test_csv_round_trip_exact(tmp_path: Path) -> None:
    rows = sample_variant_table(OBJECTS, "anymal_c", "ood_physics", "cylinder", 40, 0)
    rows += sample_variant_table(OBJECTS, "anymal_c", UNSEEN_SUITE, "star_prism", 40, 0, FOOTPRINTS)
    path = tmp_path / "table.csv"
    write_variant_table(rows, path)
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    assert read_variant_table(path) == rows


def test_bad_table_error_names_file(tmp_path: Path) -> None:
    path = tmp_path / "bad_table.csv"
    write_variant_table(sample_variant_table(OBJECTS, "go1", "id", "cuboid", 3, 0), path)
    lines = path.read_text().splitlines()
    path.write_text("\n".join([lines[0].replace("mass", "weight"), *lines[1:]]))
    with pytest.raises(ValueError, match="bad_table.csv"):
        read_variant_table(path)
    path.write_text("\n".join([lines[0], lines[1].replace(",box,", ",sphere,")]))
    with pytest.raises(ValueError, match="bad_table.csv:2"):
        read_variant_table(path)


def test_full_tables_build_for_every_robot_and_suite() -> None:
    n = OBJECTS["variants_per_suite"]
    for robot in CONFIG["robots"]:
        for suite in PRIMITIVE_SUITES:
            for family in PRIMITIVE_FAMILIES:
                rows = sample_variant_table(OBJECTS, robot, suite, family, n, 0)
                assert len(rows) == n and len({r.seed for r in rows}) > n - 5
        for family in unseen_families(OBJECTS):
            rows = sample_variant_table(OBJECTS, robot, UNSEEN_SUITE, family, n, 0, FOOTPRINTS)
            assert {r.prototype for r in rows} == {f"{family}_{k}" for k in range(OBJECTS["unseen"]["prototypes_per_shape"])}


def test_episode_initial_conditions_in_config_ranges() -> None:
    ep = OBJECTS["episode"]
    s = OBJECTS["robot_scale"]["spot"]["size_scale"]
    for r in sample_variant_table(OBJECTS, "spot", "id", "cuboid", 200, 0):
        gap = np.hypot(r.robot_x, r.robot_y) - np.hypot(r.hx, r.hy)
        assert ep["robot_distance"][0] * s <= gap <= ep["robot_distance"][1] * s
        assert ep["goal_distance"][0] * s <= np.hypot(r.goal_x, r.goal_y) <= ep["goal_distance"][1] * s
        facing = np.arctan2(-r.robot_y, -r.robot_x)
        assert abs(np.angle(np.exp(1j * (r.robot_yaw - facing)))) <= ep["robot_heading_noise"] + 1e-9
        offset = np.angle(np.exp(1j * (r.goal_yaw - r.yaw)))
        assert ep["goal_yaw_offset"][0] - 1e-9 <= offset <= ep["goal_yaw_offset"][1] + 1e-9
        assert -np.pi <= r.yaw < np.pi


def test_unseen_table_needs_footprints() -> None:
    with pytest.raises(ValueError, match="footprint radius"):
        sample_variant_table(OBJECTS, "go1", UNSEEN_SUITE, "chair", 3, 0)


@pytest.mark.parametrize("shape", sorted(OBJECTS["unseen"]["shapes"]))
def test_shapes_rest_on_floor_centred(shape: str) -> None:
    mesh = build_shape(shape, prototype_params(shape, OBJECTS["unseen"]["shapes"][shape], 0, 0))
    lo, hi = mesh.bounds
    assert mesh.volume > 0 and lo[2] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(lo[:2], -hi[:2], atol=1e-12)


@pytest.fixture(scope="module")
def chair() -> tuple[trimesh.Trimesh, Prototype]:
    params = prototype_params("chair", OBJECTS["unseen"]["shapes"]["chair"], 0, 0)
    return build_shape("chair", params), build_prototype("chair", params, FAST_COACD)


def test_chair_prototype_parts_inside_bounding_box(chair: tuple[trimesh.Trimesh, Prototype]) -> None:
    mesh, proto = chair
    assert len(proto.parts) >= 3
    lo, hi = mesh.bounds
    tol = 0.02  # CoACD's voxel remesh at resolution 20 can overshoot by a fraction of a voxel
    for part in proto.parts:
        assert np.all(part.vertices >= lo - tol) and np.all(part.vertices <= hi + tol)
        assert trimesh.Trimesh(part.vertices, part.faces).is_convex


def test_prototype_json_round_trip_exact(chair: tuple[trimesh.Trimesh, Prototype], tmp_path: Path) -> None:
    _, proto = chair
    save_prototype(proto, tmp_path / "chair_0.json")
    back = load_prototype(tmp_path / "chair_0.json")
    assert (back.shape, back.params, back.volume) == (proto.shape, proto.params, proto.volume)
    assert np.array_equal(back.com, proto.com) and np.array_equal(back.inertia, proto.inertia)
    assert len(back.parts) == len(proto.parts)
    for a, b in zip(back.parts, proto.parts):
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)


def _compiled_inertial(variant: ObjectVariant, prototype: Prototype | None = None) -> tuple[float, np.ndarray, np.ndarray, mujoco.MjModel]:
    """(mass, CoM in the body frame, 3x3 inertia about the CoM in the body frame) as compiled."""
    spec = mujoco.MjSpec()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    add_object(spec, variant, prototype)
    model = spec.compile()
    body = model.body("object").id
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[body])
    rot = rot.reshape(3, 3)
    return model.body_mass[body], model.body_ipos[body].copy(), rot @ np.diag(model.body_inertia[body]) @ rot.T, model


def _resting_contacts(model: mujoco.MjModel) -> np.ndarray:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return np.array([data.contact[i].dist for i in range(data.ncon)])


def test_box_body_matches_analytic_inertia() -> None:
    v = sample_variant_table(OBJECTS, "spot", "ood_geometry", "cuboid", 1, 0)[0]
    mass, ipos, inertia, model = _compiled_inertial(v)
    a, b, c = 2 * v.hx, 2 * v.hy, 2 * v.hz
    expected = v.mass / 12 * np.diag([b**2 + c**2, a**2 + c**2, a**2 + b**2])
    assert mass == pytest.approx(v.mass)
    np.testing.assert_allclose(ipos, [v.cx, v.cy, v.cz], atol=1e-12)
    np.testing.assert_allclose(inertia, expected, rtol=1e-9, atol=1e-12)
    geom = model.geom("object_collider")
    np.testing.assert_allclose(geom.friction, [v.friction, 0.005, 0.0001])
    contacts = _resting_contacts(model)
    assert len(contacts) >= 3 and np.all(np.abs(contacts) < 1e-9)


def test_cylinder_body_matches_analytic_inertia() -> None:
    v = sample_variant_table(OBJECTS, "anymal_c", "id", "cylinder", 1, 0)[0]
    mass, ipos, inertia, model = _compiled_inertial(v)
    r, h = v.radius, 2 * v.half_height
    side = v.mass * (3 * r**2 + h**2) / 12
    assert mass == pytest.approx(v.mass)
    np.testing.assert_allclose(ipos, [v.cx, v.cy, v.cz], atol=1e-12)
    np.testing.assert_allclose(inertia, np.diag([side, side, v.mass * r**2 / 2]), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.geom("object_collider").size[:2], [v.radius, v.half_height])
    assert np.all(np.abs(_resting_contacts(model)) < 1e-9)


def test_chair_body_matches_source_mesh_inertia(chair: tuple[trimesh.Trimesh, Prototype]) -> None:
    mesh, proto = chair
    v = next(r for r in sample_variant_table(OBJECTS, "spot", UNSEEN_SUITE, "chair", 20, 0, FOOTPRINTS) if r.prototype == "chair_0")
    mass, ipos, inertia, model = _compiled_inertial(v, proto)
    scaled = mesh.copy()
    scaled.apply_scale(v.scale)
    props = trimesh.triangles.mass_properties(scaled.triangles, density=v.mass / scaled.volume)
    assert mass == pytest.approx(v.mass)
    np.testing.assert_allclose(ipos, props.center_mass + [v.cx, v.cy, v.cz], atol=1e-9)
    np.testing.assert_allclose(inertia, props.inertia, rtol=1e-7, atol=1e-9)
    assert model.ngeom == 1 + len(proto.parts)
    assert np.all(np.abs(_resting_contacts(model)) < 1e-6)


def test_user_mesh_loads_scaled_and_recentred(tmp_path: Path) -> None:
    path = tmp_path / "crate.stl"
    box = trimesh.creation.box(extents=[0.2, 0.3, 0.4])
    box.apply_translation([1.0, 2.0, 3.0])
    box.export(path)
    mesh = load_user_mesh(path, 2.0)
    np.testing.assert_allclose(mesh.bounds, [[-0.2, -0.3, 0.0], [0.2, 0.3, 0.8]], atol=1e-6)


def test_bad_mesh_path_error_names_file(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="no_such_mesh.obj"):
        load_user_mesh(tmp_path / "no_such_mesh.obj", 1.0)
    sheet = tmp_path / "open_sheet.obj"
    trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]).export(sheet)
    with pytest.raises(ValueError, match="open_sheet.obj"):
        load_user_mesh(sheet, 1.0)
