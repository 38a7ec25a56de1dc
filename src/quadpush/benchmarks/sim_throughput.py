"""Physics throughput: raw simulator against the pushing environment with a walker in the loop.

    python -m quadpush.benchmarks.sim_throughput --robot go1 --worlds 256 --threads 2
    python -m quadpush.benchmarks.sim_throughput --robot go1 --warp --worlds 1024 4096 16384

CPU: PushingEnv on MujocoBackend against the time its own `mujoco.rollout` calls take
(the same physics states, so the ratio is the environment's overhead alone); also one
standalone rollout of `--raw-steps` steps from the reset states (robots standing still,
fewer contacts than a rollout that moves). GPU (`--warp`): PushingEnv on WarpBackend
against standalone graph-captured `mjw.step` of the same scene. The envs run a
walker-sized MLP (48-512-256-128-12) every walker step; torch uses one CPU thread and
the simulator the others. Prints a Markdown table; env/raw is the figure of merit.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
import torch
from mujoco import rollout

from quadpush.config import load_config
from quadpush.envs.pushing import EpisodePool, PushingEnv
from quadpush.objects.variants import sample_variant_table
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene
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
    spec = build_scene(robot, rows[0], colliders=config["simulation"]["colliders"],
                       timestep=config["simulation"]["timestep"], visual=False)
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

    from quadpush.sim.warp_backend import DEFAULT_NCONMAX, DEFAULT_NJMAX

    m = mjw.put_model(model)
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


def time_steps(backend: PhysicsBackend) -> list[float]:
    """Wrap `backend.step` so that the returned one-item list accumulates its seconds."""
    seconds = [0.0]
    step = backend.step

    def timed_step() -> None:
        began = time.perf_counter()
        step()
        seconds[0] += time.perf_counter() - began

    backend.step = timed_step
    return seconds


def env_throughput(config: dict, robot: str, rows, models, backend: str, threads: int, device: str,
                   high_level_steps: int) -> tuple[float, float, PushingEnv]:
    """Physics steps/s of PushingEnv stepping with a constant forward command, and of its
    backend.step calls alone (on CUDA these only launch graphs: read the standalone raw)."""
    cfg = get_robot(robot)
    sim = config["simulation"]
    b = make_backend(backend, models, len(rows), cfg.base_body, sim["decimation"], threads=threads, device=device)
    pool = EpisodePool(rows, batch_from_variants(rows), b.device)
    env = PushingEnv(b, cfg, walker_mlp(str(b.device)), pool, config["pushing"], config["walker"])
    action = torch.tensor([[0.5, 0.0, 0.0]], device=b.device).expand(len(rows), 3)
    env.step(action)
    physics_seconds = time_steps(b)
    if b.device.type == "cuda":
        torch.cuda.synchronize()
    start = time.perf_counter()
    for _ in range(high_level_steps):
        env.step(action)
    if b.device.type == "cuda":
        torch.cuda.synchronize()
    physics = len(rows) * high_level_steps * env.decimation * b.substeps
    return physics / (time.perf_counter() - start), physics / physics_seconds[0], env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--worlds", type=int, nargs="+", default=[256])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--warp", action="store_true", help="benchmark MuJoCo Warp on CUDA instead of MuJoCo C")
    parser.add_argument("--high-level-steps", type=int, default=20)
    parser.add_argument("--raw-steps", type=int, default=400)
    args = parser.parse_args()
    config = load_config(args.config)
    torch.set_num_threads(1)
    kind = "MuJoCo Warp (CUDA graph)" if args.warp else f"MuJoCo C rollout, {args.threads} threads"
    print("| robot | worlds | backend | standalone raw steps/s | raw steps/s in the env's calls "
          "| env steps/s (walker MLP in loop) | env/raw |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for worlds in args.worlds:
        rows = _rows(config, args.robot, worlds)
        if args.warp:
            models = _models(config, args.robot, rows, per_world=False)
            env, _, _ = env_throughput(config, args.robot, rows, models, "warp", args.threads, "cuda:0",
                                       args.high_level_steps)
            standalone = raw_warp(models[0], worlds, config["simulation"]["decimation"], args.raw_steps // 4)
            inside, raw = "-", standalone
        else:
            models = _models(config, args.robot, rows, per_world=True)
            env, raw, pushing = env_throughput(config, args.robot, rows, models, "mujoco", args.threads, "cpu",
                                               args.high_level_steps)
            pushing.reset_all()
            b = pushing.backend
            standalone = raw_rollout(models, b.qpos.numpy(), b.ctrl.numpy(), args.threads, args.raw_steps)
            inside = f"{raw:,.0f}"
        print(f"| {args.robot} | {worlds} | {kind} | {standalone:,.0f} | {inside} | {env:,.0f} | {env / raw:.2f} |",
              flush=True)


if __name__ == "__main__":
    main()
