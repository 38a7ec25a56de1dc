"""Locomotion and pushing environments on the MuJoCo C backend with a Go1, 8 worlds.

Real physics throughout: resets, terminations, time-outs and determinism are checked on
what the simulator state holds after env.step(), not on the env's own bookkeeping only.
"""

from __future__ import annotations

import copy
import math

import mujoco
import numpy as np
import pytest
import torch
from tensordict import TensorDict

from quadpush.config import load_config
from quadpush.envs.locomotion import LocomotionEnv
from quadpush.envs.pushing import EpisodePool, PushingEnv
from quadpush.envs.rotations import body_z_cos, rotate_planar, wrap_angle, yaw_of
from quadpush.objects.mjcf import inertial
from quadpush.objects.variants import ObjectVariant, sample_variant_table
from quadpush.robots.registry import get_robot
from quadpush.scene import INACTIVE_SIZE, build_scene
from quadpush.sim.layout import scene_layout
from quadpush.sim.mujoco_backend import MujocoBackend
from quadpush.sim.object_params import batch_from_variants
from snakemake_helpers import REPO

N = 8
CFG = load_config(REPO / "config.yaml")
ROBOT = get_robot("go1")
SUBSTEPS = CFG["simulation"]["decimation"]
ROWS = (sample_variant_table(CFG["objects"], "go1", "id", "cuboid", 4, 0)
        + sample_variant_table(CFG["objects"], "go1", "id", "cylinder", 4, 0))


def _backend(spec: mujoco.MjSpec, n: int = N, threads: int = 2) -> MujocoBackend:
    return MujocoBackend([spec.compile() for _ in range(n)], ROBOT.base_body, substeps=SUBSTEPS, threads=threads)


def _fixed_actions(step: int, n: int = N, dim: int = 12) -> torch.Tensor:
    return (0.3 * torch.sin(0.7 * torch.arange(dim) + 0.5 * step)).expand(n, dim).clone()


# -- locomotion ----------------------------------------------------------------------
def loco_env(threads: int = 2, seed: int = 0) -> LocomotionEnv:
    spec = build_scene("go1", visual=False)
    backend = _backend(spec, threads=threads)
    return LocomotionEnv(backend, ROBOT, backend.models[0], CFG["walker"], seed=seed)


def test_locomotion_step_returns_vecenv_tensors():
    env = loco_env()
    assert env.num_envs == N and env.num_actions == 12
    obs0 = env.get_observations()
    assert isinstance(obs0, TensorDict) and set(obs0.keys()) == {"policy"}
    assert obs0["policy"].shape == (N, 48)
    obs, rewards, dones, extras = env.step(torch.zeros(N, 12))
    assert isinstance(obs, TensorDict) and set(obs.keys()) == {"policy"}
    assert obs["policy"].shape == (N, 48) and obs["policy"].dtype == torch.float32
    assert rewards.shape == (N,) and dones.shape == (N,) and dones.dtype == torch.bool
    assert extras["time_outs"].shape == (N,)
    assert torch.isfinite(obs["policy"]).all() and torch.isfinite(rewards).all()
    assert not dones.any()
    # The observation is of the simulator's state: upright robots at reset see gravity below.
    gravity = obs["policy"][:, 6:9]
    torch.testing.assert_close(gravity, torch.tensor([0.0, 0.0, -1.0]).expand(N, 3), atol=0.05, rtol=0.0)


def test_locomotion_pays_the_base_height_term_against_a_share_of_standing_height():
    cfg = copy.deepcopy(CFG["walker"])
    assert cfg["rewards"]["base_height"] == 0.0  # off unless a robot's override sets it
    cfg["rewards"].update(base_height=-50.0, base_height_target_ratio=0.65)
    backend = _backend(build_scene("go1", visual=False))
    env = LocomotionEnv(backend, ROBOT, backend.models[0], cfg, seed=0)
    _, _, dones, _ = env.step(torch.zeros(N, 12))
    assert not dones.any()
    height = env.state.base_pos[:, 2]
    expected = -50.0 * (height - 0.65 * ROBOT.standing_height).square() * env.dt
    torch.testing.assert_close(env.episode_sums["base_height"], expected.to(env.episode_sums["base_height"].dtype))
    assert env.episode_sums["base_height"].lt(0).all()


