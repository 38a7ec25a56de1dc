"""Observation and reward terms of the velocity-tracking walker, as pure tensor functions.

The 48-dim observation is the low-level prior of Table I, in legged_gym's order. Reward
terms follow IsaacLab's and legged_gym's velocity tasks (weights in config.walker).
"""

from __future__ import annotations

import torch

from quadpush.envs.robot_state import RobotState

WALKER_OBS_DIM = 48
WALKER_ACTION_DIM = 12  # one joint-position target per leg joint


def walker_observation(
    state: RobotState, command: torch.Tensor, last_action: torch.Tensor, default_joint_pos: torch.Tensor
) -> torch.Tensor:
    """(N, 48): base lin vel (3), ang vel (3), projected gravity (3), command (3),
    joint position offsets (12), joint velocities (12), previous action (12)."""
    return torch.cat(
        [state.lin_vel_b, state.ang_vel_b, state.projected_gravity, command,
         state.joint_pos - default_joint_pos, state.joint_vel, last_action],
        dim=-1,
    )


def track_lin_vel(state: RobotState, command: torch.Tensor, sigma: float) -> torch.Tensor:
    return torch.exp(-(command[:, :2] - state.lin_vel_b[:, :2]).square().sum(-1) / sigma)


def track_ang_vel(state: RobotState, command: torch.Tensor, sigma: float) -> torch.Tensor:
    return torch.exp(-(command[:, 2] - state.ang_vel_b[:, 2]).square() / sigma)


def lin_vel_z(state: RobotState) -> torch.Tensor:
    return state.lin_vel_b[:, 2].square()


def ang_vel_xy(state: RobotState) -> torch.Tensor:
    return state.ang_vel_b[:, :2].square().sum(-1)


def orientation(state: RobotState) -> torch.Tensor:
    return state.projected_gravity[:, :2].square().sum(-1)


def base_height(state: RobotState, target: float) -> torch.Tensor:
    """legged_gym's base_height term: squared distance of the base above flat ground from `target`."""
    return (state.base_pos[:, 2] - target).square()


def pd_torque(target: torch.Tensor, state: RobotState, kp: float, kd: float, effort: torch.Tensor) -> torch.Tensor:
    """Torque the position servos apply, clipped to the effort limits."""
    tau = kp * (target - state.joint_pos) - kd * state.joint_vel
    return torch.maximum(torch.minimum(tau, effort), -effort)


def torques(tau: torch.Tensor, effort: torch.Tensor) -> torch.Tensor:
    return (tau / effort).square().sum(-1)


def joint_acc(joint_vel: torch.Tensor, last_joint_vel: torch.Tensor, dt: float) -> torch.Tensor:
    return ((joint_vel - last_joint_vel) / dt).square().sum(-1)


def action_rate(action: torch.Tensor, last_action: torch.Tensor) -> torch.Tensor:
    return (action - last_action).square().sum(-1)


def feet_air_time(air_time: torch.Tensor, first_contact: torch.Tensor, command: torch.Tensor,
                  target: float) -> torch.Tensor:
    """legged_gym's reward for steps of about `target` seconds; none under a zero command."""
    moving = command[:, :2].norm(dim=-1) > 0.1
    return ((air_time - target) * first_contact).sum(-1) * moving


def stand_still(state: RobotState, command: torch.Tensor, default_joint_pos: torch.Tensor) -> torch.Tensor:
    still = command.norm(dim=-1) < 0.1
    return (state.joint_pos - default_joint_pos).abs().sum(-1) * still


def fallen(state: RobotState, standing_height: float, min_height_ratio: float, max_tilt: float) -> torch.Tensor:
    """Base too low or tilted too far."""
    tilt = torch.acos(state.up_cos.clamp(-1.0, 1.0))
    return (state.base_pos[:, 2] < min_height_ratio * standing_height) | (tilt > max_tilt)
