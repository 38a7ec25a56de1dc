"""Table I observation and Table II reward terms of the pushing policy at hand-built states.

Every expected value here is worked out by hand from the paper's definitions (Table I/II)
and the project's DESIGN ("The paper's definitions"); geometry is float64 so gate and
tolerance boundaries can be hit exactly.
"""

from __future__ import annotations

import math

import pytest
import torch

from quadpush.config import load_config
from quadpush.envs import pushing_terms as terms
from quadpush.envs.pushing_terms import TASK_OBS_DIM, TaskGeometry
from quadpush.envs.robot_state import RobotState
from snakemake_helpers import REPO

F64 = torch.float64


def t(*values) -> torch.Tensor:
    return torch.tensor(values, dtype=F64)


def geometry(robot=(-0.5, 0.0), robot_yaw=0.0, obj=(0.0, 0.0), obj_yaw=0.0, vel=(0.0, 0.0),
             goal=(1.0, 0.0), goal_yaw=0.0) -> TaskGeometry:
    """One world; defaults: object at the origin, goal 1 m along +x, robot 0.5 m behind."""
    return TaskGeometry(
        robot_xy=t(*robot)[None], robot_yaw=t(robot_yaw), object_xy=t(*obj)[None], object_yaw=t(obj_yaw),
        object_vel=t(*vel)[None], goal_xy=t(*goal)[None], goal_yaw=t(goal_yaw),
    )


def stack(geos: list[TaskGeometry]) -> TaskGeometry:
    return TaskGeometry(**{k: torch.cat([getattr(g, k) for g in geos]) for k in TaskGeometry.__dataclass_fields__})


def robot_state(n=1, lin_vel=(0.0, 0.0, 0.0), ang_vel=(0.0, 0.0, 0.0), gravity=(0.0, 0.0, -1.0)) -> RobotState:
    return RobotState(
        base_pos=torch.zeros(n, 3, dtype=F64), base_quat=t(1.0, 0.0, 0.0, 0.0).expand(n, 4),
        lin_vel_b=t(*lin_vel).expand(n, 3), ang_vel_b=t(*ang_vel).expand(n, 3),
        projected_gravity=t(*gravity).expand(n, 3),
        joint_pos=torch.zeros(n, 12, dtype=F64), joint_vel=torch.zeros(n, 12, dtype=F64),
    )


def values(x: torch.Tensor) -> list[float]:
    return [float(v) for v in x]


# -- geometry ------------------------------------------------------------------------
def test_geometry_symbols():
    geo = geometry(robot=(-3.0, 4.0), obj=(0.0, 0.0), goal=(0.0, 2.0))
    assert float(geo.d_rb[0]) == pytest.approx(5.0)
    assert float(geo.d_bg[0]) == pytest.approx(2.0)
    assert values(geo.u_rb[0]) == pytest.approx([-0.6, 0.8])
    assert values(geo.u_bg[0]) == pytest.approx([0.0, 1.0])


@pytest.mark.parametrize(
    ("goal_deg", "object_deg", "expected_deg"),
    [(179.0, -179.0, -2.0), (-179.0, 179.0, 2.0), (10.0, -20.0, 30.0), (0.0, 0.0, 0.0), (90.0, -90.0, -180.0)],
)
def test_yaw_error_wraps(goal_deg, object_deg, expected_deg):
    geo = geometry(obj_yaw=math.radians(object_deg), goal_yaw=math.radians(goal_deg))
    assert float(geo.yaw_error[0]) == pytest.approx(math.radians(expected_deg), abs=1e-9)


