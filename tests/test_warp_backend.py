"""WarpBackend on Warp's CPU device: per-world objects, solver history, zero-copy views."""

from __future__ import annotations

import numpy as np
import pytest
import torch
import yaml

from quadpush.objects.variants import sample_variant_table
from quadpush.robots.loading import standing_qpos
from quadpush.robots.registry import get_robot
from quadpush.scene import INACTIVE_SIZE, build_scene
from quadpush.sim.object_params import ObjectBatch, batch_from_variants
from quadpush.sim.warp_backend import WarpBackend
from snakemake_helpers import REPO

OBJECTS = yaml.safe_load((REPO / "config.yaml").read_text())["objects"]
GO1 = get_robot("go1")
NUM_WORLDS = 4
SUBSTEPS = 4


@pytest.fixture(scope="module")
def scene():
    """The compiled box scene and four objects that differ from its own (2 boxes, 2 cylinders)."""
    boxes = sample_variant_table(OBJECTS, "go1", "id", "cuboid", 8, 0)
    cylinders = sample_variant_table(OBJECTS, "go1", "id", "cylinder", 8, 0)
    model = build_scene("go1", boxes[0], visual=False).compile()
    return model, batch_from_variants([boxes[1], boxes[2], cylinders[0], cylinders[1]])


@pytest.fixture(scope="module")
def backend(scene) -> WarpBackend:
    model, objects = scene
    backend = WarpBackend(model, NUM_WORLDS, GO1.base_body, SUBSTEPS, device="cpu")
    backend.set_objects(torch.arange(NUM_WORLDS), objects)
    return backend


def _drop_objects(backend: WarpBackend, objects: ObjectBatch, height: float) -> None:
    """Robots standing 3 m away; each object upright `height` above its resting height."""
    layout = backend.layout
    backend.qpos[:, :19] = torch.from_numpy(standing_qpos(GO1)).float()
    backend.qpos[:, 0] = -3.0
    pose = torch.zeros(NUM_WORLDS, 7)
    pose[:, 2] = objects.rest_z + height
    pose[:, 3] = 1.0
    backend.qpos[:, layout.object_qpos : layout.object_qpos + 7] = pose
    backend.qvel[:] = 0.0
    backend.ctrl[:] = torch.tensor(GO1.default_joint_pos)
    backend.reset_worlds(torch.arange(NUM_WORLDS))


def test_views_are_zero_copy_float32(backend):
    d = backend.data
    views = {
        "qpos": (backend.qpos, d.qpos), "qvel": (backend.qvel, d.qvel), "ctrl": (backend.ctrl, d.ctrl),
        "xfrc_applied": (backend.xfrc_applied, d.xfrc_applied), "sensordata": (backend.sensordata, d.sensordata),
    }
    for name, (view, array) in views.items():
        assert view.data_ptr() == array.ptr, name
        assert view.dtype == torch.float32 and view.device == backend.device == torch.device("cpu"), name
    assert backend.xfrc_applied.shape == (NUM_WORLDS, backend.layout.nbody, 6)
    saved = backend.qpos[2, 0].item()
    backend.qpos[2, 0] = 1.25
    assert d.qpos.numpy()[2, 0] == 1.25
    backend.qpos[2, 0] = saved
    backend.xfrc_applied[1, backend.layout.object_body, 5] = 3.0
    assert d.xfrc_applied.numpy()[1, backend.layout.object_body][5] == 3.0
    backend.xfrc_applied[:] = 0.0


def test_set_objects_writes_each_worlds_model_fields(backend, scene):
    _, objects = scene
    m, layout = backend.model, backend.layout
    body, box, cyl = layout.object_body, layout.box_geom, layout.cylinder_geom
    half = objects.half_extents.numpy()
    is_box = np.array([True, True, False, False])
    np.testing.assert_allclose(m.body_mass.numpy()[:, body], objects.mass.numpy(), rtol=1e-6)
    np.testing.assert_allclose(m.body_ipos.numpy()[:, body], objects.com.numpy(), rtol=1e-6)
    np.testing.assert_allclose(m.body_inertia.numpy()[:, body], objects.inertia.numpy(), rtol=1e-6)
    np.testing.assert_array_equal(m.body_iquat.numpy()[:, body], np.tile([1.0, 0.0, 0.0, 0.0], (NUM_WORLDS, 1)))
    np.testing.assert_allclose(m.geom_friction.numpy()[:, [box, cyl], 0], objects.friction.numpy()[:, None].repeat(2, 1),
                               rtol=1e-6)
    size = m.geom_size.numpy()
    np.testing.assert_allclose(size[is_box, box], half[is_box], rtol=1e-6)
    np.testing.assert_allclose(size[is_box, cyl, :2], INACTIVE_SIZE, rtol=1e-6)
    np.testing.assert_allclose(size[~is_box, cyl, :2], half[~is_box][:, [0, 2]], rtol=1e-6)
    np.testing.assert_allclose(size[~is_box, box], INACTIVE_SIZE, rtol=1e-6)
    # MuJoCo Warp's AABB is (centre, half size) per geom; the centre stays at the origin.
    aabb = m.geom_aabb.numpy()
    assert aabb.shape == (NUM_WORLDS, layout.object_geoms[-1] + 1, 2, 3)
    np.testing.assert_allclose(aabb[is_box, box, 1], half[is_box], rtol=1e-6)
    np.testing.assert_allclose(aabb[~is_box, cyl, 1], half[~is_box], rtol=1e-6)
    np.testing.assert_array_equal(aabb[:, [box, cyl], 0], 0.0)
    np.testing.assert_allclose(m.geom_rbound.numpy()[is_box, box], np.linalg.norm(half[is_box], axis=1), rtol=1e-6)
    np.testing.assert_allclose(m.geom_rbound.numpy()[~is_box, cyl], np.linalg.norm(half[~is_box][:, [0, 2]], axis=1),
                               rtol=1e-6)


