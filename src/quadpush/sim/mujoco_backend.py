"""MuJoCo C on the CPU: one MjModel per world, worlds stepped over threads by mujoco.rollout.

Per-world models let every world hold its own object, including decomposed meshes of
different shapes. `mujoco.rollout` needs one size signature per call, so worlds are
grouped by signature. Each step() starts the solver without warmstart (rollout does not
return it); results depend only on the seed, not on the thread count, nor on which other
worlds are stepped (`freeze`).
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
import torch
from mujoco import rollout

from quadpush.sim.layout import SceneLayout, scene_layout
from quadpush.sim.object_params import ObjectBatch, pair_geom_fields

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CONTROL_SPEC = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_XFRC_APPLIED


def _signature(model: mujoco.MjModel) -> tuple[int, ...]:
    return (model.nq, model.nv, model.nu, model.nbody, model.ngeom, model.nmesh, model.nmeshvert,
            model.nmeshface, model.nsensordata)


class MujocoBackend:
    """Batched MuJoCo C simulation behind the PhysicsBackend interface."""

    def __init__(self, models: Sequence[mujoco.MjModel], base_body: str, substeps: int, threads: int = 1):
        if not models:
            raise ValueError("MujocoBackend needs at least one model")
        self.models = list(models)
        for model in self.models:
            # The Newton solve is most of a step. On MuJoCo's dense path (its automatic choice
            # below nv 60) most of the solve goes into rank-one updates that add the elliptic
            # contact cones to the Hessian factor; the sparse path steps these 24-dof scenes
            # 1.4x faster, with the same solve up to rounding (tests/test_parity.py).
            # MuJoCo Warp keeps its own choice.
            model.opt.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
        self.layout: SceneLayout = scene_layout(self.models[0], base_body)
        self.num_worlds = len(self.models)
        self.substeps = substeps
        self.timestep = float(self.models[0].opt.timestep)
        self.device = torch.device("cpu")
        first = self.models[0]
        self._nstate = mujoco.mj_stateSize(first, STATE_SPEC)
        nctrl = mujoco.mj_stateSize(first, CONTROL_SPEC)
        n = self.num_worlds
        self._state = np.zeros((n, self._nstate))
        self._control = np.zeros((n, substeps, nctrl))  # held over the substeps
        self._sensordata = np.zeros((n, first.nsensordata))
        self._out_state = np.zeros((n, substeps, self._nstate))
        self._out_sensor = np.zeros((n, substeps, first.nsensordata))
        for i, model in enumerate(self.models):
            data = mujoco.MjData(model)
            mujoco.mj_getState(model, data, self._state[i], STATE_SPEC)
        self._threads = max(1, threads)
        self._pool = rollout.Rollout(nthread=self._threads if self._threads > 1 else 0)
        self._groups = self._group_by_signature()
        # Per signature group, one MjData per rollout thread.
        self._group_datas = [[mujoco.MjData(self.models[ids[0]]) for _ in range(self._threads)] for ids in self._groups]
        self._frozen = np.zeros(n, dtype=bool)
        if self.layout.has_primitive_pair:
            # set_objects resizes colliders but not the compiled per-body BVH that MuJoCo C's
            # midphase culls against, which would hide a grown collider: skip the midphase.
            for model in self.models:
                model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_MIDPHASE
        state = torch.from_numpy(self._state)
        control = torch.from_numpy(self._control[:, 0])
        nq, nv, nu = first.nq, first.nv, first.nu
        self.qpos = state[:, 1 : 1 + nq]
        self.qvel = state[:, 1 + nq : 1 + nq + nv]
        self.ctrl = control[:, :nu]
        self.xfrc_applied = control[:, nu:].view(n, first.nbody, 6)
        self.sensordata = torch.from_numpy(self._sensordata)

    def _group_by_signature(self) -> list[np.ndarray]:
        keys: dict[tuple[int, ...], list[int]] = {}
        for i, model in enumerate(self.models):
            keys.setdefault(_signature(model), []).append(i)
        return [np.asarray(ids) for ids in keys.values()]

    def step(self) -> None:
        self._control[:, 1:] = self._control[:, :1]
        if len(self._groups) == 1 and not self._frozen.any():
            self._pool.rollout(
                self.models, self._group_datas[0], self._state, self._control, control_spec=CONTROL_SPEC,
                nstep=self.substeps, state=self._out_state, sensordata=self._out_sensor, skip_checks=True,
            )
            self._state[:] = self._out_state[:, -1]
            self._sensordata[:] = self._out_sensor[:, -1]
            return
        for ids, datas in zip(self._groups, self._group_datas):
            ids = ids[~self._frozen[ids]]
            if not len(ids):
                continue
            state, sensor = self._pool.rollout(
                [self.models[i] for i in ids], datas, self._state[ids], self._control[ids],
                control_spec=CONTROL_SPEC, nstep=self.substeps,
            )
            self._state[ids], self._sensordata[ids] = state[:, -1], sensor[:, -1]

    def freeze(self, world_ids: torch.Tensor) -> None:
        """Stop stepping these worlds; their state stays as it is. Evaluation freezes a world
        once its one episode has ended, so its physics is not paid for the rest of the cell."""
        self._frozen[world_ids.numpy()] = True

    def reset_worlds(self, world_ids: torch.Tensor) -> None:
        # rollout restarts the solver cold every step(): no history to clear.
        self._state[world_ids.numpy(), 0] = 0.0

    def set_objects(self, world_ids: torch.Tensor, objects: ObjectBatch) -> None:
        layout = self.layout
        if not layout.has_primitive_pair:
            raise ValueError("set_objects needs a primitive-pair scene; mesh worlds carry their object")
        objects = objects.to("cpu", torch.float64)
        geoms = pair_geom_fields(objects)
        body, box, cyl = layout.object_body, layout.box_geom, layout.cylinder_geom
        for row, world in enumerate(world_ids.cpu().tolist()):
            model = self.models[world]
            model.body_mass[body] = float(objects.mass[row])
            model.body_ipos[body] = objects.com[row].numpy()
            model.body_inertia[body] = objects.inertia[row].numpy()
            model.body_iquat[body] = (1.0, 0.0, 0.0, 0.0)  # moments are about the body axes
            model.geom_size[box] = geoms.box_size[row].numpy()
            model.geom_size[cyl] = geoms.cylinder_size[row].numpy()
            model.geom_rbound[box] = float(geoms.box_rbound[row])
            model.geom_rbound[cyl] = float(geoms.cylinder_rbound[row])
            model.geom_aabb[box, 3:] = geoms.box_aabb_half[row].numpy()
            model.geom_aabb[cyl, 3:] = geoms.cylinder_aabb_half[row].numpy()
            model.geom_friction[[box, cyl], 0] = float(objects.friction[row])
