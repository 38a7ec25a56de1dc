"""Goal-conditioned whole-body pushing environment (rsl-rl-lib VecEnv).

The high-level action [vx, vy, wz] (body frame) is clipped to the walker's command
range and tracked for `high_level_decimation` walker steps by a frozen walker. Resets
draw object variants and initial conditions from a pool of variant-table rows (random
rows in training, world i -> row i in evaluation).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from quadpush.envs import pushing_terms as terms
from quadpush.envs.locomotion_terms import fallen
from quadpush.envs.placement import place_object, place_robot
from quadpush.envs.pushing_terms import TaskGeometry
from quadpush.envs.robot_state import RobotState, read_robot_state
from quadpush.envs.rotations import body_z_cos, yaw_of
from quadpush.envs.walker_io import WalkerIO
from quadpush.objects.variants import ObjectVariant
from quadpush.robots.registry import RobotConfig
from quadpush.sim.backend import PhysicsBackend
from quadpush.sim.object_params import CYLINDER, PRIVILEGED_DIM, ObjectBatch

Walker = Callable[[torch.Tensor], torch.Tensor]
ACTION_DIM = 3


class EpisodePool:
    """Variant rows as tensors: the object of each row and its episode's initial conditions."""

    def __init__(self, rows: Sequence[ObjectVariant], objects: ObjectBatch, device: torch.device):
        def col(name: str) -> torch.Tensor:
            return torch.tensor([getattr(r, name) for r in rows], dtype=torch.float32, device=device)

        self.rows = list(rows)
        self.objects = objects.to(device)
        self.object_yaw = col("yaw")
        self.robot_xy = torch.stack([col("robot_x"), col("robot_y")], -1)
        self.robot_yaw = col("robot_yaw")
        self.goal_xy = torch.stack([col("goal_x"), col("goal_y")], -1)
        self.goal_yaw = col("goal_yaw")

    def __len__(self) -> int:
        return len(self.rows)