def test_each_object_comes_to_rest_at_its_own_half_height(backend, scene):
    _, objects = scene
    rest = objects.rest_z
    assert torch.diff(rest.sort().values).min() > 0.005  # four distinct heights
    _drop_objects(backend, objects, height=0.03)
    for _ in range(40):  # 0.8 s
        backend.step()
    layout = backend.layout
    z = backend.qpos[:, layout.object_qpos + 2].double()
    torch.testing.assert_close(z, rest, atol=1e-3, rtol=0.0)  # measured: 0.04-0.08 mm into the floor
    assert backend.qvel[:, layout.object_qvel : layout.object_qvel + 6].abs().max() < 0.05


def test_reset_worlds_clears_warmstart_of_those_worlds_only(backend, scene):
    _, objects = scene
    _drop_objects(backend, objects, height=0.0)
    backend.step()
    backend.step()
    warmstart = backend.data.qacc_warmstart.numpy()
    assert np.all(np.abs(warmstart).max(axis=1) > 0.0)
    backend.reset_worlds(torch.tensor([1, 3]))
    warmstart = backend.data.qacc_warmstart.numpy()
    assert np.all(warmstart[[1, 3]] == 0.0)
    assert np.all(np.abs(warmstart[[0, 2]]).max(axis=1) > 0.0)
    np.testing.assert_array_equal(backend.data.time.numpy()[[1, 3]], 0.0)


def test_contact_overflow_raises(scene):
    model, _ = scene
    backend = WarpBackend(model, 2, GO1.base_body, SUBSTEPS, device="cpu", nconmax=1)
    backend.qpos[:, :19] = torch.from_numpy(standing_qpos(GO1)).float()
    backend.qpos[:, 0] = -1.0
    with pytest.raises(RuntimeError, match="raise nconmax"):
        backend.step()


def test_solves_stopped_at_the_iteration_caps_are_flagged_without_a_print_per_world(capfd):
    import mujoco_warp as mjw

    boxes = sample_variant_table(OBJECTS, "go1", "id", "cuboid", 1, 0)
    model = build_scene("go1", boxes[0], visual=False,
                        solver_options={"solver_iterations": 1, "ls_iterations": 1}).compile()
    backend = WarpBackend(model, 2, GO1.base_body, SUBSTEPS, device="cpu")
    backend.qpos[:, :19] = torch.from_numpy(standing_qpos(GO1)).float()
    backend.qpos[:, 0] = -3.0
    backend.qpos[:, 2] += 0.05  # dropped onto its feet: contacts a single iteration does not solve
    for _ in range(3):
        backend.step()
    overflow = backend.data.overflow.numpy()
    assert np.all(overflow & int(mjw.OverflowType.ITERATIONS))
    assert "limit reached" not in capfd.readouterr().out


def test_graph_replay_sees_objects_set_after_capture(scene):
    """The CUDA path captures step() once; later set_objects calls must reach the replay.

    CI has no GPU, but Warp records graphs on its CPU device too, so force that path.
    """
    model, objects = scene
    runs = {}
    for use_graph in (False, True):
        backend = WarpBackend(model, NUM_WORLDS, GO1.base_body, SUBSTEPS, device="cpu")
        backend._use_graph = use_graph
        _drop_objects(backend, objects, height=0.05)  # clear of the floor with the scene's own box too
        backend.step()
        backend.set_objects(torch.arange(NUM_WORLDS), objects)
        for _ in range(30):
            backend.step()
        assert (backend._graph is not None) == use_graph
        runs[use_graph] = backend.qpos.clone()
    torch.testing.assert_close(runs[True], runs[False], atol=0.0, rtol=0.0)
    z = runs[True][:, backend.layout.object_qpos + 2].double()
    torch.testing.assert_close(z, objects.rest_z, atol=1e-3, rtol=0.0)
