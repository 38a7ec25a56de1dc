"""Where a pushing step's GPU time goes on MuJoCo Warp, in the states a shipped teacher pushes in.

    python -m quadpush.benchmarks.physics_kernels --robot go1 --worlds 4096 --solver model 10/50 tol=1e-5 cg

Each `--solver` setting is "model" (the robot's own solver: Menagerie's Newton, 100 / 50
iterations, tolerance 1e-8, which MuJoCo Warp raises to 1e-6) or comma-joined changes to
it: "N/M" caps the Newton and line-search iterations, "tol=X" sets the convergence
tolerance, "cg" or "newton" the algorithm, "pyramidal" or "elliptic" the friction cones
(Menagerie's: elliptic), e.g. "cg", "10/50,tol=1e-5". For each setting
it builds the training environment (`quadpush.training.pushing.pushing_env`: worlds reset
to random ID rows of both families, on the shipped walker) and drives it with the robot's
shipped teacher for `--warm` high-level steps, so that the robots walk into their objects
as they do in training. Then:

- `--steps` high-level steps as the environment runs them (graph-captured physics), timed:
  ms per high-level step, the figure the settings compare by, and its ratio to the first;
- `--profile-steps` physics steps run uncaptured under Warp's kernel timing: GPU ms per
  physics step, solver iterations per world (the mean, and the maximum, which every world
  of a captured batch waits for), the share of world-steps that stopped at the iteration
  cap rather than converged, and the `--top` kernels by GPU time.

The teacher acts deterministically here, while training samples actions around it. Each
setting builds its own model; a new line-search cap or algorithm compiles its kernels anew.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass

import torch

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.evaluation.pushing_eval import load_policy, shipped_walker
from quadpush.scene import CONES, SOLVERS
from quadpush.training.pushing import pushing_env


@dataclass(frozen=True)
class KernelTime:
    name: str
    ms_per_step: float  # GPU milliseconds per physics step
    launches_per_step: float


def solver_overrides(setting: str) -> list[str]:
    """`--set` items of a `--solver` setting (module docstring)."""
    if setting == "model":
        return []
    overrides = []
    for change in setting.split(","):
        try:
            if change in SOLVERS:
                overrides.append(f"simulation.solver={change}")
            elif change in CONES:
                overrides.append(f"simulation.cone={change}")
            elif change.startswith("tol="):
                # YAML reads 1e-05 as a string; 1.0e-05 is a float
                overrides.append(f"simulation.solver_tolerance={float(change[4:]):.3e}")
            else:
                newton, line_search = (int(part) for part in change.split("/"))
                overrides += [f"simulation.solver_iterations={newton}", f"simulation.ls_iterations={line_search}"]
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"--solver takes 'model' or comma-joined N/M, tol=X, {', '.join([*SOLVERS, *CONES])}; "
                f"got {setting!r}") from None
    return overrides


def kernel_times(activities: Iterable[tuple[str, float]], physics_steps: int) -> list[KernelTime]:
    """(kernel name, elapsed ms) activities summed per name, slowest first."""
    elapsed: dict[str, float] = defaultdict(float)
    launches: dict[str, int] = defaultdict(int)
    for name, ms in activities:
        elapsed[name] += ms
        launches[name] += 1
    rows = [KernelTime(name, elapsed[name] / physics_steps, launches[name] / physics_steps) for name in elapsed]
    return sorted(rows, key=lambda row: row.ms_per_step, reverse=True)


@dataclass(frozen=True)
class SettingProfile:
    setting: str
    ms_per_high_level_step: float
    early_ends_per_1000: float  # episodes ended by a termination, per 1,000 world high-level steps
    gpu_ms_per_physics_step: float
    iterations_mean: float
    iterations_max: float
    at_cap: float  # share of world-steps whose solve stopped at the iteration cap
    kernels: list[KernelTime]


def profile_setting(config: dict, robot: str, worlds: int, setting: str, args: argparse.Namespace) -> SettingProfile:
    """Warm up, time the captured environment, then profile uncaptured physics (module docstring)."""
    import mujoco_warp as mjw
    import warp as wp

    cfg = apply_overrides(config, [*args.set, *solver_overrides(setting)])
    env = pushing_env(robot, args.walker or shipped_walker(robot), cfg, worlds, threads=1, device=args.device)
    policy = load_policy("teacher", args.teacher or f"assets/pretrained/{robot}/teacher/policy.pt", env.device)
    sync = torch.cuda.synchronize if env.device.type == "cuda" else lambda: None
    obs = env.get_observations()
    with torch.inference_mode():
        for _ in range(args.warm):
            obs, *_ = env.step(policy(obs))
        sync()
        began = time.perf_counter()
        early = torch.zeros((), dtype=torch.long, device=env.device)
        for _ in range(args.steps):
            obs, _, dones, extras = env.step(policy(obs))
            early += (dones.bool() & ~extras["time_outs"].bool()).sum()
        sync()
        ms_per_high_level_step = 1e3 * (time.perf_counter() - began) / args.steps

    backend = env.backend
    niter = wp.to_torch(backend.data.solver_niter)
    cap = backend.model.opt.iterations
    means, maxima, capped = [], [], []
    with wp.ScopedDevice(backend.data.qpos.device):  # kernel timing records CUDA activity only
        wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
        for _ in range(args.profile_steps):
            mjw.step(backend.model, backend.data)
            means.append(float(niter.float().mean()))
            maxima.append(float(niter.max()))
            capped.append(float((niter >= cap).float().mean()))
        activities = [(r.name, r.elapsed) for r in wp.timing_end()]
    kernels = kernel_times(activities, args.profile_steps)
    return SettingProfile(setting, ms_per_high_level_step, 1e3 * int(early) / (args.steps * worlds),
                          sum(k.ms_per_step for k in kernels),
                          statistics.mean(means), statistics.mean(maxima), statistics.mean(capped), kernels)


def summary_table(robot: str, worlds: int, profiles: list[SettingProfile]) -> str:
    first = profiles[0].ms_per_high_level_step
    lines = ["| robot | worlds | solver | ms per high-level step | speed-up | early ends per 1,000 world-steps "
             "| GPU ms per physics step (uncaptured) | solver iterations, mean / max over worlds "
             "| world-steps at the cap |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for p in profiles:
        lines.append(f"| {robot} | {worlds} | {p.setting} | {p.ms_per_high_level_step:.1f} "
                     f"| {first / p.ms_per_high_level_step:.2f}x | {p.early_ends_per_1000:.1f} "
                     f"| {p.gpu_ms_per_physics_step:.3f} "
                     f"| {p.iterations_mean:.2f} / {p.iterations_max:.1f} | {p.at_cap:.2%} |")
    return "\n".join(lines)


def kernel_table(profile: SettingProfile, top: int) -> str:
    total = profile.gpu_ms_per_physics_step
    lines = [f"Solver {profile.setting}: top {top} kernels", "",
             "| kernel | GPU ms per physics step | share | launches per physics step |", "| --- | --- | --- | --- |"]
    for k in profile.kernels[:top]:
        share = k.ms_per_step / total if total else float("nan")
        lines.append(f"| {k.name} | {k.ms_per_step:.4f} | {share:.1%} | {k.launches_per_step:.1f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--worlds", type=int, default=1024)
    parser.add_argument("--solver", nargs="+", default=["model", "10/50"])
    parser.add_argument("--walker", help="walker policy.pt (default: the robot's shipped walker)")
    parser.add_argument("--teacher", help="teacher policy.pt (default: the robot's shipped teacher)")
    parser.add_argument("--device", default="cuda:0")
    parser.add_argument("--warm", type=int, default=48, help="high-level steps before timing")
    parser.add_argument("--steps", type=int, default=24, help="high-level steps timed (a training iteration's)")
    parser.add_argument("--profile-steps", type=int, default=40, help="physics steps under kernel timing")
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    for setting in args.solver:
        solver_overrides(setting)  # reject a malformed setting before anything compiles
    config = apply_overrides(load_config(args.config), ["simulation.backend=warp", f"simulation.device={args.device}"])
    torch.set_num_threads(1)
    profiles = [profile_setting(config, args.robot, args.worlds, s, args) for s in args.solver]
    print(summary_table(args.robot, args.worlds, profiles))
    for profile in profiles:
        print()
        print(kernel_table(profile, args.top))


if __name__ == "__main__":
    main()
