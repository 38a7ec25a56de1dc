"""Roll a pushing policy out on every row of a variant table (stage 4).

World i runs row i once, from the row's initial state and goal; the first end of its
episode (time-out, fall, object knocked over or pushed away) is its record. Records
hold final errors, not success: success under a criterion, and time to success, are
scored later from the records and the per-step error traces (quadpush.paper.scoring),
so editing a tolerance reruns only the paper stage.
"""

from __future__ import annotations

import csv
import logging
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict

from quadpush.envs.pushing import EpisodePool, PushingEnv
from quadpush.evaluation.mcap_log import EpisodeLog
from quadpush.envs.rotations import yaw_quat
from quadpush.objects.decompose import Prototype
from quadpush.objects.variants import ObjectVariant
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene, physics_options
from quadpush.sim.factory import make_backend
from quadpush.sim.object_params import batch_from_mesh_variants, batch_from_variants

log = logging.getLogger(__name__)
Policy = Callable[[TensorDict], torch.Tensor]
RECORD_FIELDS = ("final_position_error", "final_yaw_error", "fell", "early_termination", "steps", "episode_s")


def eval_env(robot: str, rows: Sequence[ObjectVariant], prototypes: Mapping[str, Prototype], walker: Callable,
             sim_cfg: dict, pushing_cfg: dict, walker_cfg: dict, size_scale: float, threads: int) -> PushingEnv:
    """One world per row on MuJoCo C: a primitive-pair model per world, or each mesh row's own scene."""
    cfg = get_robot(robot)
    common = {**physics_options(sim_cfg), "visual": False}
    if rows[0].kind == "mesh":
        models = [build_scene(robot, r, prototypes[r.prototype], **common).compile() for r in rows]
        objects = batch_from_mesh_variants(rows, prototypes)
    else:
        spec = build_scene(robot, rows[0], **common)
        models = [spec.compile() for _ in rows]
        objects = batch_from_variants(rows)
    backend = make_backend("mujoco", models, len(rows), cfg.base_body, sim_cfg["decimation"], threads=threads)
    pool = EpisodePool(rows, objects, backend.device)
    return PushingEnv(backend, cfg, walker, pool, pushing_cfg, walker_cfg, size_scale=size_scale, fixed_rows=True,
                      seed=sim_cfg["seed"])


def _object_extent(row: ObjectVariant, env: PushingEnv, index: int) -> tuple[str, np.ndarray]:
    half = env.pool.objects.half_extents[index].cpu().numpy()
    return row.kind, 2 * half


def rollout_rows(env: PushingEnv, policy: Policy, mcap_episodes: int = 0) -> tuple[list[dict], np.ndarray, list[EpisodeLog]]:
    """Records (one per row), error traces (N, T, 2: position, |yaw| per high-level step,
    NaN after the episode ended) and MCAP logs of the first `mcap_episodes` worlds."""
    n, horizon = env.num_envs, env.max_episode_length
    traces = np.full((n, horizon, 2), np.nan, dtype=np.float32)
    finished = torch.zeros(n, dtype=torch.bool)
    records: list[dict | None] = [None] * n
    logs = [EpisodeLog(*_object_extent(env.pool.rows[i], env, i)) for i in range(min(mcap_episodes, n))]
    obs = env.get_observations()
    started = time.perf_counter()
    with torch.inference_mode():
        for step in range(horizon):
            obs, _, dones, extras = env.step(policy(obs))
            final = {k: v.cpu() for k, v in extras["final"].items()}
            active = ~finished
            traces[active.numpy(), step, 0] = final["position_error"][active].numpy()
            traces[active.numpy(), step, 1] = final["yaw_error"][active].numpy()
            for i, episode in enumerate(logs):
                if not finished[i]:
                    goal = torch.cat([final["goal_xy"][i], torch.zeros(1)]).numpy()
                    episode.add((step + 1) * env.dt, {
                        "robot": (final["robot_pose"][i, :3].numpy(), final["robot_pose"][i, 3:].numpy()),
                        "object": (final["object_pose"][i, :3].numpy(), final["object_pose"][i, 3:].numpy()),
                        "goal": (goal, yaw_quat(final["goal_yaw"][i]).numpy()),
                    })
            ended = (dones.cpu() & active).nonzero().flatten().tolist()
            timeouts = extras["time_outs"].cpu()
            for i in ended:
                records[i] = {
                    "final_position_error": float(final["position_error"][i]),
                    "final_yaw_error": float(final["yaw_error"][i]),
                    "fell": bool(final["fallen"][i]),
                    "early_termination": not bool(timeouts[i]),
                    "steps": step + 1,
                    "episode_s": (step + 1) * env.dt,
                }
                finished[i] = True
            if ended:
                env.backend.freeze(torch.tensor(ended, dtype=torch.long))
            if step % 50 == 0 or finished.all():
                elapsed = time.perf_counter() - started
                log.info("step %d/%d, %d/%d episodes done, %.1f s", step + 1, horizon, int(finished.sum()), n, elapsed)
            if finished.all():
                break
    rows = env.pool.rows
    return [{**asdict(rows[i]), **records[i]} for i in range(n)], traces, logs


