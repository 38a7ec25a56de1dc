"""Table I observations and Table II rewards of the high-level pushing policy, as pure
tensor functions of the task geometry (symbols as in the project's DESIGN: G_b object,
G_g goal, u_rb = unit(p_robot - G_b), u_bg = unit(G_g - G_b), v_b object velocity).
"""

from __future__ import annotations

import math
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


def extrinsic(geo: TaskGeometry, yaw_length: float = 0.0) -> torch.Tensor:
    """-log(||G_g - G_b|| + 0.05): the table's cost as a reward, highest at the goal.

    With `yaw_length` = 0 the G are planar positions, so the term is -log(d_bg + 0.05).
    Read as planar poses (x, y, yaw), the yaw error counts as yaw_length metres per radian:
    ||G_g - G_b|| = sqrt(d_bg^2 + (yaw_length * e_psi)^2)."""
    distance = torch.hypot(geo.d_bg, yaw_length * geo.yaw_error)  # exactly d_bg at yaw_length 0
    return -torch.log(distance + 0.05)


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


def table_two_values(geo: TaskGeometry, prev_d_bg: torch.Tensor, dwell_steps: torch.Tensor, up_cos: torch.Tensor,
                     contact_distance: torch.Tensor, rc: dict) -> dict[str, torch.Tensor]:
    """Every Table II term, unweighted, under the reward constants `rc`."""
    return {
        "intrinsic": intrinsic(geo, contact_distance, rc["sigma_int"]),
        "extrinsic": extrinsic(geo, rc["extrinsic_yaw_length"]),
        "behind_box": behind_box(geo, rc["d_e"]),
        "toward_goal_velocity": toward_goal_velocity(geo, rc["d_e"]),
        "progress": progress(prev_d_bg, geo, rc["d_e"], rc["delta"]),
        "pose_precision": pose_precision(geo, rc["sigma_xy"], rc["d_xy"]),
        "yaw_precision": yaw_precision(geo, rc["sigma_psi"], rc["d_psi"]),
        "settle": settle(geo, rc["sigma_v"], rc["d_s"]),
        "tangent_penalty": tangent_penalty(geo, rc["d_t"]),
        "success_dwell": success_dwell(dwell_steps, rc["K"]),
        "micro_precision": micro_precision(geo, rc["sigma_m"], rc["d_m"]),
        "upright_dense": upright_dense(up_cos),
        "upright_threshold": upright_threshold(up_cos, rc["tau"]),
    }


def weighted_terms(values: dict[str, torch.Tensor], weights: dict, dt: float,
                   terminated: torch.Tensor) -> dict[str, torch.Tensor]:
    """Each term times its weight and dt, and the one-off termination penalty (not times
    dt): the parts of one step's reward."""
    parts = {name: weights[name] * value * dt for name, value in values.items()}
    parts["termination"] = weights["termination"] * terminated.float()
    return parts


def dwell_update(dwell_steps: torch.Tensor, geo: TaskGeometry, rc: dict) -> torch.Tensor:
    """c_t: consecutive steps with the object inside the dwell tolerance, 0 once outside."""
    inside = within(geo, rc["dwell_pos"], math.radians(rc["dwell_yaw_deg"]))
    return torch.where(inside, dwell_steps + 1, torch.zeros_like(dwell_steps))


def within(geo: TaskGeometry, pos_tol: float, yaw_tol: float) -> torch.Tensor:
    """Inside a success criterion: position error < pos_tol and |yaw error| < yaw_tol."""
    return (geo.d_bg < pos_tol) & (geo.yaw_error.abs() < yaw_tol)