# -- Table I -------------------------------------------------------------------------
def test_task_observation_dimension_and_state_slots():
    geo = stack([geometry(), geometry(robot=(0.3, -0.2), vel=(0.1, 0.2))])
    state = robot_state(2, lin_vel=(0.1, 0.2, 0.3), ang_vel=(0.4, 0.5, 0.6), gravity=(0.7, 0.8, 0.9))
    prev = t(1.0, 2.0, 3.0).expand(2, 3)
    obs = terms.task_observation(state, geo, prev)
    assert TASK_OBS_DIM == 23
    assert obs.shape == (2, 23)
    assert values(obs[0, 0:3]) == pytest.approx([0.1, 0.2, 0.3])  # base linear velocity
    assert values(obs[0, 3:4]) == pytest.approx([0.6])  # yaw rate only
    assert values(obs[0, 4:7]) == pytest.approx([0.7, 0.8, 0.9])  # projected gravity
    assert values(obs[0, 7:10]) == pytest.approx([1.0, 2.0, 3.0])  # previous action


def test_task_observation_unrotated_robot():
    """Robot yaw 0: the base frame is the world frame."""
    geo = geometry(robot=(-0.5, 0.0), obj=(0.0, 0.0), obj_yaw=math.radians(30.0), vel=(0.2, 0.1),
                   goal=(1.0, 0.0), goal_yaw=math.radians(-45.0))
    obs = terms.task_observation(robot_state(), geo, torch.zeros(1, 3, dtype=F64))[0]
    assert values(obs[10:12]) == pytest.approx([0.5, 0.0])  # robot -> object
    assert values(obs[12:14]) == pytest.approx([1.0, 0.0])  # object -> goal
    assert float(obs[14]) == pytest.approx(1.0)  # d_bg
    assert values(obs[15:17]) == pytest.approx([math.cos(math.radians(30)), math.sin(math.radians(30))])
    assert values(obs[17:19]) == pytest.approx([math.cos(math.radians(-45)), math.sin(math.radians(-45))])
    assert values(obs[19:21]) == pytest.approx([0.2, 0.1])  # object velocity
    assert float(obs[21]) == pytest.approx(0.2)  # v_parallel: along u_bg = +x
    assert float(obs[22]) == pytest.approx(0.1)  # v_perp: to the left of u_bg


def test_task_observation_robot_rotated_90_degrees():
    """Robot at (1, 2) facing +y; the object 1 m straight ahead of it, the goal 1 m to the
    object's world -x, i.e. to the robot's left."""
    geo = geometry(robot=(1.0, 2.0), robot_yaw=math.pi / 2, obj=(1.0, 3.0), obj_yaw=math.radians(120.0),
                   vel=(0.0, 0.5), goal=(0.0, 3.0), goal_yaw=0.0)
    obs = terms.task_observation(robot_state(), geo, torch.zeros(1, 3, dtype=F64))[0]
    assert values(obs[10:12]) == pytest.approx([1.0, 0.0], abs=1e-12)  # object straight ahead: (+d, 0)
    assert values(obs[12:14]) == pytest.approx([0.0, 1.0], abs=1e-12)  # goal direction: robot's left
    assert float(obs[14]) == pytest.approx(1.0)
    # Pushable heading: object yaw 120 deg seen from a base at 90 deg is 30 deg.
    assert values(obs[15:17]) == pytest.approx([math.cos(math.radians(30)), math.sin(math.radians(30))])
    # Goal heading: goal yaw 0 seen from 90 deg is -90 deg.
    assert values(obs[17:19]) == pytest.approx([0.0, -1.0], abs=1e-12)
    # World +y velocity is straight ahead of the robot.
    assert values(obs[19:21]) == pytest.approx([0.5, 0.0], abs=1e-12)
    # u_bg = world -x; moving along world +y is perpendicular to it, clockwise (right of u_bg).
    assert float(obs[21]) == pytest.approx(0.0, abs=1e-12)
    assert float(obs[22]) == pytest.approx(-0.5)


@pytest.mark.parametrize(
    ("vel", "v_par", "v_perp"),
    [((0.3, 0.0), 0.3, 0.0), ((-0.3, 0.0), -0.3, 0.0), ((0.0, 0.4), 0.0, 0.4), ((0.0, -0.4), 0.0, -0.4),
     ((0.3, 0.4), 0.3, 0.4)],
)
def test_speed_toward_goal_and_tangential_speed_signs(vel, v_par, v_perp):
    """u_bg = +x: v_parallel > 0 toward the goal, v_perp = (u_bg x v_b)_z, > 0 counter-clockwise."""
    obs = terms.task_observation(robot_state(), geometry(vel=vel), torch.zeros(1, 3, dtype=F64))[0]
    assert float(obs[21]) == pytest.approx(v_par, abs=1e-12)
    assert float(obs[22]) == pytest.approx(v_perp, abs=1e-12)


