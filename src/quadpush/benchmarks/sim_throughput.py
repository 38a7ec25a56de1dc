"""Physics throughput: raw simulator against the pushing environment with a walker in the loop.

    python -m quadpush.benchmarks.sim_throughput --robot go1 --worlds 256 --threads 2
    python -m quadpush.benchmarks.sim_throughput --robot go1 --warp --worlds 1024 4096 16384 --breakdown

CPU: PushingEnv on MujocoBackend against the time its own `mujoco.rollout` calls take
(the same physics states, so the ratio is the environment's overhead alone); also one
standalone rollout of `--raw-steps` steps from the reset states (robots standing still,
fewer contacts than a rollout that moves). GPU (`--warp`): PushingEnv on WarpBackend
against standalone graph-captured `mjw.step` of the same scene. The envs run a
walker-sized MLP (48-512-256-128-12) every walker step; torch uses one CPU thread and
the simulator the others. Prints a Markdown table; env/raw is the figure of merit.
`--breakdown` adds a table of where each high-level step's time goes (walker observation,
MLP, joint targets, physics, robot state, the rest), CUDA synchronized around each call:
on the GPU its physics column is the captured graph's cost in the env's own states.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
import torch
from mujoco import rollout

from quadpush.config import load_config
from quadpush.envs import pushing as pushing_module
from quadpush.envs.pushing import EpisodePool, PushingEnv
from quadpush.envs.robot_state import read_robot_state
from quadpush.objects.variants import sample_variant_table
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene, physics_options
from quadpush.sim.backend import PhysicsBackend
from quadpush.sim.factory import make_backend
from quadpush.sim.mujoco_backend import CONTROL_SPEC, STATE_SPEC
from quadpush.sim.object_params import batch_from_variants


def walker_mlp(device: str) -> torch.nn.Module:
    dims = [48, 512, 256, 128]
    layers: list[torch.nn.Module] = []
    for a, b in zip(dims, dims[1:]):
        layers += [torch.nn.Linear(a, b), torch.nn.ELU()]
    return torch.nn.Sequential(*layers, torch.nn.Linear(128, 12)).to(device).eval()


def _rows(config: dict, robot: str, n: int):
    half = max(1, n // 2)
    return (sample_variant_table(config["objects"], robot, "id", "cuboid", half, 0)
            + sample_variant_table(config["objects"], robot, "id", "cylinder", n - half, 0))


def _models(config: dict, robot: str, rows, per_world: bool):
    spec = build_scene(robot, rows[0], visual=False, **physics_options(config["simulation"]))
    return [spec.compile() for _ in rows] if per_world else [spec.compile()]


def raw_rollout(models, qpos: np.ndarray, ctrl: np.ndarray, threads: int, steps: int) -> float:
    """Physics steps/s of one mujoco.rollout call over every world, from the env's reset states."""
    model = models[0]
    data = [mujoco.MjData(model) for _ in range(max(1, threads))]
    state = np.zeros((len(models), mujoco.mj_stateSize(model, STATE_SPEC)))
    scratch = mujoco.MjData(model)
    for i in range(len(models)):
        scratch.qpos[:] = qpos[i]
        mujoco.mj_getState(model, scratch, state[i], STATE_SPEC)
    control = np.zeros((len(models), steps, mujoco.mj_stateSize(model, CONTROL_SPEC)))
    control[:, :, : model.nu] = ctrl[:, None, :]
    with rollout.Rollout(nthread=threads if threads > 1 else 0) as pool:
        pool.rollout(models, data, state, control[:, :2], control_spec=CONTROL_SPEC, nstep=2)  # warm up
        start = time.perf_counter()
        pool.rollout(models, data, state, control, control_spec=CONTROL_SPEC, nstep=steps)
        return len(models) * steps / (time.perf_counter() - start)


def raw_warp(model: mujoco.MjModel, worlds: int, substeps: int, repeats: int) -> float:
    """Physics steps/s of graph-captured mjw.step (substeps per graph launch)."""
    import mujoco_warp as mjw
    import warp as wp

    from quadpush.sim.warp_backend import DEFAULT_NCONMAX, DEFAULT_NJMAX, put_model

    m = put_model(model)
    d = mjw.make_data(model, nworld=worlds, nconmax=DEFAULT_NCONMAX, njmax=DEFAULT_NJMAX)
    mjw.step(m, d)
    with wp.ScopedCapture() as capture:
        for _ in range(substeps):
            mjw.step(m, d)
    wp.capture_launch(capture.graph)
    wp.synchronize()
    start = time.perf_counter()
    for _ in range(repeats):
        wp.capture_launch(capture.graph)
    wp.synchronize()
    return worlds * substeps * repeats / (time.perf_counter() - start)


def accumulate_seconds(owner: object, name: str, totals: dict[str, float], key: str, sync: bool = False) -> None:
    """Wrap `owner.name` so that every call adds its seconds to `totals[key]`. With `sync`,
    CUDA is synchronized around each call, so the seconds are the GPU work it launched."""
    inner = getattr(owner, name)
    totals.setdefault(key, 0.0)

    def timed(*args, **kwargs):
        if sync:
            torch.cuda.synchronize()
        began = time.perf_counter()
        result = inner(*args, **kwargs)
        if sync:
            torch.cuda.synchronize()
        totals[key] += time.perf_counter() - began
        return result

    setattr(owner, name, timed)


