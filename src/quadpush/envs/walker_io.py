"""What the walker reads and writes: its observation and its joint-target actions.

Shared by the locomotion environment (which trains the walker) and the pushing
environment (which runs it frozen under the high-level policy).
"""

from __future__ import annotations

import torch

from quadpush.envs.locomotion_terms import walker_observation
from quadpush.envs.robot_state import RobotState
from quadpush.robots.registry import RobotConfig
from quadpush.sim.backend import PhysicsBackend


class WalkerIO:
    def __init__(self, robot: RobotConfig, backend: PhysicsBackend, action_clip: float):
        device = backend.device
        self.robot = robot
        self.backend = backend
        self.action_clip = action_clip
        self.default_joint_pos = torch.tensor(robot.default_joint_pos, device=device)
        self.effort = torch.tensor(robot.effort_limit, device=device)
        n = backend.num_worlds
        self.last_action = torch.zeros(n, 12, device=device)
        self.command = torch.zeros(n, 3, device=device)
        self.command_low = torch.tensor([robot.lin_vel_x[0], robot.lin_vel_y[0], robot.ang_vel_z[0]], device=device)
        self.command_high = torch.tensor([robot.lin_vel_x[1], robot.lin_vel_y[1], robot.ang_vel_z[1]], device=device)

    def observation(self, state: RobotState) -> torch.Tensor:
        return walker_observation(state, self.command, self.last_action, self.default_joint_pos)

    def apply(self, action: torch.Tensor) -> torch.Tensor:
        """Clip the action, write its joint targets to the backend, return the targets."""
        action = action.clamp(-self.action_clip, self.action_clip)
        target = self.default_joint_pos + self.robot.action_scale * action
        self.backend.ctrl[:] = target.to(self.backend.ctrl.dtype)
        self.last_action = action
        return target

    def clip_command(self, command: torch.Tensor) -> torch.Tensor:
        return torch.maximum(torch.minimum(command, self.command_high), self.command_low)

    def reset(self, ids: torch.Tensor) -> None:
        self.last_action[ids] = 0.0
        self.command[ids] = 0.0