def test_task_observation_invariant_to_where_the_task_happens():
    """Rotating and translating the whole scene changes none of the task features."""
    base = geometry(robot=(-0.4, 0.3), robot_yaw=0.2, obj=(0.1, -0.1), obj_yaw=0.7, vel=(0.3, -0.2),
                    goal=(1.5, 0.8), goal_yaw=-1.1)
    a, shift = 2.3, t(5.0, -7.0)
    c, s = math.cos(a), math.sin(a)
    rot = t([c, -s], [s, c])

    def move(p: torch.Tensor) -> torch.Tensor:
        return p @ rot.T + shift

    moved = TaskGeometry(
        robot_xy=move(base.robot_xy), robot_yaw=base.robot_yaw + a, object_xy=move(base.object_xy),
        object_yaw=base.object_yaw + a, object_vel=base.object_vel @ rot.T, goal_xy=move(base.goal_xy),
        goal_yaw=base.goal_yaw + a,
    )
    prev = t(0.1, 0.2, 0.3)[None]
    before = terms.task_observation(robot_state(), base, prev)
    after = terms.task_observation(robot_state(), moved, prev)
    torch.testing.assert_close(after, before, atol=1e-9, rtol=0.0)


# -- Table II: core objective --------------------------------------------------------
def test_intrinsic_is_one_within_contact_and_exp_minus_one_a_sigma_beyond():
    sigma, r_c = 0.3, 0.5
    geos = stack([geometry(robot=(-d, 0.0)) for d in (0.0, 0.2, 0.5, 0.5 + sigma, 0.5 + 2 * sigma)])
    r = terms.intrinsic(geos, torch.full((5,), r_c, dtype=F64), sigma)
    assert values(r) == pytest.approx([1.0, 1.0, 1.0, math.exp(-1.0), math.exp(-4.0)])


def test_intrinsic_uses_each_worlds_contact_distance():
    geos = stack([geometry(robot=(-0.8, 0.0)), geometry(robot=(-0.8, 0.0))])
    r = terms.intrinsic(geos, t(0.8, 0.5), 0.3)
    assert values(r) == pytest.approx([1.0, math.exp(-1.0)])


def test_extrinsic_is_minus_log_distance_plus_offset_and_highest_at_goal():
    distances = [0.0, 0.1, 0.5, 1.0, 3.0]
    r = terms.extrinsic(stack([geometry(goal=(d, 0.0)) for d in distances]))
    assert values(r) == pytest.approx([-math.log(d + 0.05) for d in distances])
    assert torch.all(r[:-1] > r[1:])  # strictly decreasing with the distance to the goal


def test_extrinsic_read_over_poses_counts_the_yaw_error_as_yaw_length_metres_per_radian():
    geo = stack([geometry(goal=(0.3, 0.0), goal_yaw=0.4), geometry(goal=(0.0, 0.0), goal_yaw=-0.2)])
    assert values(terms.extrinsic(geo, 1.5)) == pytest.approx(
        [-math.log(math.hypot(0.3, 1.5 * 0.4) + 0.05), -math.log(1.5 * 0.2 + 0.05)])
    # at yaw_length 0, the default, the yaw error is ignored: the positions' term exactly
    for at_zero in (terms.extrinsic(geo, 0.0), terms.extrinsic(geo)):
        assert values(at_zero) == pytest.approx([-math.log(0.35), -math.log(0.05)])