def test_locomotion_resets_place_standing_robots():
    env = loco_env()
    qpos, qvel = env.backend.qpos, env.backend.qvel
    torch.testing.assert_close(qpos[:, :2], torch.zeros(N, 2, dtype=qpos.dtype))
    torch.testing.assert_close(qpos[:, 2], torch.full((N,), ROBOT.standing_height, dtype=qpos.dtype))
    torch.testing.assert_close(body_z_cos(qpos[:, 3:7]), torch.ones(N, dtype=qpos.dtype))
    assert (qvel == 0).all()
    default = torch.tensor(ROBOT.default_joint_pos, dtype=qpos.dtype)
    assert ((qpos[:, 7:19] - default).abs() <= 0.05 + 1e-12).all()  # the reset's joint noise
    assert yaw_of(qpos[:, 3:7]).unique().numel() == N  # random headings


def test_locomotion_time_out_and_auto_reset():
    env = loco_env()
    m = env.max_episode_length
    assert m == round(CFG["walker"]["episode_s"] / (env.backend.timestep * SUBSTEPS))
    env.episode_length_buf[:4] = m - 1
    env.episode_length_buf[4:] = m - 3
    action = torch.full((N, 12), 0.2)
    obs, _, dones, extras = env.step(action)
    assert extras["time_outs"].tolist() == [True] * 4 + [False] * 4
    assert dones.tolist() == [True] * 4 + [False] * 4
    assert env.episode_length_buf.tolist() == [0] * 4 + [m - 2] * 4
    assert extras["log"]  # episode sums of the finished worlds are logged
    # The finished worlds were reset in the simulator: standing at the origin, at rest.
    qpos, qvel = env.backend.qpos, env.backend.qvel
    torch.testing.assert_close(qpos[:4, :2], torch.zeros(4, 2, dtype=qpos.dtype))
    torch.testing.assert_close(qpos[:4, 2], torch.full((4,), ROBOT.standing_height, dtype=qpos.dtype))
    assert (qvel[:4] == 0).all()
    assert (qvel[4:, :3] != 0).any()  # the others kept walking
    # ... and the observation returned is of the reset state: no velocity, no last action.
    policy = obs["policy"]
    assert (policy[:4, 0:6] == 0).all() and (policy[:4, 36:48] == 0).all()
    torch.testing.assert_close(policy[4:, 36:48], action[4:])
    _, _, dones, extras = env.step(action)
    assert not dones[:4].any()
    _, _, dones, extras = env.step(action)
    assert extras["time_outs"].tolist() == [False] * 4 + [True] * 4


def test_locomotion_knocked_over_world_is_terminated_and_reset():
    env = loco_env()
    env.backend.qpos[3, 3:7] = torch.tensor([0.0, 1.0, 0.0, 0.0], dtype=env.backend.qpos.dtype)  # upside down
    _, rewards, dones, extras = env.step(torch.zeros(N, 12))
    assert dones.tolist() == [i == 3 for i in range(N)]
    assert not extras["time_outs"].any()
    assert float(rewards[3]) < CFG["walker"]["rewards"]["termination"] + 1.0  # the termination penalty
    assert (rewards[[0, 1, 2, 4, 5, 6, 7]] > -1.0).all()
    qpos = env.backend.qpos
    assert float(body_z_cos(qpos[3:4, 3:7])[0]) == pytest.approx(1.0)
    assert float(qpos[3, 2]) == pytest.approx(ROBOT.standing_height)
    assert int(env.episode_length_buf[3]) == 0
    assert float(env.state.up_cos[3]) == pytest.approx(1.0, abs=1e-6)


def test_locomotion_low_base_is_terminated():
    env = loco_env()
    env.backend.qpos[5, 2] = 0.3 * ROBOT.standing_height  # below min_height_ratio, upright
    _, _, dones, extras = env.step(torch.zeros(N, 12))
    assert dones.tolist() == [i == 5 for i in range(N)]
    assert not extras["time_outs"].any()


def _loco_rollout(threads: int, seed: int = 0):
    env = loco_env(threads=threads, seed=seed)
    env.episode_length_buf[:2] = env.max_episode_length - 5  # resets inside the rollout draw random numbers
    obs, rewards, dones = [env.get_observations()["policy"].clone()], [], []
    for k in range(20):
        o, r, d, _ = env.step(_fixed_actions(k))
        obs.append(o["policy"].clone())
        rewards.append(r.clone())
        dones.append(d.clone())
    return torch.stack(obs), torch.stack(rewards), torch.stack(dones), env.backend.qpos.clone()


