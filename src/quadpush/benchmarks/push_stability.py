"""Physics stability of pushing: how many worlds launch their object under a scripted push.

    python -m quadpush.benchmarks.push_stability --robots go1 anymal_c spot --worlds 64

Each world pushes toward its object (body-frame command toward the object's centre plus
Gaussian noise, redrawn every high-level step) on the robot's shipped walker, for one
episode, with the ID cuboids and cylinders and MuJoCo C as the `evaluate` rule runs it.
A world counts as blown up when its object moves faster than `--max-speed` or ends further
than `--max-error` from the goal: no push by a walker does that, only a solver failure.
Prints one Markdown row per robot with the first such worlds.
"""

from __future__ import annotations

import argparse

import torch

from quadpush import rule_params
from quadpush.config import load_config
from quadpush.envs.rotations import rotate_planar
from quadpush.evaluation.pushing_eval import shipped_walker, walker_env
from quadpush.objects.variants import sample_variant_table


def push_command(env, noise: float, gen: torch.Generator) -> torch.Tensor:
    """Walk at the object: forward and turning toward its centre, plus noise."""
    geo = env.geo
    rel = rotate_planar(geo.object_xy - geo.robot_xy, -geo.robot_yaw)
    bearing = torch.atan2(rel[:, 1], rel[:, 0])
    command = torch.stack([0.8 * torch.cos(bearing), 0.3 * torch.sin(bearing), 1.5 * bearing], -1)
    return command + noise * torch.randn(command.shape, generator=gen)


def past_thresholds(speed: torch.Tensor, error: torch.Tensor, max_speed: float, max_error: float) -> torch.Tensor:
    """Worlds whose object moves faster or lies farther from its goal than allowed, or whose
    state is no longer finite (a NaN compares False with every threshold)."""
    return ~(torch.isfinite(speed) & torch.isfinite(error)) | (speed > max_speed) | (error > max_error)


def blown_up_worlds(config: dict, robot: str, worlds: int, noise: float, max_speed: float, max_error: float,
                    threads: int, seed: int = 0) -> tuple[dict[int, int], list]:
    """{world: high-level step it blew up at} over one episode per world, and the rows."""
    cfg = rule_params.evaluation_params(config, robot)
    half = worlds // 2
    rows = (sample_variant_table(config["objects"], robot, "id", "cuboid", half, seed)
            + sample_variant_table(config["objects"], robot, "id", "cylinder", worlds - half, seed))
    env = walker_env(robot, rows, {}, shipped_walker(robot), cfg, threads)
    gen = torch.Generator().manual_seed(seed)
    v = env.backend.layout.object_qvel
    ended = torch.zeros(worlds, dtype=torch.bool)
    blown: dict[int, int] = {}
    for step in range(env.max_episode_length):
        _, _, dones, extras = env.step(push_command(env, noise, gen))
        speed = env.backend.qvel[:, v : v + 3].float().norm(dim=-1)
        bad = past_thresholds(speed, extras["final"]["position_error"], max_speed, max_error) & ~ended
        for world in bad.nonzero().flatten().tolist():
            blown.setdefault(world, step)
        ended |= dones
    return blown, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robots", nargs="+", default=["go1", "anymal_c", "spot"])
    parser.add_argument("--worlds", type=int, default=64)
    parser.add_argument("--noise", type=float, default=0.5, help="std of the command noise")
    parser.add_argument("--max-speed", type=float, default=10.0, help="[m/s]")
    parser.add_argument("--max-error", type=float, default=20.0, help="[m] object to goal")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    config = load_config(args.config)
    torch.set_num_threads(1)
    print("| robot | worlds | blown up | first (world, kind, high-level step) |")
    print("| --- | --- | --- | --- |")
    for robot in args.robots:
        blown, rows = blown_up_worlds(config, robot, args.worlds, args.noise, args.max_speed, args.max_error,
                                      args.threads)
        first = ", ".join(f"({w}, {rows[w].kind}, {s})" for w, s in sorted(blown.items(), key=lambda ws: ws[1])[:4])
        print(f"| {robot} | {args.worlds} | {len(blown)} | {first or '-'} |", flush=True)


if __name__ == "__main__":
    main()