# -- Table II: approach and progress -------------------------------------------------
def test_behind_box():
    """Goal along +x of the object: 'behind' is -x of it."""
    d_e = 1.0
    cases = {
        "behind": ((-0.5, 0.0), 1.0),
        "beside_left": ((0.0, 0.5), 0.0),
        "beside_right": ((0.0, -0.5), 0.0),
        "in_front": ((0.5, 0.0), 0.0),
        "diagonal_behind": ((-0.4, 0.4), 0.5),  # cos(135 deg)^2
        "diagonal_front": ((0.4, 0.4), 0.0),
        "behind_at_d_e": ((-1.0, 0.0), 0.0),  # gate is strict: d_rb < d_e
        "behind_just_inside": ((-0.999, 0.0), 1.0),
        "behind_far": ((-3.0, 0.0), 0.0),
    }
    geos = stack([geometry(robot=xy) for xy, _ in cases.values()])
    assert float(geos.d_rb[6]) == d_e  # the boundary case is exact
    r = terms.behind_box(geos, d_e)
    assert dict(zip(cases, values(r))) == pytest.approx({k: v for k, (_, v) in cases.items()})


def test_behind_box_follows_the_goal_direction():
    """Goal along +y: behind is -y, and the robot at -x is beside."""
    geos = stack([geometry(robot=(0.0, -0.5), goal=(0.0, 2.0)), geometry(robot=(-0.5, 0.0), goal=(0.0, 2.0))])
    assert values(terms.behind_box(geos, 1.0)) == pytest.approx([1.0, 0.0], abs=1e-12)


def test_toward_goal_velocity_clipped_to_zero_one_and_gated():
    d_e = 1.0
    cases = [
        (dict(vel=(0.5, 0.0)), 0.5),
        (dict(vel=(2.0, 0.0)), 1.0),  # clipped at 1
        (dict(vel=(-0.5, 0.0)), 0.0),  # away from the goal: clipped at 0
        (dict(vel=(0.0, 0.7)), 0.0),  # perpendicular
        (dict(vel=(0.3, 0.4)), 0.3),  # only the component along u_bg
        (dict(vel=(0.5, 0.0), robot=(-1.0, 0.0)), 0.0),  # d_rb = d_e: gated off
        (dict(vel=(0.5, 0.0), robot=(-2.0, 0.0)), 0.0),
    ]
    r = terms.toward_goal_velocity(stack([geometry(**kw) for kw, _ in cases]), d_e)
    assert values(r) == pytest.approx([v for _, v in cases])


def test_progress_clipped_to_delta_and_gated():
    d_e, delta = 1.0, 0.05
    geo = geometry(goal=(1.0, 0.0))  # d_bg = 1
    prev = t(1.02, 1.3, 0.7, 1.0, 0.97)
    r = terms.progress(prev, stack([geo] * 5), d_e, delta)
    assert values(r) == pytest.approx([0.02, delta, -delta, 0.0, -0.03])
    far = stack([geometry(goal=(1.0, 0.0), robot=(-1.0, 0.0)), geometry(goal=(1.0, 0.0), robot=(-1.5, 0.0))])
    assert values(terms.progress(t(1.02, 1.3), far, d_e, delta)) == pytest.approx([0.0, 0.0])


# -- Table II: near-goal precision ---------------------------------------------------
@pytest.mark.parametrize("term", ["pose_precision", "micro_precision"])
def test_position_precision_kernels(term):
    sigma, gate = 0.3, 0.6
    distances = [0.0, sigma, 0.59, gate, 1.0]
    geos = stack([geometry(goal=(d, 0.0)) for d in distances])
    assert float(geos.d_bg[3]) == gate
    r = getattr(terms, term)(geos, sigma, gate)
    assert values(r) == pytest.approx([1.0, math.exp(-1.0), math.exp(-(0.59 / sigma) ** 2), 0.0, 0.0])