def test_locomotion_same_seed_is_bit_identical_across_thread_counts():
    obs_a, rew_a, done_a, qpos_a = _loco_rollout(threads=2)
    obs_b, rew_b, done_b, qpos_b = _loco_rollout(threads=2)
    obs_c, rew_c, done_c, qpos_c = _loco_rollout(threads=1)
    assert done_a[:, :2].any()  # the rollout did cross a reset
    for other in ((obs_b, rew_b, done_b, qpos_b), (obs_c, rew_c, done_c, qpos_c)):
        assert torch.equal(obs_a, other[0])
        assert torch.equal(rew_a, other[1])
        assert torch.equal(done_a, other[2])
        assert torch.equal(qpos_a, other[3])
    obs_d, *_ = _loco_rollout(threads=2, seed=1)
    assert not torch.equal(obs_a, obs_d)


def test_locomotion_force_bound_magnitude_clips_per_axis_draws_onto_the_disc():
    backend = _backend(build_scene("go1", visual=False), n=2, threads=1)
    envs = {}
    for bound in ("axis", "magnitude"):
        cfg = copy.deepcopy(CFG["walker"])
        cfg["force"]["bound"] = bound
        envs[bound] = LocomotionEnv(backend, ROBOT, backend.models[0], cfg, seed=3)
    per_axis, bounded = envs["axis"]._draw_force(4000), envs["magnitude"]._draw_force(4000)
    peak = CFG["walker"]["force"]["max_per_kg"] * envs["axis"].robot_mass
    outside = per_axis.norm(dim=1) > peak
    assert 0.1 < outside.float().mean() < 0.3  # the box's corners beyond the disc: 1 - pi/4
    assert per_axis.abs().max() <= peak and bounded.norm(dim=1).max() <= peak * (1 + 1e-6)
    torch.testing.assert_close(bounded[~outside], per_axis[~outside], rtol=0.0, atol=0.0)
    torch.testing.assert_close(bounded[outside].norm(dim=1), torch.full((int(outside.sum()),), peak))
    cosine = torch.nn.functional.cosine_similarity(bounded[outside], per_axis[outside])
    torch.testing.assert_close(cosine, torch.ones_like(cosine))


# -- pushing -------------------------------------------------------------------------
def walker() -> torch.nn.Module:
    with torch.random.fork_rng():
        torch.manual_seed(0)
        return torch.nn.Sequential(torch.nn.Linear(48, 64), torch.nn.ELU(), torch.nn.Linear(64, 12))


def push_env(rows: list[ObjectVariant] = ROWS, threads: int = 2, fixed_rows: bool = True, seed: int = 0,
             n: int | None = None, pushing_cfg: dict = CFG["pushing"]) -> PushingEnv:
    spec = build_scene("go1", rows[0], visual=False)
    backend = _backend(spec, n=len(rows) if n is None else n, threads=threads)
    pool = EpisodePool(rows, batch_from_variants(rows), backend.device)
    return PushingEnv(backend, ROBOT, walker(), pool, pushing_cfg, CFG["walker"], fixed_rows=fixed_rows, seed=seed)


def _rest_height(row: ObjectVariant) -> float:
    return row.hz if row.kind == "box" else row.half_height


def _check_episode_start(env: PushingEnv, world: int, row: ObjectVariant) -> None:
    """World `world` is at the initial conditions of `row`."""
    qpos, qvel, layout = env.backend.qpos, env.backend.qvel, env.backend.layout
    q, v = layout.object_qpos, layout.object_qvel
    obj = qpos[world, q : q + 7]
    assert obj[:2].tolist() == pytest.approx([0.0, 0.0], abs=1e-12)
    assert float(obj[2]) == pytest.approx(_rest_height(row), abs=1e-6)
    assert float(yaw_of(obj[3:7])) == pytest.approx(row.yaw, abs=1e-6)
    assert float(body_z_cos(obj[3:7])) == pytest.approx(1.0)
    assert (qvel[world, v : v + 6] == 0).all()
    assert qpos[world, :2].tolist() == pytest.approx([row.robot_x, row.robot_y], abs=1e-6)
    assert float(qpos[world, 2]) == pytest.approx(ROBOT.standing_height)
    assert float(wrap_angle(yaw_of(qpos[world, 3:7]) - row.robot_yaw)) == pytest.approx(0.0, abs=1e-6)
    assert (qvel[world, :18] == 0).all()
    assert env.goal_xy[world].tolist() == pytest.approx([row.goal_x, row.goal_y], abs=1e-6)
    assert float(env.goal_yaw[world]) == pytest.approx(row.goal_yaw, abs=1e-6)


