"""MuJoCo C (MujocoBackend) and MuJoCo Warp (WarpBackend on Warp's CPU device) agree,
and MujocoBackend's sparse Jacobian (a speed choice) gives what the dense one gives.

A Go1 starts standing 0.45 m behind its object and trots into it open loop, in a batch
of a box world and a cylinder world; both backends get the same state and controls, under
each `simulation.object_friction` rule.
"""

from __future__ import annotations

import copy
import math

import mujoco
import pytest
import torch
import yaml

from quadpush.objects.variants import sample_variant_table
from quadpush.robots.loading import standing_qpos
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene
from quadpush.sim.backend import PhysicsBackend
from quadpush.sim.mujoco_backend import MujocoBackend
from quadpush.sim.object_params import ObjectBatch, batch_from_variants
from quadpush.sim.warp_backend import WarpBackend
from snakemake_helpers import REPO

OBJECTS = yaml.safe_load((REPO / "config.yaml").read_text())["objects"]
GO1 = get_robot("go1")
STEPS = 100  # step() calls of 4 substeps at dt 0.005: 2 s
SUBSTEPS = 4
GAP = 0.45  # base origin to the object's rear face [m]
GAIT_HZ = 2.0
THIGH_SWING = -0.3  # [rad]; negative swings the feet forward while they are lifted
CALF_LIFT = 0.6  # [rad] extra calf flexion in swing
DIAGONAL_PHASE = torch.tensor([0.0, math.pi, math.pi, 0.0])  # FR, FL, RR, RL: trot pairs FR+RL, FL+RR

# Max |C - Warp| over the 100 steps: (base position [m], object position [m], joint angles [rad]).
# Box world, measured 3.3e-6 m, 2.4e-6 m, 1.3e-5 rad: float32 rounding only, and as small
# with 1e-5 m/s noise on Warp's initial velocities, so not chaotic; about 10x that here.
# Cylinder world, measured 9.2 mm, 9.4 mm, 0.030 rad (with that noise up to 11 mm, 18 mm,
# 0.030 rad): once the cylinder rocks onto its rim, MuJoCo C and Warp generate different
# plane-cylinder contact sets (points and counts, both valid), and the push amplifies
# the difference. Its tolerance is cm level, still small beside the 24 cm the cylinder moves.
TOLERANCE = {"box": (3e-5, 3e-5, 1e-4), "cylinder": (0.04, 0.04, 0.1)}
WORLDS = {"box": 0, "cylinder": 1}
# Max |sparse - dense| of MuJoCo C's qpos over the 100 steps: measured 1e-13 in the box
# world and 2.3e-6 in the cylinder world (1e-11 over the first 50 steps, then its rocking
# grows the rounding difference); about 40x that here.
SPARSE_TOLERANCE = 1e-4


def _trot_targets(step: int) -> torch.Tensor:
    """(12,) open-loop trot: thighs swing, calves lift the swinging pair."""
    phase = 2.0 * math.pi * GAIT_HZ * step * SUBSTEPS * 0.005 + DIAGONAL_PHASE
    targets = torch.tensor(GO1.default_joint_pos).view(4, 3).clone()
    targets[:, 1] += THIGH_SWING * torch.sin(phase)
    targets[:, 2] -= CALF_LIFT * torch.cos(phase).clamp(min=0.0)
    return targets.flatten()


def _start(backend: PhysicsBackend, objects: ObjectBatch) -> None:
    layout = backend.layout
    worlds = torch.arange(len(objects))
    backend.set_objects(worlds, objects)
    robot = torch.from_numpy(standing_qpos(GO1)).repeat(len(objects), 1)
    robot[:, 0] = -(objects.half_extents[:, 0] + GAP)
    backend.qpos[:, :19] = robot.to(backend.qpos.dtype)
    pose = torch.zeros(len(objects), 7, dtype=backend.qpos.dtype)
    pose[:, 2] = objects.rest_z
    pose[:, 3] = 1.0
    backend.qpos[:, layout.object_qpos : layout.object_qpos + 7] = pose
    backend.qvel[:] = 0.0
    backend.reset_worlds(worlds)


def _push(backend: PhysicsBackend, objects: ObjectBatch) -> torch.Tensor:
    """(STEPS + 1, 2, nq) qpos, float64, of the trot into both objects."""
    _start(backend, objects)
    states = [backend.qpos.double().clone()]
    for step in range(STEPS):
        backend.ctrl[:] = _trot_targets(step)
        backend.step()
        states.append(backend.qpos.double().clone())
    return torch.stack(states)


