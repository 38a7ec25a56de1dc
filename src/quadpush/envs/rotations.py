"""Quaternion and planar-angle helpers on batched torch tensors, MuJoCo order (w, x, y, z)."""

from __future__ import annotations

import math

import torch


def quat_rotate_inverse(quat: torch.Tensor, vec: torch.Tensor) -> torch.Tensor:
    """Express world-frame `vec` (..., 3) in the frame of unit quaternion `quat` (..., 4)."""
    w, xyz = quat[..., :1], quat[..., 1:]
    t = 2.0 * torch.cross(xyz, vec, dim=-1)
    return vec - w * t + torch.cross(xyz, t, dim=-1)


def yaw_of(quat: torch.Tensor) -> torch.Tensor:
    """Heading (rotation about world z) of each quaternion."""
    w, x, y, z = quat.unbind(-1)
    return torch.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def body_z_cos(quat: torch.Tensor) -> torch.Tensor:
    """cos of the angle between the body z axis and world z."""
    x, y = quat[..., 1], quat[..., 2]
    return 1.0 - 2.0 * (x * x + y * y)


def yaw_quat(yaw: torch.Tensor) -> torch.Tensor:
    """(..., 4) quaternions of rotations by `yaw` about world z."""
    half = 0.5 * yaw
    zero = torch.zeros_like(yaw)
    return torch.stack([torch.cos(half), zero, zero, torch.sin(half)], dim=-1)


def wrap_angle(angle: torch.Tensor) -> torch.Tensor:
    """Angle in [-pi, pi)."""
    return torch.remainder(angle + math.pi, 2.0 * math.pi) - math.pi


def rotate_planar(vec: torch.Tensor, angle: torch.Tensor) -> torch.Tensor:
    """Rotate (..., 2) vectors by `angle`; rotate by -yaw to express them in a heading frame."""
    c, s = torch.cos(angle), torch.sin(angle)
    x, y = vec[..., 0], vec[..., 1]
    return torch.stack([c * x - s * y, s * x + c * y], dim=-1)