def test_yaw_precision_kernel_and_position_gate():
    sigma, d_psi = 0.35, 0.4
    cases = [
        (dict(goal=(0.0, 0.0)), 1.0),  # at the goal, aligned
        (dict(goal=(0.3, 0.0)), 1.0),  # yaw only: position inside the gate does not matter
        (dict(goal=(0.3, 0.0), goal_yaw=sigma), math.exp(-1.0)),
        (dict(goal=(0.3, 0.0), goal_yaw=-2 * sigma), math.exp(-4.0)),
        (dict(goal=(0.3, 0.0), goal_yaw=math.radians(179), obj_yaw=math.radians(-179)),
         math.exp(-(math.radians(2) / sigma) ** 2)),  # wrapped error, not 358 deg
        (dict(goal=(d_psi, 0.0)), 0.0),  # gate is strict: d_bg < d_psi
        (dict(goal=(1.0, 0.0)), 0.0),
    ]
    geos = stack([geometry(**kw) for kw, _ in cases])
    assert float(geos.d_bg[5]) == d_psi
    r = terms.yaw_precision(geos, sigma, d_psi)
    assert values(r) == pytest.approx([v for _, v in cases])


def test_settle():
    sigma_v, d_s = 0.1, 0.25
    cases = [
        (dict(goal=(0.1, 0.0)), 1.0),  # at rest near the goal
        (dict(goal=(0.1, 0.0), vel=(0.06, 0.08)), math.exp(-1.0)),  # |v| = sigma_v (not squared)
        (dict(goal=(0.1, 0.0), vel=(0.0, -0.3)), math.exp(-3.0)),
        (dict(goal=(d_s, 0.0)), 0.0),  # gate is strict
        (dict(goal=(1.0, 0.0)), 0.0),
    ]
    geos = stack([geometry(**kw) for kw, _ in cases])
    assert float(geos.d_bg[3]) == d_s
    assert values(terms.settle(geos, sigma_v, d_s)) == pytest.approx([v for _, v in cases])


def test_tangent_penalty():
    d_t = 0.5
    cases = [
        (dict(goal=(0.3, 0.0), vel=(0.4, 0.0)), 0.0),  # along u_bg
        (dict(goal=(0.3, 0.0), vel=(-0.4, 0.0)), 0.0),  # against u_bg: still no tangential part
        (dict(goal=(0.3, 0.0), vel=(0.0, 0.4)), -0.16),  # perpendicular: -|v|^2
        (dict(goal=(0.3, 0.0), vel=(0.0, -0.4)), -0.16),
        (dict(goal=(0.3, 0.0), vel=(0.3, 0.4)), -0.16),  # only the perpendicular part
        (dict(goal=(0.0, 0.3), vel=(0.4, 0.0)), -0.16),  # goal along +y: x motion is tangential
        (dict(goal=(0.0, 0.3), vel=(0.0, 0.4)), 0.0),
        (dict(goal=(0.2, 0.2), vel=(0.3, -0.3)), -0.18),  # diagonal goal, perpendicular motion
        (dict(goal=(d_t, 0.0), vel=(0.0, 0.4)), 0.0),  # gate is strict
        (dict(goal=(2.0, 0.0), vel=(0.0, 0.4)), 0.0),
    ]
    geos = stack([geometry(**kw) for kw, _ in cases])
    assert float(geos.d_bg[8]) == d_t
    r = terms.tangent_penalty(geos, d_t)
    assert values(r) == pytest.approx([v for _, v in cases], abs=1e-12)


def test_success_dwell_counts_k_steps():
    k = 10
    dwell = torch.tensor([0, 1, k - 1, k, k + 1, 100])
    assert values(terms.success_dwell(dwell, k)) == [0.0, 0.0, 0.0, 1.0, 1.0, 1.0]


# -- Table II: stability -------------------------------------------------------------
def test_upright_dense():
    up = t(1.0, 0.8, 0.3, 0.0, -0.5, -1.0)
    assert values(terms.upright_dense(up)) == pytest.approx([1.0, 0.8, 0.3, 0.0, 0.0, 0.0])


def test_upright_threshold():
    tau = 0.8
    up = t(1.0, 0.9, tau, 0.5, 0.0, -1.0)
    assert values(terms.upright_threshold(up, tau)) == pytest.approx([0.0, 0.0, 0.0, -0.3, -0.8, -1.8])


