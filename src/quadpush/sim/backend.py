"""The physics backend interface every environment is written against.

State lives in batch-first torch tensors (num_worlds, ...) that are views of the
simulator's own memory: writing `backend.qpos[ids] = ...` changes the simulation.
Environments write the state of the worlds they reset, set `ctrl` (PD joint targets)
and `xfrc_applied` (disturbance wrenches), call `step()`, and read `qpos`, `qvel` and
`sensordata`.
"""

from __future__ import annotations

from typing import Protocol

import torch

from quadpush.sim.layout import SceneLayout
from quadpush.sim.object_params import ObjectBatch


class PhysicsBackend(Protocol):
    layout: SceneLayout
    num_worlds: int
    substeps: int  # physics steps per step() call
    timestep: float  # physics dt [s]
    device: torch.device
    qpos: torch.Tensor  # (N, nq)
    qvel: torch.Tensor  # (N, nv)
    ctrl: torch.Tensor  # (N, nu)
    xfrc_applied: torch.Tensor  # (N, nbody, 6) world-frame force and torque per body
    sensordata: torch.Tensor  # (N, nsensordata), valid after step()

    def step(self) -> None:
        """Advance every world `substeps` physics steps with the current ctrl and xfrc."""

    def reset_worlds(self, world_ids: torch.Tensor) -> None:
        """Forget solver history of worlds whose qpos/qvel the caller just rewrote."""

    def set_objects(self, world_ids: torch.Tensor, objects: ObjectBatch) -> None:
        """Give worlds `world_ids` the objects in `objects` (one row per world id)."""
