"""The robot's state as the policies see it, read from backend tensors."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import torch

from quadpush.envs.rotations import body_z_cos, quat_rotate_inverse, yaw_of

GRAVITY_DIR = (0.0, 0.0, -1.0)


@cache
def _gravity(device: torch.device) -> torch.Tensor:
    """GRAVITY_DIR on `device`, made once: a fresh tensor every walker step would be a
    host-to-device copy on CUDA, which waits for the GPU's queue."""
    return torch.tensor(GRAVITY_DIR, device=device)


@dataclass
class RobotState:
    base_pos: torch.Tensor  # (N, 3) world
    base_quat: torch.Tensor  # (N, 4) world, (w, x, y, z)
    lin_vel_b: torch.Tensor  # (N, 3) base linear velocity in the base frame
    ang_vel_b: torch.Tensor  # (N, 3) base angular velocity in the base frame
    projected_gravity: torch.Tensor  # (N, 3) gravity direction in the base frame
    joint_pos: torch.Tensor  # (N, 12)
    joint_vel: torch.Tensor  # (N, 12)

    @property
    def yaw(self) -> torch.Tensor:
        return yaw_of(self.base_quat)

    @property
    def up_cos(self) -> torch.Tensor:
        """cos(theta_up): the base z axis against world z."""
        return body_z_cos(self.base_quat)


def read_robot_state(qpos: torch.Tensor, qvel: torch.Tensor) -> RobotState:
    """Robot state from qpos/qvel of a scene whose robot free joint comes first.

    MuJoCo's free-joint qvel holds the linear velocity in the world frame and the angular
    velocity in the body frame.
    """
    qpos, qvel = qpos.float(), qvel.float()
    quat = qpos[:, 3:7]
    gravity = _gravity(qpos.device).expand(qpos.shape[0], 3)
    return RobotState(
        base_pos=qpos[:, 0:3],
        base_quat=quat,
        lin_vel_b=quat_rotate_inverse(quat, qvel[:, 0:3]),
        ang_vel_b=qvel[:, 3:6],
        projected_gravity=quat_rotate_inverse(quat, gravity),
        joint_pos=qpos[:, 7:19],
        joint_vel=qvel[:, 6:18],
    )