def _reference_object(row: ObjectVariant) -> tuple[mujoco.MjModel, int, int, int]:
    """A model compiled for the row itself: what set_objects must reproduce."""
    model = build_scene("go1", row, visual=False).compile()
    layout = scene_layout(model, ROBOT.base_body)
    return model, layout.object_body, layout.box_geom, layout.cylinder_geom


def _inertia_tensor(model: mujoco.MjModel, body: int) -> np.ndarray:
    """Inertia about the CoM in the body frame, from body_inertia and body_iquat."""
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.body_iquat[body])
    rot = rot.reshape(3, 3)
    return rot @ np.diag(model.body_inertia[body]) @ rot.T


def _check_object_fields(model: mujoco.MjModel, row: ObjectVariant) -> None:
    layout = scene_layout(model, ROBOT.base_body)
    body, box, cyl = layout.object_body, layout.box_geom, layout.cylinder_geom
    assert model.geom_type[box] == mujoco.mjtGeom.mjGEOM_BOX
    assert model.geom_type[cyl] == mujoco.mjtGeom.mjGEOM_CYLINDER
    if row.kind == "box":
        np.testing.assert_allclose(model.geom_size[box], [row.hx, row.hy, row.hz], rtol=1e-6)
        np.testing.assert_allclose(model.geom_size[cyl, :2], [INACTIVE_SIZE, INACTIVE_SIZE], rtol=1e-6)
        active = box
    else:
        np.testing.assert_allclose(model.geom_size[cyl, :2], [row.radius, row.half_height], rtol=1e-6)
        np.testing.assert_allclose(model.geom_size[box], [INACTIVE_SIZE] * 3, rtol=1e-6)
        active = cyl
    assert model.body_mass[body] == pytest.approx(row.mass, rel=1e-6)
    np.testing.assert_allclose(model.body_ipos[body], [row.cx, row.cy, row.cz], rtol=1e-6)
    assert model.geom_friction[active, 0] == pytest.approx(row.friction, rel=1e-6)
    # Against a model compiled for this very row.
    ref, rbody, rbox, rcyl = _reference_object(row)
    for mine, theirs in ((box, rbox), (cyl, rcyl)):
        np.testing.assert_allclose(model.geom_size[mine], ref.geom_size[theirs], rtol=1e-6, atol=1e-12)
        assert model.geom_rbound[mine] == pytest.approx(ref.geom_rbound[theirs], rel=1e-6)
        np.testing.assert_allclose(model.geom_aabb[mine], ref.geom_aabb[theirs], rtol=1e-6, atol=1e-12)
    assert model.geom_friction[active, 0] == pytest.approx(ref.geom_friction[rbox if row.kind == "box" else rcyl, 0])


def _check_object_inertia(model: mujoco.MjModel, row: ObjectVariant, world: int) -> None:
    """The physical inertia tensor (principal moments rotated by body_iquat) is the row's.

    MuJoCo's compiler sorts the principal moments of an explicit fullinertia and stores the
    permutation in body_iquat, so body_inertia alone is not about the body axes."""
    body = scene_layout(model, ROBOT.base_body).object_body
    _, expected = inertial(row)
    ref, rbody, _, _ = _reference_object(row)
    np.testing.assert_allclose(_inertia_tensor(ref, rbody), expected, rtol=1e-6, atol=1e-9)
    fields = f"body_inertia {model.body_inertia[body]}, body_iquat {model.body_iquat[body]}"
    np.testing.assert_allclose(_inertia_tensor(model, body), expected, rtol=1e-6, atol=1e-9,
                               err_msg=f"world {world}: object inertia of {row.kind} row {row.index} ({fields})")