class PushingEnv(VecEnv):
    def __init__(self, backend: PhysicsBackend, robot: RobotConfig, walker: Walker, pool: EpisodePool,
                 cfg: dict, walker_cfg: dict, size_scale: float = 1.0, fixed_rows: bool = False,
                 seed: int = 0):
        """`fixed_rows`: world i always resets to row i and every step's extras carry the
        pre-reset state under "final" (evaluation); otherwise rows are drawn at random.
        A `cfg` without "reward_weights" (an evaluation's) pays zero reward."""
        if fixed_rows and len(pool) != backend.num_worlds:
            raise ValueError(f"fixed_rows needs one row per world: {len(pool)} rows, {backend.num_worlds} worlds")
        self.backend, self.robot, self.walker, self.pool, self.cfg = backend, robot, walker, pool, cfg
        self.fixed_rows = fixed_rows
        self.scored = "reward_weights" in cfg
        self.device = backend.device
        self.num_envs = backend.num_worlds
        self.num_actions = ACTION_DIM
        self.decimation = cfg["high_level_decimation"]
        self.dt = backend.timestep * backend.substeps * self.decimation
        self.max_episode_length = int(round(cfg["episode_s"] / self.dt))
        self.max_goal_distance = cfg["termination"]["max_goal_distance"] * size_scale
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long, device=self.device)
        self.gen = torch.Generator(device=self.device).manual_seed(seed)
        self.io = WalkerIO(robot, backend, walker_cfg["action_clip"])
        self.fall = walker_cfg["termination"]
        n = self.num_envs
        self.row = torch.zeros(n, dtype=torch.long, device=self.device)
        self.goal_xy = torch.zeros(n, 2, device=self.device)
        self.goal_yaw = torch.zeros(n, device=self.device)
        self.prev_action = torch.zeros(n, ACTION_DIM, device=self.device)
        self.dwell = torch.zeros(n, dtype=torch.long, device=self.device)
        self.prev_d_bg = torch.zeros(n, device=self.device)
        self.contact_distance = torch.zeros(n, device=self.device)
        self.privileged = torch.zeros(n, PRIVILEGED_DIM, device=self.device)
        self.episode_sums: dict[str, torch.Tensor] = {}
        self.reset_all()

    def reset_all(self) -> None:
        self._reset(torch.arange(self.num_envs, device=self.device))
        self._refresh()

    # -- state ----------------------------------------------------------------------
    def _refresh(self) -> None:
        self.state = read_robot_state(self.backend.qpos, self.backend.qvel)
        self.geo = self._geometry(self.state)
        self.obs = self._observations()

    def _geometry(self, state: RobotState) -> TaskGeometry:
        layout = self.backend.layout
        q, v = layout.object_qpos, layout.object_qvel
        obj = self.backend.qpos[:, q : q + 7].float()
        return TaskGeometry(
            robot_xy=state.base_pos[:, :2], robot_yaw=state.yaw,
            object_xy=obj[:, :2], object_yaw=yaw_of(obj[:, 3:7]),
            object_vel=self.backend.qvel[:, v : v + 2].float(),
            goal_xy=self.goal_xy, goal_yaw=self.goal_yaw,
        )

    def _observations(self) -> TensorDict:
        task = terms.task_observation(self.state, self.geo, self.prev_action)
        policy = torch.cat([task, self.io.observation(self.state)], dim=-1)
        return TensorDict({"policy": policy, "privileged": self.privileged.clone()},
                          batch_size=[self.num_envs], device=self.device)

    def _fallen(self, state: RobotState) -> torch.Tensor:
        return fallen(state, self.robot.standing_height, self.fall["min_height_ratio"], self.fall["max_tilt"])

    def object_tilted(self) -> torch.Tensor:
        q = self.backend.layout.object_qpos
        up = body_z_cos(self.backend.qpos[:, q + 3 : q + 7].float()).clamp(-1.0, 1.0)
        return torch.acos(up) > self.cfg["termination"]["object_tilt"]

    # -- resets ---------------------------------------------------------------------
    def _reset(self, ids: torch.Tensor) -> None:
        if self.fixed_rows:
            rows = ids
        else:
            rows = torch.randint(len(self.pool), (len(ids),), generator=self.gen, device=self.device)
        pool, objects = self.pool, self.pool.objects
        self.row[ids] = rows
        if self.backend.layout.has_primitive_pair:
            self.backend.set_objects(ids, objects.select(rows))
        place_object(self.backend, ids, torch.zeros(len(ids), 2, device=self.device), pool.object_yaw[rows],
                     objects.rest_z[rows])
        place_robot(self.backend, ids, self.robot, pool.robot_xy[rows], pool.robot_yaw[rows])
        self.backend.reset_worlds(ids)
        self.io.reset(ids)
        self.goal_xy[ids] = pool.goal_xy[rows]
        self.goal_yaw[ids] = pool.goal_yaw[rows]
        self.prev_action[ids] = 0.0
        self.dwell[ids] = 0
        self.prev_d_bg[ids] = (pool.goal_xy[rows]).norm(dim=-1)
        half = objects.half_extents[rows]
        inscribed = torch.where(objects.kind[rows] == CYLINDER, half[:, 0], half[:, :2].min(-1).values)
        self.contact_distance[ids] = self.robot.front_reach + inscribed
        self.privileged[ids] = objects.privileged()[rows]
        self.episode_length_buf[ids] = 0
        for total in self.episode_sums.values():
            total[ids] = 0.0

    # -- VecEnv ---------------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        return self.obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        command = self.io.clip_command(actions.to(self.device))
        self.io.command[:] = command
        state = self.state
        with torch.no_grad():
            for _ in range(self.decimation):
                self.io.apply(self.walker(self.io.observation(state)))
                self.backend.step()
                state = read_robot_state(self.backend.qpos, self.backend.qvel)
        self.prev_action = command
        self.state, self.geo = state, self._geometry(state)
        self.episode_length_buf += 1
        terminated = (
            self._fallen(state)
            | self.object_tilted()
            | (self.geo.d_bg > self.max_goal_distance)
        )
        if self.scored:
            self.dwell = terms.dwell_update(self.dwell, self.geo, self.cfg["reward_constants"])
            rewards = self._rewards(terminated)
        else:
            rewards = torch.zeros(self.num_envs, device=self.device)
        self.prev_d_bg = self.geo.d_bg

        time_outs = self.episode_length_buf >= self.max_episode_length
        dones = terminated | time_outs
        extras = {"time_outs": time_outs, "log": self._episode_log(dones)}
        if self.fixed_rows:
            extras["final"] = self._final(dones)
        done_ids = dones.nonzero().flatten()
        if len(done_ids):
            self._reset(done_ids)
        self._refresh()
        return self.obs, rewards, dones, extras

    def _rewards(self, terminated: torch.Tensor) -> torch.Tensor:
        """Table II terms, each weight x value x dt, plus the one-off termination penalty."""
        values = terms.table_two_values(self.geo, self.prev_d_bg, self.dwell, self.state.up_cos,
                                        self.contact_distance, self.cfg["reward_constants"])
        parts = terms.weighted_terms(values, self.cfg["reward_weights"], self.dt, terminated)
        for name, part in parts.items():
            self.episode_sums.setdefault(name, torch.zeros_like(part)).add_(part)
        return sum(parts.values())

    def _final(self, dones: torch.Tensor) -> dict[str, torch.Tensor]:
        """Per-world end-of-episode state (valid where `dones`): what evaluation records."""
        q = self.backend.layout.object_qpos
        return {"row": self.row.clone(), "position_error": self.geo.d_bg.clone(),
                "yaw_error": self.geo.yaw_error.abs(), "fallen": self._fallen(self.state),
                "done": dones.clone(),
                "robot_pose": self.backend.qpos[:, 0:7].float().clone(),
                "object_pose": self.backend.qpos[:, q : q + 7].float().clone(),
                "goal_xy": self.goal_xy.clone(), "goal_yaw": self.goal_yaw.clone()}

    def _episode_log(self, dones: torch.Tensor) -> dict[str, torch.Tensor]:
        if not dones.any():
            return {}
        log = {f"reward/{k}": v[dones].mean() for k, v in self.episode_sums.items()}
        log["task/final_position_error"] = self.geo.d_bg[dones].mean()
        log["task/final_yaw_error"] = self.geo.yaw_error[dones].abs().mean()
        for name, (pos, yaw) in terms.PAPER_CRITERIA.items():
            log[f"task/success_{name}"] = terms.within(self.geo, pos, math.radians(yaw))[dones].float().mean()
        return log
