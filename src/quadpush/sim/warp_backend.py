"""MuJoCo Warp: every world in one batched model and data, on a GPU or Warp's CPU device.

All worlds share one compiled model. They differ only through the model fields that
set_objects writes, which get a per-world leading dimension when the scene has the
primitive pair (see quadpush.sim.object_params). Warp computes in float32, so every view
is float32. Unlike MujocoBackend, the solver warmstarts from the previous step's
accelerations; reset_worlds forgets them.
"""

from __future__ import annotations

import functools
import gc
import operator

import mujoco
import mujoco_warp as mjw
import torch
import warp as wp

from quadpush.sim.layout import SceneLayout, scene_layout
from quadpush.sim.object_params import ObjectBatch, pair_geom_fields

wp.config.quiet = True  # kernel load messages would drown the training log

OBJECT_FIELDS = (
    "body_mass", "body_ipos", "body_iquat", "body_inertia", "geom_size", "geom_friction", "geom_rbound", "geom_aabb",
)
# ObjectBatch.inertia is about the body axes, but the compiler rotates the inertial frame
# of the scene's own object to sort its principal moments; MujocoBackend resets it too.
# MuJoCo's (w, x, y, z) order, which MuJoCo Warp keeps.
BODY_ALIGNED_IQUAT = (1.0, 0.0, 0.0, 0.0)
# Buffers whose overflow drops contacts or constraint rows, i.e. changes the physics.
# (Solver iteration limits also set bits in d.overflow; they only cost accuracy.)
CAPACITY_OVERFLOW = (
    mjw.OverflowType.NEFC | mjw.OverflowType.NJMAX_NNZ | mjw.OverflowType.BROADPHASE
    | mjw.OverflowType.NARROWPHASE | mjw.OverflowType.CCD
)
# Solves stopped at an iteration cap. Their bits still land in d.overflow, but MuJoCo Warp
# would also print two lines per world and physics step from inside its kernels: under a
# cap (simulation.solver_iterations) that flooded a benchmark's output with millions.
SOLVER_LIMITS = mjw.OverflowType.ITERATIONS | mjw.OverflowType.LS_ITERATIONS
# Capacity per world. nconmax bounds broadphase candidate pairs and contacts, pooled
# over all worlds (naconmax = nconmax * N); njmax bounds each world's constraint rows
# (a foot contact is condim-6 elliptic: 6 rows; the object's are 3). Measured with a
# Go1 and the id-suite objects: the parity push (tests/test_parity.py) peaks at 15
# candidates and 66 rows per world; 16 robots dropped in random orientations onto and
# beside their objects at 13.4 candidates per world on average and 87 rows in the
# worst world. Each default leaves about 1.5 to 2 times that; step() raises if exceeded.
DEFAULT_NCONMAX = 32
DEFAULT_NJMAX = 128


def put_model(model: mujoco.MjModel, batch_sizes: dict[str, int] | None = None) -> mjw.Model:
    """`mjw.put_model` without the per-world prints of SOLVER_LIMITS (compiled into the kernels)."""
    m = mjw.put_model(model, batch_sizes=batch_sizes)
    m.opt.warn_overflow = int(m.opt.warn_overflow) & ~int(SOLVER_LIMITS)
    return m


