"""Train a robot's pushing policies on its frozen walker (stage 3): the ROA teacher, then
the student (adaptation-only iterations in which the student's latent drives the robot)."""

from __future__ import annotations

import logging
from pathlib import Path

import torch
from rsl_rl.runners import OnPolicyRunner

from quadpush.envs.pushing import EpisodePool, PushingEnv
from quadpush.objects.families import PRIMITIVE_FAMILIES, robot_scales
from quadpush.objects.variants import sample_variant_table
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene, physics_options
from quadpush.sim.factory import make_backend
from quadpush.sim.object_params import batch_from_variants
from quadpush.training.checkpoints import read_checkpoint
from quadpush.training.distributed import current_rank
from quadpush.training.ppo_config import runner_config
from quadpush.training.roa import export_student, export_teacher
from quadpush.training.reward_record import guard_reward, reward_of
from quadpush.training.session import finish, run_training, torch_threads, write_policy

log = logging.getLogger(__name__)
OBS_GROUPS = {"actor": ["policy", "privileged"], "critic": ["policy", "privileged"]}
EXPORTS = {"teacher": export_teacher, "student": export_student}
# Worlds of the environment export_checkpoint builds: the networks do not depend on the count.
EXPORT_WORLDS = 2


def training_pool(objects_cfg: dict, robot: str, size: int, seed: int) -> list:
    """ID variants of both families (the training distribution), `size` each."""
    return [row for family in PRIMITIVE_FAMILIES
            for row in sample_variant_table(objects_cfg, robot, "id", family, size, seed)]


def pushing_env(robot_name: str, walker_path: str | Path, cfg: dict, num_envs: int, threads: int,
                device: str) -> PushingEnv:
    """Training env: worlds reset to random ID rows of both families; `cfg` holds the
    pushing, walker, objects and simulation sections."""
    sim, robot = cfg["simulation"], get_robot(robot_name)
    rows = training_pool(cfg["objects"], robot_name, cfg["pushing"]["train_pool_size"], sim["seed"])
    spec = build_scene(robot_name, rows[0], visual=False, **physics_options(sim))
    models = [spec.compile() for _ in range(num_envs)] if sim["backend"] == "mujoco" else [spec.compile()]
    backend = make_backend(sim["backend"], models, num_envs, robot.base_body, sim["decimation"], threads=threads,
                           device=device)
    walker = torch.jit.load(str(walker_path), map_location=backend.device).eval()
    pool = EpisodePool(rows, batch_from_variants(rows), backend.device)
    size_scale, _ = robot_scales(cfg["objects"], robot_name)
    return PushingEnv(backend, robot, walker, pool, cfg["pushing"], cfg["walker"], size_scale=size_scale,
                      seed=sim["seed"])


def roa_runner_config(pushing_cfg: dict, student_only: bool) -> dict:
    train, roa = pushing_cfg["train"], pushing_cfg["roa"]
    base = runner_config(train, OBS_GROUPS)
    base["algorithm"] = {
        **base["algorithm"],
        "class_name": "quadpush.training.roa:ROAPPO",
        "reg_coef_schedule": list(roa["reg_coef_schedule"]),
        "student_rollout_every": 1 if student_only else roa["student_rollout_every"],
        "adaptation_learning_rate": roa["adaptation_learning_rate"],
    }
    base["actor"] = {
        **base["actor"],
        "class_name": "quadpush.training.roa:ROAActor",
        "latent_dim": roa["latent_dim"],
        "teacher_rnn_hidden_dim": roa["teacher_rnn_hidden_dim"],
        "student_rnn_hidden_dim": roa["student_rnn_hidden_dim"],
    }
    return base


def train_policy(robot: str, policy: str, walker_path: str | Path, cfg: dict, out_dir: str | Path,
                 teacher_checkpoint: str | Path | None = None, threads: int = 1,
                 time_budget_s: float | None = None, restart_on_reward_change: bool = False) -> None:
    """`policy` "teacher": ROA training; "student": adaptation from `teacher_checkpoint`.
    Writes policy.pt (TorchScript), checkpoint.pt and metrics.csv into `out_dir`; with
    `time_budget_s` training may stop early (see `run_training`). A run in `out_dir` that
    trained under another reward raises `RewardChangedError`, or with
    `restart_on_reward_change` (the workflow, rerun because config.yaml's reward changed)
    is set aside and training starts afresh."""
    sim = cfg["simulation"]
    torch_threads(sim["backend"], threads)
    pushing = cfg["pushing"]
    iterations = pushing["train"]["iterations"] if policy == "teacher" else pushing["student"]["iterations"]
    rank = current_rank()
    seeded = {**cfg, "simulation": {**sim, "seed": rank.seed(sim["seed"])}}
    env = pushing_env(robot, walker_path, seeded, rank.share(pushing["train"]["num_envs"]), threads,
                      rank.device(sim["device"]))
    log.info("%s %s: %d envs on %s, %d iterations", robot, policy, env.num_envs, sim["backend"], iterations)
    out_dir = Path(out_dir)
    log_dir = out_dir / "train"
    runner = run_training(env, roa_runner_config(pushing, student_only=policy == "student"), iterations, log_dir,
                          str(env.device), seed=seeded["simulation"]["seed"], init_from=teacher_checkpoint,
                          time_budget_s=time_budget_s, update_threads=threads,
                          prepare_log_dir=lambda: guard_reward(log_dir, reward_of(pushing), restart_on_reward_change))
    if iterations == 0 and not any(log_dir.glob("model_*.pt")):
        runner.save(str(log_dir / "model_0.pt"))  # the student is the teacher run's own student encoder
    finish(runner, log_dir, out_dir / "policy.pt", out_dir / "checkpoint.pt", out_dir / "metrics.csv",
           export=EXPORTS[policy])


def export_checkpoint(robot: str, policy: str, walker_path: str | Path, cfg: dict, checkpoint: str | Path,
                      policy_out: str | Path) -> None:
    """Write the deterministic policy of one checkpoint of a teacher or student run (any
    `train/model_<it>.pt`, or its checkpoint.pt) as train_policy writes a run's last, e.g. to
    score a run's earlier iterations on the ID suite. The environment, on the CPU and on
    EXPORT_WORLDS worlds, only gives the runner its observation shapes."""
    read_checkpoint(checkpoint)
    sim = {**cfg["simulation"], "backend": "mujoco", "device": "cpu"}
    env = pushing_env(robot, walker_path, {**cfg, "simulation": sim}, EXPORT_WORLDS, threads=1, device="cpu")
    runner = OnPolicyRunner(env, roa_runner_config(cfg["pushing"], student_only=policy == "student"), device="cpu")
    runner.load(str(checkpoint), map_location="cpu")
    write_policy(runner, policy_out, EXPORTS[policy])
    log.info("exported %s %s of %s (iteration %d) to %s", robot, policy, checkpoint,
             runner.current_learning_iteration, policy_out)
