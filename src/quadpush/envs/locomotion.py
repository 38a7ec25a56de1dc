"""Velocity-tracking locomotion environment for training a walker (rsl-rl-lib VecEnv).

Random velocity commands, velocity kicks and sustained horizontal forces on the base
(the resistance of an object being pushed), legged_gym-style rewards. Auto-resets.
"""

from __future__ import annotations

import math

import mujoco
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from quadpush.envs import locomotion_terms as terms
from quadpush.envs.placement import place_robot
from quadpush.envs.robot_state import RobotState, read_robot_state
from quadpush.envs.walker_io import WalkerIO
from quadpush.robots.registry import RobotConfig
from quadpush.sim.backend import PhysicsBackend

CONTACT_MARGIN = 0.01  # [m] foot centre within foot radius + this of the floor: in contact


def _uniform(low: float, high: float, shape: tuple[int, ...], gen: torch.Generator, device) -> torch.Tensor:
    return low + (high - low) * torch.rand(shape, generator=gen, device=device)


class LocomotionEnv(VecEnv):
    def __init__(self, backend: PhysicsBackend, robot: RobotConfig, model: mujoco.MjModel, cfg: dict, seed: int = 0):
        self.backend, self.robot, self.cfg = backend, robot, cfg
        self.device = backend.device
        self.num_envs = backend.num_worlds
        self.num_actions = terms.WALKER_ACTION_DIM
        self.dt = backend.timestep * backend.substeps
        self.max_episode_length = int(round(cfg["episode_s"] / self.dt))
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.gen = torch.Generator(device=self.device).manual_seed(seed)
        self.io = WalkerIO(robot, backend, cfg["action_clip"])
        self.rewards_cfg = cfg["rewards"]
        foot_ids = [model.geom(name).id for name in robot.foot_geoms]
        self.contact_height = torch.tensor([model.geom_size[g][0] + CONTACT_MARGIN for g in foot_ids], device=self.device)
        self.robot_mass = float(model.body_subtreemass[model.body(robot.base_body).id])
        self.feet_z_columns = [adr + 2 for adr in backend.layout.foot_sensor_adr]
        n = self.num_envs
        self.air_time = torch.zeros(n, 4, device=self.device)
        self.last_joint_vel = torch.zeros(n, 12, device=self.device)
        self.command_timer = torch.zeros(n, device=self.device)
        self.push_timer = torch.zeros(n, device=self.device)
        self.force_timer = torch.zeros(n, device=self.device)
        self.force = torch.zeros(n, 2, device=self.device)
        self.episode_sums: dict[str, torch.Tensor] = {}
        self.reset_all()

    # -- resets ---------------------------------------------------------------------
    def reset_all(self) -> None:
        self._reset(torch.arange(self.num_envs, device=self.device))
        self.state = read_robot_state(self.backend.qpos, self.backend.qvel)
        self.obs = self._observations(self.state)

    def _reset(self, ids: torch.Tensor) -> None:
        n = len(ids)
        yaw = _uniform(-math.pi, math.pi, (n,), self.gen, self.device)
        noise = _uniform(-0.05, 0.05, (n, 12), self.gen, self.device)
        place_robot(self.backend, ids, self.robot, torch.zeros(n, 2, device=self.device), yaw, noise)
        self.backend.reset_worlds(ids)
        self.io.reset(ids)
        self._resample_commands(ids)
        self.air_time[ids] = 0.0
        self.last_joint_vel[ids] = 0.0
        self.episode_length_buf[ids] = 0
        self.push_timer[ids] = self._interval(self.cfg["push"]["interval_s"], n)
        self.force_timer[ids] = 0.0
        self.force[ids] = 0.0
        for total in self.episode_sums.values():
            total[ids] = 0.0

    def _interval(self, bounds: list[float], n: int) -> torch.Tensor:
        return _uniform(bounds[0], bounds[1], (n,), self.gen, self.device)

    def _resample_commands(self, ids: torch.Tensor) -> None:
        n = len(ids)
        io = self.io
        command = io.command_low + (io.command_high - io.command_low) * torch.rand(n, 3, generator=self.gen, device=self.device)
        still = torch.rand(n, generator=self.gen, device=self.device) < self.cfg["zero_command_prob"]
        io.command[ids] = command * (~still)[:, None]
        self.command_timer[ids] = self.cfg["command_resample_s"]

    # -- disturbances ---------------------------------------------------------------
    def _disturb(self) -> None:
        base = self.backend.layout.base_body
        due = (self.push_timer <= 0).nonzero().flatten()
        if len(due):
            kick = self.cfg["push"]["max_velocity"]
            self.backend.qvel[due, 0:2] += _uniform(-kick, kick, (len(due), 2), self.gen, self.device).to(self.backend.qvel.dtype)
            self.push_timer[due] = self._interval(self.cfg["push"]["interval_s"], len(due))
        due = (self.force_timer <= 0).nonzero().flatten()
        if len(due):
            self.force[due] = self._draw_force(len(due))
            self.force_timer[due] = self._interval(self.cfg["force"]["interval_s"], len(due))
        self.backend.xfrc_applied[:, base, 0:2] = self.force.to(self.backend.xfrc_applied.dtype)

    def _draw_force(self, n: int) -> torch.Tensor:
        """Each axis uniform in +-peak; with `bound: magnitude` the draw is then scaled back
        onto the disc of radius peak, as an object's resistance is bounded in magnitude,
        not per axis. The same random numbers are drawn either way."""
        peak = self.cfg["force"]["max_per_kg"] * self.robot_mass
        force = _uniform(-peak, peak, (n, 2), self.gen, self.device)
        if self.cfg["force"]["bound"] == "magnitude":
            # Not torch.renorm: it divides by norm + 1e-7, which leaves clipped forces a hair
            # short and changes the episodes that docs/walkers.md reports for this bound.
            norm = force.norm(dim=1, keepdim=True)
            force = force * torch.clamp(peak / norm.clamp_min(1e-9), max=1.0)
        return force

    # -- VecEnv ---------------------------------------------------------------------
    def _observations(self, state: RobotState) -> TensorDict:
        return TensorDict({"policy": self.io.observation(state)}, batch_size=[self.num_envs], device=self.device)

    def get_observations(self) -> TensorDict:
        return self.obs

    def refresh_observations(self) -> TensorDict:
        """Recompute the observation after the caller changed commands."""
        self.obs = self._observations(self.state)
        return self.obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        last_action = self.io.last_action
        target = self.io.apply(actions.to(self.device))
        self._disturb()
        self.backend.step()
        state = read_robot_state(self.backend.qpos, self.backend.qvel)
        self.episode_length_buf += 1
        for timer in (self.command_timer, self.push_timer, self.force_timer):
            timer -= self.dt

        feet_z = self.backend.sensordata[:, self.feet_z_columns].float()
        contact = feet_z < self.contact_height
        first_contact = (self.air_time > 0) & contact
        self.air_time += self.dt
        air_time_at_touchdown = self.air_time.clone()
        self.air_time *= ~contact

        terminated = terms.fallen(state, self.robot.standing_height, self.cfg["termination"]["min_height_ratio"],
                                  self.cfg["termination"]["max_tilt"])
        time_outs = self.episode_length_buf >= self.max_episode_length
        rewards = self._rewards(state, target, last_action, air_time_at_touchdown, first_contact, terminated)
        self.last_joint_vel = state.joint_vel.clone()

        resampled = (self.command_timer <= 0).nonzero().flatten()
        if len(resampled):
            self._resample_commands(resampled)
        dones = terminated | time_outs
        extras = {"time_outs": time_outs, "log": self._episode_log(dones)}
        done_ids = dones.nonzero().flatten()
        if len(done_ids):
            self._reset(done_ids)
            state = read_robot_state(self.backend.qpos, self.backend.qvel)
        self.state = state
        self.obs = self._observations(state)
        return self.obs, rewards, dones, extras

    def _rewards(self, state: RobotState, target: torch.Tensor, last_action: torch.Tensor, air_time: torch.Tensor,
                 first_contact: torch.Tensor, terminated: torch.Tensor) -> torch.Tensor:
        w, io = self.rewards_cfg, self.io
        tau = terms.pd_torque(target, state, self.robot.kp, self.robot.kd, io.effort)
        values = {
            "track_lin_vel": terms.track_lin_vel(state, io.command, w["tracking_sigma"]),
            "track_ang_vel": terms.track_ang_vel(state, io.command, w["tracking_sigma"]),
            "lin_vel_z": terms.lin_vel_z(state),
            "ang_vel_xy": terms.ang_vel_xy(state),
            "orientation": terms.orientation(state),
            "base_height": terms.base_height(state, w["base_height_target_ratio"] * self.robot.standing_height),
            "torques": terms.torques(tau, io.effort),
            "joint_acc": terms.joint_acc(state.joint_vel, self.last_joint_vel, self.dt),
            "action_rate": terms.action_rate(io.last_action, last_action),
            "feet_air_time": terms.feet_air_time(air_time, first_contact, io.command, w["air_time_target"]),
            "stand_still": terms.stand_still(state, io.command, io.default_joint_pos),
        }
        total = torch.zeros(self.num_envs, device=self.device)
        for name, value in values.items():
            term = w[name] * value * self.dt
            total += term
            self.episode_sums.setdefault(name, torch.zeros_like(total)).add_(term)
        termination = w["termination"] * terminated.float()
        self.episode_sums.setdefault("termination", torch.zeros_like(total)).add_(termination)
        return total + termination

    def _episode_log(self, dones: torch.Tensor) -> dict[str, torch.Tensor]:
        """Mean per-second reward terms of the episodes that end now (rsl-rl logs extras['log'])."""
        if not dones.any():
            return {}
        seconds = (self.episode_length_buf[dones].float() * self.dt).clamp(min=self.dt)
        return {f"reward/{k}": (v[dones] / seconds).mean() for k, v in self.episode_sums.items()}
