"""Writing robot and object poses into backend state at reset."""

from __future__ import annotations

import torch

from quadpush.envs.rotations import yaw_quat
from quadpush.robots.registry import RobotConfig
from quadpush.sim.backend import PhysicsBackend


def place_robot(backend: PhysicsBackend, ids: torch.Tensor, robot: RobotConfig, xy: torch.Tensor,
                yaw: torch.Tensor, joint_noise: torch.Tensor | None = None) -> None:
    """Stand the robot at `xy` facing `yaw` with zero velocity (rows of `ids`)."""
    dtype, device = backend.qpos.dtype, backend.qpos.device
    n = len(ids)
    qpos = torch.zeros(n, 19, device=device, dtype=dtype)
    qpos[:, :2] = xy.to(device, dtype)
    qpos[:, 2] = robot.standing_height
    qpos[:, 3:7] = yaw_quat(yaw.to(device, dtype))
    qpos[:, 7:19] = torch.tensor(robot.default_joint_pos, device=device, dtype=dtype)
    if joint_noise is not None:
        qpos[:, 7:19] += joint_noise.to(device, dtype)
    backend.qpos[ids, :19] = qpos
    backend.qvel[ids, :18] = 0.0
    backend.ctrl[ids] = qpos[:, 7:19]


def place_object(backend: PhysicsBackend, ids: torch.Tensor, xy: torch.Tensor, yaw: torch.Tensor,
                 rest_height: torch.Tensor) -> None:
    """Put the object at rest on the floor at `xy` with heading `yaw`."""
    layout = backend.layout
    dtype, device = backend.qpos.dtype, backend.qpos.device
    q, v = layout.object_qpos, layout.object_qvel
    pose = torch.cat([xy.to(device, dtype), rest_height.to(device, dtype)[:, None], yaw_quat(yaw.to(device, dtype))], -1)
    backend.qpos[ids, q : q + 7] = pose
    backend.qvel[ids, v : v + 6] = 0.0
