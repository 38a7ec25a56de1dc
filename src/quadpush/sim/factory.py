"""Backends from config: MuJoCo C on the CPU or MuJoCo Warp on a GPU."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco

from quadpush.sim.backend import PhysicsBackend


def make_backend(
    backend: str,
    models: Sequence[mujoco.MjModel],
    num_worlds: int,
    base_body: str,
    substeps: int,
    threads: int = 1,
    device: str = "cuda:0",
) -> PhysicsBackend:
    """`backend` is "mujoco" (one model per world, or one shared by all) or "warp"
    (`models[0]` batched over `num_worlds`)."""
    if len(models) not in (1, num_worlds):
        raise ValueError(f"need 1 or {num_worlds} models, got {len(models)}")
    if backend == "mujoco":
        from quadpush.sim.mujoco_backend import MujocoBackend

        per_world = list(models) if len(models) == num_worlds else [models[0]] * num_worlds
        return MujocoBackend(per_world, base_body, substeps, threads)
    if backend == "warp":
        from quadpush.sim.warp_backend import WarpBackend

        return WarpBackend(models[0], num_worlds, base_body, substeps, device=device)
    raise ValueError(f"simulation.backend: unknown backend {backend!r} (mujoco or warp)")