def _scene(object_friction: str = "own") -> tuple[mujoco.MjModel, ObjectBatch]:
    box = sample_variant_table(OBJECTS, "go1", "id", "cuboid", 8, 0)[0]
    cylinder = sample_variant_table(OBJECTS, "go1", "id", "cylinder", 8, 0)[0]
    model = build_scene("go1", box, visual=False, object_friction=object_friction).compile()
    return model, batch_from_variants([box, cylinder])


@pytest.fixture(scope="module", params=["max", "own"])
def trajectories(request) -> dict[str, torch.Tensor]:
    """(STEPS + 1, 2, nq) qpos of each backend, float64, under each object-friction rule
    (under "own" the object's geom priority decides its contacts' friction on both)."""
    model, objects = _scene(request.param)
    # MujocoBackend.set_objects leaves bvh_aabb as compiled, and MuJoCo C's midphase culls
    # against it: the cylinder collider, compiled as a 1 mm point, would never touch
    # anything. MuJoCo Warp has no midphase (and rejects the flag).
    c_model = copy.copy(model)
    c_model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_MIDPHASE
    backends = {
        "mujoco": MujocoBackend([c_model, copy.copy(c_model)], GO1.base_body, SUBSTEPS),
        "warp": WarpBackend(model, 2, GO1.base_body, SUBSTEPS, device="cpu"),
    }
    return {name: _push(backend, objects) for name, backend in backends.items()}


def test_robot_pushes_both_objects(trajectories):
    layout_qpos = 19  # the object's free joint follows the robot's 19 coordinates
    for name, qpos in trajectories.items():
        moved = (qpos[-1, :, layout_qpos : layout_qpos + 2] - qpos[0, :, layout_qpos : layout_qpos + 2]).norm(dim=-1)
        assert torch.all(moved > 0.05), (name, moved)  # measured: box 9 cm, cylinder 24-25 cm


@pytest.mark.parametrize("kind", WORLDS)
def test_trajectories_agree(trajectories, kind):
    world = WORLDS[kind]
    c, w = trajectories["mujoco"][:, world], trajectories["warp"][:, world]
    deviation = (
        (c[:, :3] - w[:, :3]).abs().max().item(),
        (c[:, 19:22] - w[:, 19:22]).abs().max().item(),
        (c[:, 7:19] - w[:, 7:19]).abs().max().item(),
    )
    for quantity, measured, tolerance in zip(("base", "object", "joints"), deviation, TOLERANCE[kind], strict=True):
        assert measured < tolerance, f"{kind} world {quantity}: max deviation {measured:.2e} >= {tolerance:.0e}"


def test_sparse_jacobian_reproduces_dense():
    model, objects = _scene()
    sparse = MujocoBackend([copy.copy(model), copy.copy(model)], GO1.base_body, SUBSTEPS)
    dense = MujocoBackend([copy.copy(model), copy.copy(model)], GO1.base_body, SUBSTEPS)
    assert all(m.opt.jacobian == mujoco.mjtJacobian.mjJAC_SPARSE for m in sparse.models)
    for m in dense.models:
        m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE
    deviation = (_push(sparse, objects) - _push(dense, objects)).abs().max().item()
    assert deviation < SPARSE_TOLERANCE, f"sparse and dense MuJoCo C differ by {deviation:.2e}"


def test_freezing_a_world_leaves_the_others_bit_identical():
    model, objects = _scene()
    reference = MujocoBackend([copy.copy(model), copy.copy(model)], GO1.base_body, SUBSTEPS, threads=2)
    frozen = MujocoBackend([copy.copy(model), copy.copy(model)], GO1.base_body, SUBSTEPS, threads=2)
    for backend in (reference, frozen):
        _start(backend, objects)
    for step in range(20):
        if step == 10:
            frozen.freeze(torch.tensor([1]))
            held = frozen.qpos[1].clone()
        for backend in (reference, frozen):
            backend.ctrl[:] = _trot_targets(step)
            backend.step()
    assert torch.equal(frozen.qpos[0], reference.qpos[0])
    assert torch.equal(frozen.qpos[1], held)
    assert not torch.equal(reference.qpos[1], held)