def test_pushing_observations():
    env = push_env()
    assert env.num_envs == N and env.num_actions == 3
    assert env.max_episode_length == round(CFG["pushing"]["episode_s"] / env.dt)
    assert env.dt == pytest.approx(env.backend.timestep * SUBSTEPS * CFG["pushing"]["high_level_decimation"])
    obs0 = env.get_observations()
    assert set(obs0.keys()) == {"policy", "privileged"}
    assert obs0["policy"].shape == (N, 71) and obs0["privileged"].shape == (N, 10)
    obs, rewards, dones, extras = env.step(torch.zeros(N, 3))
    assert set(obs.keys()) == {"policy", "privileged"}
    assert obs["policy"].shape == (N, 71) and obs["privileged"].shape == (N, 10)
    assert rewards.shape == (N,) and dones.shape == (N,) and extras["time_outs"].shape == (N,)
    assert torch.isfinite(obs["policy"]).all() and torch.isfinite(rewards).all()


def test_pushing_reset_places_each_world_per_its_row():
    env = push_env()
    assert env.row.tolist() == list(range(N))
    for i, row in enumerate(ROWS):
        _check_episode_start(env, i, row)
    # Task observations at reset: robot -> object and object -> goal in the base frame.
    policy = env.get_observations()["policy"].double()
    robot_xy = torch.tensor([[r.robot_x, r.robot_y] for r in ROWS], dtype=torch.float64)
    robot_yaw = torch.tensor([r.robot_yaw for r in ROWS], dtype=torch.float64)
    goal_xy = torch.tensor([[r.goal_x, r.goal_y] for r in ROWS], dtype=torch.float64)
    torch.testing.assert_close(policy[:, 10:12], rotate_planar(-robot_xy, -robot_yaw), atol=1e-5, rtol=0.0)
    torch.testing.assert_close(policy[:, 12:14], rotate_planar(goal_xy, -robot_yaw), atol=1e-5, rtol=0.0)
    torch.testing.assert_close(policy[:, 14], goal_xy.norm(dim=-1), atol=1e-5, rtol=0.0)
    # Privileged context: mass, friction, half extents, CoM offset, family one-hot.
    expected = torch.tensor([
        [r.mass, r.friction, *((r.hx, r.hy, r.hz) if r.kind == "box" else (r.radius, r.radius, r.half_height)),
         r.cx, r.cy, r.cz, float(r.kind == "box"), float(r.kind == "cylinder")] for r in ROWS
    ])
    torch.testing.assert_close(env.get_observations()["privileged"], expected)


def test_pushing_world_models_hold_their_rows_object():
    env = push_env()
    for i, row in enumerate(ROWS):
        _check_object_fields(env.backend.models[i], row)


def test_pushing_world_models_hold_their_rows_inertia():
    fixed = push_env()
    shuffled = push_env(fixed_rows=False, seed=3)
    for env in (fixed, shuffled):
        for i, r in enumerate(env.row.tolist()):
            _check_object_inertia(env.backend.models[i], ROWS[r], i)


def test_pushing_objects_rest_on_their_colliders():
    """Physics sees the per-world objects: each rests on its own box or cylinder."""
    env = push_env()
    for _ in range(25):  # 0.5 s, robots hold their default pose
        env.backend.step()
    q = env.backend.layout.object_qpos
    obj = env.backend.qpos[:, q : q + 7]
    for i, row in enumerate(ROWS):
        assert float(obj[i, 2]) == pytest.approx(_rest_height(row), abs=5e-3), f"world {i} ({row.kind})"
        assert obj[i, :2].norm() < 0.01
        assert float(body_z_cos(obj[i, 3:7])) == pytest.approx(1.0, abs=1e-3)


def test_pushing_random_rows_follow_the_pool():
    """Random rows (training): a box-compiled world can get a cylinder row and vice versa."""
    env = push_env(fixed_rows=False, seed=3)
    rows = env.row.tolist()
    assert all(0 <= r < len(ROWS) for r in rows)
    assert any(ROWS[r].kind != ROWS[i].kind for i, r in enumerate(rows))  # families switched somewhere
    for i, r in enumerate(rows):
        _check_episode_start(env, i, ROWS[r])
        _check_object_fields(env.backend.models[i], ROWS[r])


def test_pushing_fixed_rows_needs_one_row_per_world():
    with pytest.raises(ValueError, match="one row per world"):
        push_env(n=N - 1)


