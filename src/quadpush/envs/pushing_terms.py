"""Table I observations and Table II rewards of the high-level pushing policy, as pure
tensor functions of the task geometry (symbols as in the project's DESIGN: G_b object,
G_g goal, u_rb = unit(p_robot - G_b), u_bg = unit(G_g - G_b), v_b object velocity).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from quadpush.envs.robot_state import RobotState
from quadpush.envs.rotations import rotate_planar, wrap_angle

TASK_OBS_DIM = 23
EPS = 1e-6
# Success criteria of the paper: (position tolerance [m], yaw tolerance [deg]).
PAPER_CRITERIA = {"C1": (0.15, 15.0), "C2": (0.10, 10.0)}


@dataclass
class TaskGeometry:
    robot_xy: torch.Tensor  # (N, 2) world
    robot_yaw: torch.Tensor  # (N,)
    object_xy: torch.Tensor  # G_b
    object_yaw: torch.Tensor
    object_vel: torch.Tensor  # v_b, (N, 2) world
    goal_xy: torch.Tensor  # G_g
    goal_yaw: torch.Tensor

    @property
    def d_bg(self) -> torch.Tensor:
        return (self.goal_xy - self.object_xy).norm(dim=-1)

    @property
    def d_rb(self) -> torch.Tensor:
        return (self.robot_xy - self.object_xy).norm(dim=-1)

    @property
    def u_rb(self) -> torch.Tensor:
        return _unit(self.robot_xy - self.object_xy)

    @property
    def u_bg(self) -> torch.Tensor:
        return _unit(self.goal_xy - self.object_xy)

    @property
    def yaw_error(self) -> torch.Tensor:
        """e_psi: goal yaw minus object yaw, wrapped to [-pi, pi)."""
        return wrap_angle(self.goal_yaw - self.object_yaw)


def _unit(v: torch.Tensor) -> torch.Tensor:
    return v / v.norm(dim=-1, keepdim=True).clamp(min=EPS)


def _in_base(vec: torch.Tensor, geo: TaskGeometry) -> torch.Tensor:
    return rotate_planar(vec, -geo.robot_yaw)


def _heading(angle: torch.Tensor) -> torch.Tensor:
    return torch.stack([torch.cos(angle), torch.sin(angle)], dim=-1)


def task_observation(state: RobotState, geo: TaskGeometry, prev_action: torch.Tensor) -> torch.Tensor:
    """(N, 23) task part of Table I, in its order. Planar vectors are in the base's
    heading frame (yaw only), so the policy is invariant to where the task happens."""
    u_bg = geo.u_bg
    v_parallel = (geo.object_vel * u_bg).sum(-1, keepdim=True)
    v_perp = (u_bg[:, 0] * geo.object_vel[:, 1] - u_bg[:, 1] * geo.object_vel[:, 0])[:, None]
    return torch.cat(
        [
            state.lin_vel_b,  # 3
            state.ang_vel_b[:, 2:3],  # 1: yaw rate
            state.projected_gravity,  # 3
            prev_action,  # 3
            _in_base(geo.object_xy - geo.robot_xy, geo),  # 2: robot -> object
            _in_base(geo.goal_xy - geo.object_xy, geo),  # 2: object -> goal
            geo.d_bg[:, None],  # 1
            _heading(wrap_angle(geo.object_yaw - geo.robot_yaw)),  # 2: pushable heading
            _heading(wrap_angle(geo.goal_yaw - geo.robot_yaw)),  # 2: goal heading
            _in_base(geo.object_vel, geo),  # 2
            v_parallel,  # 1
            v_perp,  # 1
        ],
        dim=-1,
    )


# -- Table II ------------------------------------------------------------------------
def intrinsic(geo: TaskGeometry, contact_distance: torch.Tensor, sigma: float) -> torch.Tensor:
    """Approach-and-contact term (our assumption for Jeon et al.'s r_int): 1 once the
    robot's front touches the object, decaying with the remaining gap."""
    gap = (geo.d_rb - contact_distance).clamp(min=0.0)
    return torch.exp(-gap.square() / sigma**2)


def extrinsic(geo: TaskGeometry) -> torch.Tensor:
    """-log(d_bg + 0.05): the table's cost as a reward, highest at the goal."""
    return -torch.log(geo.d_bg + 0.05)


def _near_object(geo: TaskGeometry, d_e: float) -> torch.Tensor:
    return (geo.d_rb < d_e).float()


def behind_box(geo: TaskGeometry, d_e: float) -> torch.Tensor:
    return (-(geo.u_rb * geo.u_bg).sum(-1)).clamp(min=0.0).square() * _near_object(geo, d_e)


def toward_goal_velocity(geo: TaskGeometry, d_e: float) -> torch.Tensor:
    return (geo.object_vel * geo.u_bg).sum(-1).clamp(0.0, 1.0) * _near_object(geo, d_e)


def progress(d_bg_prev: torch.Tensor, geo: TaskGeometry, d_e: float, delta: float) -> torch.Tensor:
    return (d_bg_prev - geo.d_bg).clamp(-delta, delta) * _near_object(geo, d_e)


def _gate(distance: torch.Tensor, radius: float) -> torch.Tensor:
    return (distance < radius).float()


def pose_precision(geo: TaskGeometry, sigma_xy: float, d_xy: float) -> torch.Tensor:
    return torch.exp(-geo.d_bg.square() / sigma_xy**2) * _gate(geo.d_bg, d_xy)


def yaw_precision(geo: TaskGeometry, sigma_psi: float, d_psi: float) -> torch.Tensor:
    return torch.exp(-geo.yaw_error.square() / sigma_psi**2) * _gate(geo.d_bg, d_psi)


def settle(geo: TaskGeometry, sigma_v: float, d_s: float) -> torch.Tensor:
    return torch.exp(-geo.object_vel.norm(dim=-1) / sigma_v) * _gate(geo.d_bg, d_s)


def tangent_penalty(geo: TaskGeometry, d_t: float) -> torch.Tensor:
    p = geo.u_bg
    along = (geo.object_vel * p).sum(-1, keepdim=True) * p
    return -(geo.object_vel - along).square().sum(-1) * _gate(geo.d_bg, d_t)


def success_dwell(dwell_steps: torch.Tensor, k: int) -> torch.Tensor:
    return (dwell_steps >= k).float()


def micro_precision(geo: TaskGeometry, sigma_m: float, d_m: float) -> torch.Tensor:
    return torch.exp(-geo.d_bg.square() / sigma_m**2) * _gate(geo.d_bg, d_m)


def upright_dense(up_cos: torch.Tensor) -> torch.Tensor:
    return up_cos.clamp(0.0, 1.0)


def upright_threshold(up_cos: torch.Tensor, tau: float) -> torch.Tensor:
    return -(tau - up_cos).clamp(min=0.0)


def within(geo: TaskGeometry, pos_tol: float, yaw_tol: float) -> torch.Tensor:
    """Inside a success criterion: position error < pos_tol and |yaw error| < yaw_tol."""
    return (geo.d_bg < pos_tol) & (geo.yaw_error.abs() < yaw_tol)