class WarpBackend:
    """Batched MuJoCo Warp simulation behind the PhysicsBackend interface."""

    def __init__(
        self,
        model: mujoco.MjModel,
        num_worlds: int,
        base_body: str,
        substeps: int,
        device: str = "cuda:0",
        nconmax: int | None = None,
        njmax: int | None = None,
    ):
        self.layout: SceneLayout = scene_layout(model, base_body)
        self.num_worlds = num_worlds
        self.substeps = substeps
        self.timestep = float(model.opt.timestep)
        self._wp_device = wp.get_device(device)
        batched = OBJECT_FIELDS if self.layout.has_primitive_pair else ()
        with wp.ScopedDevice(self._wp_device):
            self.model = put_model(model, batch_sizes={name: num_worlds for name in batched})
            self.data = mjw.make_data(
                model, nworld=num_worlds,
                nconmax=DEFAULT_NCONMAX if nconmax is None else nconmax,
                njmax=DEFAULT_NJMAX if njmax is None else njmax,
            )
        d = self.data
        self.qpos = wp.to_torch(d.qpos)
        self.qvel = wp.to_torch(d.qvel)
        self.ctrl = wp.to_torch(d.ctrl)
        self.xfrc_applied = wp.to_torch(d.xfrc_applied)  # spatial_vector: (N, nbody, 6)
        self.sensordata = wp.to_torch(d.sensordata)
        self.device = self.qpos.device
        self._warmstart = wp.to_torch(d.qacc_warmstart)
        self._time = wp.to_torch(d.time)
        self._fields = {name: wp.to_torch(getattr(self.model, name)) for name in batched}
        # Overflow flags are sticky (only mjw.reset_data clears them). Copying them to
        # (pinned) host memory at the end of each step() lets step() check them without
        # waiting for the GPU, so on CUDA an overflow may be reported a step() or two late.
        self._overflow_host = wp.zeros(num_worlds, dtype=int, device="cpu", pinned=self._wp_device.is_cuda)
        self._overflow_flags = wp.to_torch(self._overflow_host)
        self._use_graph = self._wp_device.is_cuda and wp.is_mempool_enabled(self._wp_device)
        self._graph: wp.Graph | None = None

    def _physics(self) -> None:
        for _ in range(self.substeps):
            mjw.step(self.model, self.data)
        wp.copy(self._overflow_host, self.data.overflow)

    def _capture(self) -> wp.Graph:
        """Record step() once; it replays on the arrays that the views write in place."""
        # Collecting stale Warp objects mid-capture would record their frees into the graph.
        gc.disable()
        try:
            with wp.ScopedCapture(device=self._wp_device) as capture:
                self._physics()
        finally:
            gc.enable()
        return capture.graph

    def step(self) -> None:
        with wp.ScopedDevice(self._wp_device):
            if self._use_graph:
                if self._graph is None:
                    self._graph = self._capture()
                wp.capture_launch(self._graph)
            else:
                self._physics()
        self._raise_on_overflow()

    def _raise_on_overflow(self) -> None:
        flags = self._overflow_flags & int(CAPACITY_OVERFLOW)
        if bool(flags.any()):
            worlds = flags.nonzero().flatten().tolist()
            seen = functools.reduce(operator.or_, flags[worlds].tolist())
            names = [f.name for f in mjw.OverflowType if f & seen]
            raise RuntimeError(
                f"MuJoCo Warp buffer overflow {names} in worlds {worlds[:10]}: contacts or constraint "
                f"rows were dropped; raise nconmax (now {self.data.naconmax // self.num_worlds}) "
                f"or njmax (now {self.data.njmax})"
            )

    def reset_worlds(self, world_ids: torch.Tensor) -> None:
        ids = world_ids.to(self.device)
        self._warmstart[ids] = 0.0
        self._time[ids] = 0.0

    def set_objects(self, world_ids: torch.Tensor, objects: ObjectBatch) -> None:
        layout = self.layout
        if not layout.has_primitive_pair:
            raise ValueError("set_objects needs a primitive-pair scene; mesh worlds carry their object")
        ids = world_ids.to(self.device)
        objects = objects.to(self.device)  # float32, as MuJoCo Warp's fields
        geoms = pair_geom_fields(objects)
        body, box, cyl = layout.object_body, layout.box_geom, layout.cylinder_geom
        f = self._fields
        f["body_mass"][ids, body] = objects.mass
        f["body_ipos"][ids, body] = objects.com
        f["body_iquat"][ids, body] = torch.tensor(BODY_ALIGNED_IQUAT, device=self.device)
        f["body_inertia"][ids, body] = objects.inertia
        f["geom_size"][ids, box] = geoms.box_size
        f["geom_size"][ids, cyl] = geoms.cylinder_size
        f["geom_rbound"][ids, box] = geoms.box_rbound
        f["geom_rbound"][ids, cyl] = geoms.cylinder_rbound
        # MuJoCo Warp stores each AABB as (centre, half size) vec3 pairs: (N, ngeom, 2, 3).
        f["geom_aabb"][ids, box, 1] = geoms.box_aabb_half
        f["geom_aabb"][ids, cyl, 1] = geoms.cylinder_aabb_half
        f["geom_friction"][ids, box, 0] = objects.friction
        f["geom_friction"][ids, cyl, 0] = objects.friction
