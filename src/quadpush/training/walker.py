"""Train a robot's velocity-tracking walker (stage 2)."""

from __future__ import annotations

import logging
from pathlib import Path

from quadpush.envs.locomotion import LocomotionEnv
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene, physics_options
from quadpush.sim.factory import make_backend
from quadpush.training.distributed import current_rank
from quadpush.training.ppo_config import runner_config
from quadpush.training.reward_record import guard_reward, walker_reward_of
from quadpush.training.session import finish, run_training, torch_threads

log = logging.getLogger(__name__)
OBS_GROUPS = {"actor": ["policy"], "critic": ["policy"]}


def walker_env(robot_name: str, walker_cfg: dict, sim_cfg: dict, num_envs: int, threads: int, seed: int,
               device: str = "cuda:0") -> LocomotionEnv:
    robot = get_robot(robot_name)
    model = build_scene(robot_name, visual=False, **physics_options(sim_cfg)).compile()
    backend = make_backend(sim_cfg["backend"], [model], num_envs, robot.base_body, sim_cfg["decimation"],
                           threads=threads, device=device)
    return LocomotionEnv(backend, robot, model, walker_cfg, seed=seed)


def train_walker(robot_name: str, walker_cfg: dict, sim_cfg: dict, out_dir: str | Path, threads: int = 1,
                 device: str = "cpu", time_budget_s: float | None = None,
                 restart_on_reward_change: bool = False) -> None:
    """Train (or resume) the walker of `robot_name`; write policy.pt, checkpoint.pt, metrics.csv.
    With `time_budget_s` training may stop early (see `run_training`); the export is of the
    last checkpoint either way. A run that trained under other reward weights is refused,
    or with `restart_on_reward_change` set aside (`guard_reward`)."""
    torch_threads(sim_cfg["backend"], threads)
    train = walker_cfg["train"]
    out_dir = Path(out_dir)
    rank = current_rank()
    seed = rank.seed(sim_cfg["seed"])
    env = walker_env(robot_name, walker_cfg, sim_cfg, rank.share(train["num_envs"]), threads, seed, rank.device(device))
    log.info("%s walker: %d envs on %s, %d iterations", robot_name, env.num_envs, sim_cfg["backend"], train["iterations"])
    log_dir = out_dir / "train"
    runner = run_training(env, runner_config(train, OBS_GROUPS), train["iterations"], log_dir, str(env.device),
                          seed=seed, time_budget_s=time_budget_s, update_threads=threads,
                          prepare_log_dir=lambda: guard_reward(log_dir, walker_reward_of(walker_cfg),
                                                               restart_on_reward_change))
    finish(runner, log_dir, out_dir / "policy.pt", out_dir / "checkpoint.pt", out_dir / "metrics.csv")