# -- success criteria ----------------------------------------------------------------
def test_within_thresholds_are_strict():
    pos_tol = 0.15
    geos = stack([
        geometry(goal=(0.0, 0.0)),
        geometry(goal=(0.149, 0.0)),
        geometry(goal=(0.0, -pos_tol)),  # exactly at the position tolerance
        geometry(goal=(0.2, 0.0)),
    ])
    assert float(geos.d_bg[2]) == pos_tol
    assert terms.within(geos, pos_tol, 0.1).tolist() == [True, True, False, False]


def test_within_yaw_threshold_is_strict_and_wrapped():
    geo = stack([
        geometry(goal=(0.05, 0.0), goal_yaw=0.2),
        geometry(goal=(0.05, 0.0), goal_yaw=-0.2),
        geometry(goal=(0.05, 0.0), goal_yaw=math.radians(179), obj_yaw=math.radians(-179)),  # 2 deg apart
    ])
    at = float(geo.yaw_error.abs()[0])
    assert terms.within(geo, 0.15, at).tolist() == [False, False, True]  # |e| == tol is outside
    assert terms.within(geo, 0.15, at + 1e-9).tolist() == [True, True, True]
    assert terms.within(geo, 0.15, math.radians(1.0)).tolist() == [False, False, False]


def test_paper_criteria():
    assert terms.PAPER_CRITERIA == {"C1": (0.15, 15.0), "C2": (0.10, 10.0)}
    c1 = terms.PAPER_CRITERIA["C1"]
    geo = stack([geometry(goal=(0.12, 0.0), goal_yaw=math.radians(12.0)),
                 geometry(goal=(0.08, 0.0), goal_yaw=math.radians(8.0))])
    assert terms.within(geo, c1[0], math.radians(c1[1])).tolist() == [True, True]
    c2 = terms.PAPER_CRITERIA["C2"]
    assert terms.within(geo, c2[0], math.radians(c2[1])).tolist() == [False, True]


# -- config against Table II ---------------------------------------------------------
def test_config_reward_weights_are_table_two():
    cfg = load_config(REPO / "config.yaml")["pushing"]
    assert cfg["reward_weights"] == pytest.approx({
        "intrinsic": 0.15, "extrinsic": 6.0, "behind_box": 1.0, "toward_goal_velocity": 2.0, "progress": 8.0,
        "pose_precision": 3.0, "yaw_precision": 2.5, "settle": 2.0, "tangent_penalty": 1.0,
        "success_dwell": 20.0, "micro_precision": 12.0, "upright_dense": 0.05, "upright_threshold": 2.0,
        "termination": -100.0,  # ours, not Table II's: see config.yaml and docs/modelling.md
    })
    # c_t counts steps inside the C1 tolerance (DESIGN).
    rc = cfg["reward_constants"]
    assert (rc["dwell_pos"], rc["dwell_yaw_deg"]) == terms.PAPER_CRITERIA["C1"]


def test_terms_work_in_float32_batches():
    """The environment calls the terms on float32 tensors of many worlds."""
    n = 64
    gen = torch.Generator().manual_seed(0)
    geo = TaskGeometry(
        robot_xy=torch.randn(n, 2, generator=gen), robot_yaw=torch.randn(n, generator=gen),
        object_xy=torch.randn(n, 2, generator=gen), object_yaw=torch.randn(n, generator=gen),
        object_vel=torch.randn(n, 2, generator=gen), goal_xy=torch.randn(n, 2, generator=gen),
        goal_yaw=torch.randn(n, generator=gen),
    )
    state = RobotState(**{k: v.float() for k, v in vars(robot_state(n)).items()})
    obs = terms.task_observation(state, geo, torch.zeros(n, 3))
    assert obs.shape == (n, TASK_OBS_DIM) and obs.dtype == torch.float32
    assert torch.isfinite(obs).all()
    for r in (terms.behind_box(geo, 1.0), terms.tangent_penalty(geo, 0.5), terms.yaw_precision(geo, 0.35, 0.4),
              terms.intrinsic(geo, torch.full((n,), 0.5), 0.3), terms.extrinsic(geo)):
        assert r.shape == (n,) and torch.isfinite(r).all()