def write_records(records: Sequence[dict], path: str | Path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(records[0]))
        writer.writeheader()
        writer.writerows(records)


def read_records(path: str | Path) -> list[dict]:
    """Records with numbers parsed; ValueError naming the file if a column is missing."""
    with Path(path).open(newline="") as f:
        rows = list(csv.DictReader(f))
    missing = [c for c in RECORD_FIELDS if rows and c not in rows[0]]
    if not rows or missing:
        raise ValueError(f"{path}: not an evaluation record file (missing {missing or 'rows'})")
    return [_parse(row) for row in rows]


def _parse(row: dict) -> dict:
    out = {}
    for key, value in row.items():
        if value in ("True", "False"):
            out[key] = value == "True"
        else:
            try:
                out[key] = int(value)
            except ValueError:
                try:
                    out[key] = float(value)
                except ValueError:
                    out[key] = value
    return out


def load_policy(kind: str, path: str | Path, device: torch.device) -> Policy:
    """The exported teacher (reads the privileged group) or student (policy group only)."""
    module = torch.jit.load(str(path), map_location=device).eval()
    module.reset()
    if kind == "teacher":
        return lambda obs: module(obs["policy"], obs["privileged"])
    return lambda obs: module(obs["policy"])


def cell_env(robot: str, rows: Sequence[ObjectVariant], prototypes: Mapping[str, Prototype],
             walker_path: str | Path, policy_kind: str, policy_path: str | Path, cfg: Mapping,
             threads: int = 1) -> tuple[PushingEnv, Policy]:
    """The environment and policy of one evaluation cell (`cfg`: the simulation, pushing,
    walker and robot_scale slices evaluation receives), set up the one way evaluation and
    its re-simulations share, so the same seed and threads give the same episodes."""
    from quadpush.training.session import torch_threads

    torch_threads("mujoco", threads)
    env = walker_env(robot, rows, prototypes, walker_path, cfg, threads)
    return env, load_policy(policy_kind, policy_path, env.device)


def shipped_walker(robot: str) -> Path:
    """The walker shipped for `robot`, relative to the repository root (benchmarks run there)."""
    return Path("assets/pretrained") / robot / "walker" / "policy.pt"


def walker_env(robot: str, rows: Sequence[ObjectVariant], prototypes: Mapping[str, Prototype],
               walker_path: str | Path, cfg: Mapping, threads: int = 1) -> PushingEnv:
    """The evaluation env of `rows` on the frozen walker exported at `walker_path`
    (`cfg` as in `cell_env`)."""
    walker = torch.jit.load(str(walker_path), map_location="cpu").eval()
    return eval_env(robot, rows, prototypes, walker, cfg["simulation"], cfg["pushing"], cfg["walker"],
                    cfg["robot_scale"]["size_scale"], threads)


def evaluate_cell(robot: str, policy_kind: str, policy_path: str | Path, walker_path: str | Path,
                  table_path: str | Path, prototype_paths: Sequence[str | Path], cfg: dict, records_out: str | Path,
                  traces_out: str | Path, mcap_dir: str | Path, threads: int = 1) -> None:
    """Evaluate one (robot, policy, suite, family) cell; `cfg` holds the simulation, pushing,
    walker, robot_scale and evaluation.mcap_episodes slices."""
    from quadpush.objects.decompose import load_prototypes
    from quadpush.objects.variants import read_variant_table

    rows = read_variant_table(table_path)
    env, policy = cell_env(robot, rows, load_prototypes(prototype_paths), walker_path, policy_kind, policy_path,
                           cfg, threads)
    log.info("%s %s on %s: %d episodes", robot, policy_kind, table_path, len(rows))
    records, traces, logs = rollout_rows(env, policy, cfg["mcap_episodes"])
    write_records(records, records_out)
    np.savez_compressed(traces_out, errors=traces, dt=env.dt)
    mcap_dir = Path(mcap_dir)
    mcap_dir.mkdir(parents=True, exist_ok=True)
    for i, episode in enumerate(logs):
        episode.write(mcap_dir / f"episode_{i}.mcap")