def test_pushing_time_out_resets_world_to_its_row():
    env = push_env()
    m = env.max_episode_length
    env.episode_length_buf[:3] = m - 1
    actions = torch.tensor([0.5, 0.0, 0.0]).expand(N, 3)
    _, rewards, dones, extras = env.step(actions)
    assert torch.isfinite(rewards).all()
    assert extras["time_outs"][:3].all()
    assert dones[:3].all()
    assert env.episode_length_buf[:3].tolist() == [0, 0, 0]
    assert env.row.tolist() == list(range(N))  # fixed rows: world i -> row i again
    for i in range(3):
        _check_episode_start(env, i, ROWS[i])
        _check_object_fields(env.backend.models[i], ROWS[i])
    assert (env.get_observations()["policy"][:3, 7:10] == 0).all()  # previous action cleared
    final = extras["final"]
    assert final["done"][:3].all() and final["row"][:3].tolist() == [0, 1, 2]


def test_pushing_terminations():
    env = push_env()
    layout = env.backend.layout
    q = layout.object_qpos
    dtype = env.backend.qpos.dtype
    env.backend.qpos[1, 3:7] = torch.tensor([0.0, 1.0, 0.0, 0.0], dtype=dtype)  # robot upside down
    env.backend.qpos[2, q + 3 : q + 7] = torch.tensor(  # object on its side
        [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0], dtype=dtype)
    env.backend.qpos[2, q + 2] += 0.3
    env.backend.qpos[5, q : q + 2] = torch.tensor([10.0, 0.0], dtype=dtype)  # far beyond max_goal_distance
    _, rewards, dones, extras = env.step(torch.zeros(N, 3))
    assert torch.isfinite(rewards).all()
    assert not extras["time_outs"].any()
    assert dones[[1, 2, 5]].all()
    assert extras["final"]["fallen"][1]
    for i in (1, 2, 5):
        _check_episode_start(env, i, ROWS[i])
    # The termination penalty lands on the terminated worlds only, once.
    penalty = env.cfg["reward_weights"]["termination"]
    running = [i for i in range(N) if i not in (1, 2, 5)]
    assert rewards[[1, 2, 5]].max() < penalty + 10.0 < rewards[running].min()
    assert env.episode_sums["termination"][running].eq(0).all()


def test_pushing_rewards_finite_under_random_actions():
    env = push_env()
    gen = torch.Generator().manual_seed(0)
    for _ in range(10):
        obs, rewards, dones, _ = env.step(2.0 * torch.rand(N, 3, generator=gen) - 1.0)
        assert torch.isfinite(rewards).all()
        assert torch.isfinite(obs["policy"]).all() and torch.isfinite(obs["privileged"]).all()
    commands = env.io.command
    assert (commands >= env.io.command_low).all() and (commands <= env.io.command_high).all()


def test_pushing_same_seed_is_bit_identical_across_thread_counts():
    def rollout(threads: int) -> tuple[torch.Tensor, torch.Tensor]:
        env = push_env(threads=threads)
        obs, rewards = [], []
        for k in range(10):
            o, r, _, _ = env.step(_fixed_actions(k, dim=3))
            obs.append(o["policy"].clone())
            rewards.append(r.clone())
        return torch.stack(obs), torch.stack(rewards)

    obs_a, rew_a = rollout(2)
    obs_b, rew_b = rollout(1)
    assert torch.equal(obs_a, obs_b) and torch.equal(rew_a, rew_b)


def test_pushing_without_reward_config_pays_nothing_and_steps_the_same():
    """Evaluation jobs get no reward settings (rule_params.evaluation_params): the rollout,
    and so every record, must not depend on them."""
    unscored_cfg = {k: v for k, v in CFG["pushing"].items() if k not in ("reward_weights", "reward_constants")}
    scored, unscored = push_env(), push_env(pushing_cfg=unscored_cfg)
    for k in range(10):
        actions = _fixed_actions(k, dim=3)
        obs_a, rew_a, done_a, extras_a = scored.step(actions)
        obs_b, rew_b, done_b, extras_b = unscored.step(actions)
        assert rew_a.abs().sum() > 0 and rew_b.eq(0).all()
        assert torch.equal(obs_a["policy"], obs_b["policy"]) and torch.equal(done_a, done_b)
        for key, value in extras_a["final"].items():
            assert torch.equal(value, extras_b["final"][key]), key
