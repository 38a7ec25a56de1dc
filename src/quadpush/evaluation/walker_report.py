"""Tracking report of a frozen walker: fixed seeded commands, pushes on, 20 s episodes.

Per world one constant command (seeded, uniform in the robot's command range); errors
are averaged over the steps after the first 2 s (the walker reaching speed) and over
worlds that did not fall. Falls: share of worlds that fell at least once.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402

from quadpush.training.session import torch_threads  # noqa: E402
from quadpush.training.walker import walker_env  # noqa: E402

log = logging.getLogger(__name__)
SETTLE_S = 2.0


def tracking_report(robot: str, policy_path: str | Path, walker_cfg: dict, sim_cfg: dict, report_cfg: dict,
                    threads: int = 1, device: str = "cpu") -> dict:
    torch_threads(sim_cfg["backend"], threads)
    cfg = {**walker_cfg, "episode_s": report_cfg["episode_s"], "command_resample_s": 1e9}
    env = walker_env(robot, cfg, sim_cfg, report_cfg["num_envs"], threads, report_cfg["seed"], device)
    policy = torch.jit.load(str(policy_path), map_location=env.device).eval()
    gen = torch.Generator(device=env.device).manual_seed(report_cfg["seed"])
    io = env.io
    commands = io.command_low + (io.command_high - io.command_low) * torch.rand(env.num_envs, 3, generator=gen, device=env.device)
    io.command[:] = commands
    obs = env.refresh_observations()
    fell = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
    errors = {"vx": [], "vy": [], "wz": [], "planar_speed": []}
    settle_steps = int(SETTLE_S / env.dt)
    with torch.inference_mode():
        for step in range(env.max_episode_length - 1):
            obs, _, dones, extras = env.step(policy(obs["policy"]))
            fell |= dones & ~extras["time_outs"]
            io.command[:] = commands  # resets clear the command: keep each world's own
            if step >= settle_steps:
                v, w = env.state.lin_vel_b, env.state.ang_vel_b
                errors["vx"].append((v[:, 0] - commands[:, 0]).abs())
                errors["vy"].append((v[:, 1] - commands[:, 1]).abs())
                errors["wz"].append((w[:, 2] - commands[:, 2]).abs())
                errors["planar_speed"].append((v[:, :2] - commands[:, :2]).norm(dim=-1))
    upright = ~fell
    per_world = {k: torch.stack(v).mean(0) for k, v in errors.items()}
    report = {
        "robot": robot,
        "worlds": env.num_envs,
        "episode_s": report_cfg["episode_s"],
        "seed": report_cfg["seed"],
        "fall_rate": float(fell.float().mean()),
        "mean_abs_error": {k: float(v[upright].mean()) if upright.any() else float("nan") for k, v in per_world.items()},
        "commands": commands.cpu().tolist(),
        "per_world_planar_speed_error": per_world["planar_speed"].cpu().tolist(),
        "per_world_yaw_rate_error": per_world["wz"].cpu().tolist(),
        "fell": fell.cpu().tolist(),
    }
    log.info("%s walker: fall rate %.3f, errors %s", robot, report["fall_rate"], report["mean_abs_error"])
    return report


def write_report(report: dict, json_out: str | Path, plot_out: str | Path) -> None:
    Path(json_out).write_text(json.dumps(report, indent=1))
    commands = torch.tensor(report["commands"])
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    speed = commands[:, :2].norm(dim=-1)
    colors = ["tab:red" if f else "tab:blue" for f in report["fell"]]
    axes[0].scatter(speed, report["per_world_planar_speed_error"], c=colors, s=14)
    axes[0].set(xlabel="commanded planar speed [m/s]", ylabel="mean planar speed error [m/s]")
    axes[1].scatter(commands[:, 2].abs(), report["per_world_yaw_rate_error"], c=colors, s=14)
    axes[1].set(xlabel="|commanded yaw rate| [rad/s]", ylabel="mean yaw-rate error [rad/s]")
    fig.suptitle(f"{report['robot']} walker, {report['worlds']} seeded commands with pushes; "
                 f"falls {100 * report['fall_rate']:.1f}% (red)")
    fig.savefig(plot_out, dpi=120)
    plt.close(fig)