def _pushing_env(config: dict, robot: str, rows, models, backend: str, threads: int, device: str) -> PushingEnv:
    cfg = get_robot(robot)
    sim = config["simulation"]
    b = make_backend(backend, models, len(rows), cfg.base_body, sim["decimation"], threads=threads, device=device)
    pool = EpisodePool(rows, batch_from_variants(rows), b.device)
    return PushingEnv(b, cfg, walker_mlp(str(b.device)), pool, config["pushing"], config["walker"])


def _run(env: PushingEnv, high_level_steps: int) -> float:
    """Seconds of `high_level_steps` env steps with a constant forward command."""
    action = torch.tensor([[0.5, 0.0, 0.0]], device=env.device).expand(env.num_envs, 3)
    cuda = env.device.type == "cuda"
    if cuda:
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(high_level_steps):
        env.step(action)
    if cuda:
        torch.cuda.synchronize()
    return time.perf_counter() - start


def physics_steps(env: PushingEnv, high_level_steps: int) -> int:
    return env.num_envs * high_level_steps * env.decimation * env.backend.substeps


def env_throughput(env: PushingEnv, high_level_steps: int) -> tuple[float, float]:
    """Physics steps/s of PushingEnv, and of its backend.step calls alone (on CUDA these
    only launch graphs: read the standalone raw or the synchronized breakdown)."""
    _run(env, 1)
    seconds: dict[str, float] = {}
    accumulate_seconds(env.backend, "step", seconds, "physics")
    physics = physics_steps(env, high_level_steps)
    return physics / _run(env, high_level_steps), physics / seconds["physics"]


BREAKDOWN_PHASES = ("walker observation", "walker MLP", "joint targets", "physics", "robot state")


def step_breakdown(env: PushingEnv, high_level_steps: int) -> dict[str, float]:
    """Milliseconds per high-level step of each walker-step phase, CUDA synchronized around
    every call; "rest" is the high-level step's own work (task geometry, rewards, resets,
    observations). Wraps the env's callables, so run it last on an env."""
    seconds: dict[str, float] = {}
    sync = env.device.type == "cuda"
    for (owner, name), key in zip([(env.io, "observation"), (env, "walker"), (env.io, "apply"),
                                   (env.backend, "step"), (pushing_module, "read_robot_state")],
                                  BREAKDOWN_PHASES):
        accumulate_seconds(owner, name, seconds, key, sync)
    try:
        total = _run(env, high_level_steps)
    finally:
        pushing_module.read_robot_state = read_robot_state
    ms = {k: 1e3 * v / high_level_steps for k, v in seconds.items()}
    ms["rest"] = 1e3 * total / high_level_steps - sum(ms.values())
    ms["total"] = 1e3 * total / high_level_steps
    return ms


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--worlds", type=int, nargs="+", default=[256])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--warp", action="store_true", help="benchmark MuJoCo Warp on CUDA instead of MuJoCo C")
    parser.add_argument("--high-level-steps", type=int, default=20)
    parser.add_argument("--raw-steps", type=int, default=400)
    parser.add_argument("--breakdown", action="store_true",
                        help="also time each walker-step phase (synchronized) and print a second table")
    args = parser.parse_args()
    config = load_config(args.config)
    torch.set_num_threads(1)
    kind = "MuJoCo Warp (CUDA graph)" if args.warp else f"MuJoCo C rollout, {args.threads} threads"
    print("| robot | worlds | backend | standalone raw steps/s | raw steps/s in the env's calls "
          "| env steps/s (walker MLP in loop) | env/raw |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    breakdowns: dict[int, tuple[dict[str, float], float]] = {}
    for worlds in args.worlds:
        rows = _rows(config, args.robot, worlds)
        models = _models(config, args.robot, rows, per_world=not args.warp)
        env = _pushing_env(config, args.robot, rows, models, "warp" if args.warp else "mujoco", args.threads,
                           "cuda:0" if args.warp else "cpu")
        rate, inside = env_throughput(env, args.high_level_steps)
        if args.warp:
            standalone = raw_warp(models[0], worlds, config["simulation"]["decimation"], args.raw_steps // 4)
            inside_text, raw = "-", standalone
        else:
            env.reset_all()
            b = env.backend
            standalone = raw_rollout(models, b.qpos.numpy(), b.ctrl.numpy(), args.threads, args.raw_steps)
            inside_text, raw = f"{inside:,.0f}", inside
        if args.breakdown:
            ms = step_breakdown(env, args.high_level_steps)
            breakdowns[worlds] = ms, physics_steps(env, 1) / (1e-3 * ms["physics"])
        print(f"| {args.robot} | {worlds} | {kind} | {standalone:,.0f} | {inside_text} | {rate:,.0f} "
              f"| {rate / raw:.2f} |", flush=True)
    if breakdowns:
        print("\nms per high-level step, synchronized around each call (rest: task geometry, rewards, "
              "resets, observations)\n")
        phases = (*BREAKDOWN_PHASES, "rest", "total")
        print("| worlds | " + " | ".join(phases) + " | physics steps/s in the env's states |")
        print("| --- " * (len(phases) + 2) + "|")
        for worlds, (ms, physics_rate) in breakdowns.items():
            print(f"| {worlds} | " + " | ".join(f"{ms[p]:.2f}" for p in phases) + f" | {physics_rate:,.0f} |")


if __name__ == "__main__":
    main()
