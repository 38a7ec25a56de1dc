"""One training run with rsl-rl-lib's OnPolicyRunner: resume, checkpoints, export."""

from __future__ import annotations

import logging
import shutil
import time
from pathlib import Path

import torch
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner

from quadpush.training.checkpoints import latest_readable
from quadpush.training.metrics import write_metrics_csv

log = logging.getLogger(__name__)


def run_training(env: VecEnv, train_cfg: dict, iterations: int, log_dir: str | Path, device: str) -> OnPolicyRunner:
    """Train for `iterations` in total, resuming from the newest readable checkpoint in `log_dir`.

    rsl-rl saves `model_<it>.pt` every `save_interval` iterations and at the end, so a
    killed run loses at most `save_interval` iterations.
    """
    log_dir = Path(log_dir)
    log_dir.mkdir(parents=True, exist_ok=True)
    runner = OnPolicyRunner(env, train_cfg, log_dir=str(log_dir), device=device)
    start = 0
    resume = latest_readable(log_dir)
    if resume is not None:
        runner.load(str(resume), map_location=device)
        start = runner.current_learning_iteration + 1
        runner.current_learning_iteration = start
        log.info("resuming from %s at iteration %d of %d", resume, start, iterations)
    remaining = iterations - start
    if remaining > 0:
        began = time.perf_counter()
        runner.learn(remaining, init_at_random_ep_len=resume is None)
        log.info("trained %d iterations in %.1f s", remaining, time.perf_counter() - began)
    else:
        log.info("all %d iterations already done", iterations)
    return runner


def finish(runner: OnPolicyRunner, log_dir: str | Path, policy_out: str | Path, checkpoint_out: str | Path,
           metrics_out: str | Path) -> None:
    """Export the deterministic policy (TorchScript, normalizer inside), copy the final
    checkpoint and write the per-iteration metrics CSV."""
    policy_out = Path(policy_out)
    runner.export_policy_to_jit(str(policy_out.parent), policy_out.name)
    newest = latest_readable(log_dir)
    if newest is None:
        raise RuntimeError(f"no checkpoint in {log_dir} after training")
    shutil.copyfile(newest, checkpoint_out)
    rows = write_metrics_csv(log_dir, metrics_out)
    log.info("exported %s, %s, %d metric rows", policy_out, checkpoint_out, rows)


def torch_threads(backend: str, threads: int) -> None:
    """On the CPU backend the simulator's threads take the cores: torch intra-op threads
    spinning beside them slowed both by 5-50x in our measurements, so torch gets one."""
    torch.set_num_threads(1 if backend == "mujoco" else max(1, threads))
