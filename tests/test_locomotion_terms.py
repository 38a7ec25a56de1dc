"""Walker observation and reward terms, robot state read from qpos/qvel, rotation helpers.

Frame conventions are checked against MuJoCo itself (mju_quat2Mat, mj_objectVelocity on
a compiled Go1 scene), not against re-derivations of the same formulas.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch

from quadpush.envs import locomotion_terms as terms
from quadpush.envs.locomotion_terms import WALKER_OBS_DIM
from quadpush.envs.robot_state import RobotState, read_robot_state
from quadpush.envs.rotations import body_z_cos, quat_rotate_inverse, rotate_planar, wrap_angle, yaw_of, yaw_quat
from quadpush.robots.registry import get_robot
from quadpush.scene import build_scene

F64 = torch.float64


def state(n=1, base_pos=(0.0, 0.0, 0.3), quat=(1.0, 0.0, 0.0, 0.0), lin_vel=(0.0, 0.0, 0.0),
          ang_vel=(0.0, 0.0, 0.0), gravity=(0.0, 0.0, -1.0), joint_pos=None, joint_vel=None) -> RobotState:
    def rows(v, width):
        return torch.as_tensor(v, dtype=F64).expand(n, width).clone()

    return RobotState(
        base_pos=rows(base_pos, 3), base_quat=rows(quat, 4), lin_vel_b=rows(lin_vel, 3), ang_vel_b=rows(ang_vel, 3),
        projected_gravity=rows(gravity, 3),
        joint_pos=rows(torch.zeros(12) if joint_pos is None else joint_pos, 12),
        joint_vel=rows(torch.zeros(12) if joint_vel is None else joint_vel, 12),
    )


def axis_angle_quat(axis, angle) -> tuple[float, ...]:
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return (math.cos(angle / 2), *(math.sin(angle / 2) * axis))


def mat(quat) -> np.ndarray:
    res = np.zeros(9)
    mujoco.mju_quat2Mat(res, np.asarray(quat, dtype=float))
    return res.reshape(3, 3)


# -- observation ---------------------------------------------------------------------
def test_walker_observation_is_48_dim_in_documented_order():
    default = torch.linspace(-1.0, 1.0, 12, dtype=F64)
    joint_pos = default + 0.01 * torch.arange(12, dtype=F64)
    joint_vel = 100.0 + torch.arange(12, dtype=F64)
    s = state(2, lin_vel=(1.0, 2.0, 3.0), ang_vel=(4.0, 5.0, 6.0), gravity=(7.0, 8.0, 9.0),
              joint_pos=joint_pos, joint_vel=joint_vel)
    command = torch.tensor([10.0, 11.0, 12.0], dtype=F64).expand(2, 3)
    last_action = (200.0 + torch.arange(12, dtype=F64)).expand(2, 12)
    obs = terms.walker_observation(s, command, last_action, default)
    assert WALKER_OBS_DIM == 48
    assert obs.shape == (2, 48)
    torch.testing.assert_close(obs[:, 0:3], s.lin_vel_b)
    torch.testing.assert_close(obs[:, 3:6], s.ang_vel_b)
    torch.testing.assert_close(obs[:, 6:9], s.projected_gravity)
    torch.testing.assert_close(obs[:, 9:12], command)
    torch.testing.assert_close(obs[:, 12:24], (0.01 * torch.arange(12, dtype=F64)).expand(2, 12))  # offsets
    torch.testing.assert_close(obs[:, 24:36], joint_vel.expand(2, 12))
    torch.testing.assert_close(obs[:, 36:48], last_action)


# -- rewards -------------------------------------------------------------------------
def test_track_lin_vel():
    sigma = 0.25
    command = torch.tensor([[0.5, -0.2, 0.7]], dtype=F64)
    perfect = state(lin_vel=(0.5, -0.2, 0.9))  # z velocity is not tracked
    assert float(terms.track_lin_vel(perfect, command, sigma)[0]) == pytest.approx(1.0)
    off = state(lin_vel=(0.2, 0.2, 0.0))  # error (0.3, -0.4): |e|^2 = 0.25
    assert float(terms.track_lin_vel(off, command, sigma)[0]) == pytest.approx(math.exp(-0.25 / sigma))


def test_track_ang_vel():
    sigma = 0.25
    command = torch.tensor([[0.5, -0.2, 0.7]], dtype=F64)
    perfect = state(ang_vel=(3.0, -2.0, 0.7))  # roll and pitch rates are not tracked
    assert float(terms.track_ang_vel(perfect, command, sigma)[0]) == pytest.approx(1.0)
    off = state(ang_vel=(0.0, 0.0, 0.2))
    assert float(terms.track_ang_vel(off, command, sigma)[0]) == pytest.approx(math.exp(-0.25 / sigma))


def test_base_motion_penalties():
    s = state(lin_vel=(1.0, 2.0, 0.5), ang_vel=(0.3, 0.4, 9.0), gravity=(0.6, 0.0, -0.8))
    assert float(terms.lin_vel_z(s)[0]) == pytest.approx(0.25)
    assert float(terms.ang_vel_xy(s)[0]) == pytest.approx(0.25)
    assert float(terms.orientation(s)[0]) == pytest.approx(0.36)
    assert float(terms.orientation(state())[0]) == 0.0


def test_pd_torque_and_clipping():
    kp, kd = 50.0, 1.0
    effort = torch.tensor([23.7, 23.7, 35.55] * 4, dtype=F64)
    joint_pos = torch.zeros(12, dtype=F64)
    joint_vel = torch.zeros(12, dtype=F64)
    joint_vel[2] = 2.0
    s = state(joint_pos=joint_pos, joint_vel=joint_vel)
    target = torch.zeros(1, 12, dtype=F64)
    target[0, 0] = 0.1  # 5 N m: unclipped
    target[0, 1] = 1.0  # 50 N m: clipped to 23.7
    target[0, 3] = -1.0  # -50 N m: clipped to -23.7
    target[0, 5] = 0.5  # 25 N m on a calf: unclipped under 35.55
    # joint 2: 0 - kd * 2 = -2 N m
    tau = terms.pd_torque(target, s, kp, kd, effort)[0]
    expected = torch.zeros(12, dtype=F64)
    expected[[0, 1, 2, 3, 5]] = torch.tensor([5.0, 23.7, -2.0, -23.7, 25.0], dtype=F64)
    torch.testing.assert_close(tau, expected)
    huge = terms.pd_torque(torch.full((1, 12), 100.0, dtype=F64), s, kp, kd, effort)[0]
    torch.testing.assert_close(huge, effort)
    torch.testing.assert_close(terms.pd_torque(-torch.full((1, 12), 100.0, dtype=F64), s, kp, kd, effort)[0], -effort)


def test_torques_joint_acc_action_rate():
    effort = torch.full((12,), 20.0, dtype=F64)
    tau = torch.zeros(1, 12, dtype=F64)
    tau[0, :2] = torch.tensor([10.0, -20.0], dtype=F64)
    assert float(terms.torques(tau, effort)[0]) == pytest.approx(0.25 + 1.0)
    vel, last = torch.zeros(1, 12, dtype=F64), torch.zeros(1, 12, dtype=F64)
    vel[0, 4] = 0.1
    assert float(terms.joint_acc(vel, last, 0.02)[0]) == pytest.approx(25.0)
    a, b = torch.zeros(1, 12, dtype=F64), torch.zeros(1, 12, dtype=F64)
    a[0, :2] = torch.tensor([0.3, 0.4], dtype=F64)
    assert float(terms.action_rate(a, b)[0]) == pytest.approx(0.25)


def test_feet_air_time():
    air = torch.tensor([[0.5, 0.2, 0.4, 0.1]], dtype=F64)
    first = torch.tensor([[True, True, False, False]])
    target = 0.3
    moving = torch.tensor([[0.5, 0.0, 0.0]], dtype=F64)
    # Only feet touching down now count: (0.5 - 0.3) + (0.2 - 0.3).
    assert float(terms.feet_air_time(air, first, moving, target)[0]) == pytest.approx(0.1)
    still = torch.zeros(1, 3, dtype=F64)
    assert float(terms.feet_air_time(air, first, still, target)[0]) == 0.0
    turning_only = torch.tensor([[0.0, 0.0, 1.0]], dtype=F64)  # no planar command: no gait reward
    assert float(terms.feet_air_time(air, first, turning_only, target)[0]) == 0.0
    none_down = torch.zeros(1, 4, dtype=torch.bool)
    assert float(terms.feet_air_time(air, none_down, moving, target)[0]) == 0.0


def test_base_height():
    s = state(n=2, base_pos=(0.0, 0.0, 0.40))
    s.base_pos[1, 2] = 0.30
    torch.testing.assert_close(terms.base_height(s, 0.35), torch.tensor([0.0025, 0.0025], dtype=F64))


def test_stand_still():
    default = torch.zeros(12, dtype=F64)
    joint_pos = torch.zeros(12, dtype=F64)
    joint_pos[:3] = torch.tensor([0.1, -0.2, 0.3], dtype=F64)
    s = state(joint_pos=joint_pos)
    assert float(terms.stand_still(s, torch.zeros(1, 3, dtype=F64), default)[0]) == pytest.approx(0.6)
    assert float(terms.stand_still(s, torch.tensor([[0.5, 0.0, 0.0]], dtype=F64), default)[0]) == 0.0


@pytest.mark.parametrize(
    ("height", "quat", "expected"),
    [
        (0.288, (1.0, 0.0, 0.0, 0.0), False),  # standing
        (0.15, (1.0, 0.0, 0.0, 0.0), False),  # just above half the standing height
        (0.14, (1.0, 0.0, 0.0, 0.0), True),  # below it
        (0.288, axis_angle_quat((1, 0, 0), 0.9), False),  # tilted 0.9 rad < max_tilt
        (0.288, axis_angle_quat((1, 0, 0), 1.1), True),  # rolled past max_tilt
        (0.288, axis_angle_quat((0, 1, 0), -1.1), True),  # pitched past it
        (0.288, axis_angle_quat((0, 0, 1), 3.0), False),  # any heading is upright
        (0.288, (0.0, 1.0, 0.0, 0.0), True),  # upside down
    ],
)
def test_fallen(height, quat, expected):
    s = state(base_pos=(0.0, 0.0, height), quat=quat)
    assert terms.fallen(s, standing_height=0.288, min_height_ratio=0.5, max_tilt=1.0).tolist() == [expected]


# -- robot state from MuJoCo coordinates ---------------------------------------------
def _qpos_qvel(quat, lin_vel_world, ang_vel_body=(0.0, 0.0, 0.0)):
    qpos = torch.zeros(1, 19, dtype=F64)
    qpos[0, :3] = torch.tensor([0.5, -1.0, 0.3])
    qpos[0, 3:7] = torch.tensor(quat, dtype=F64)
    qpos[0, 7:19] = torch.arange(12, dtype=F64) * 0.1
    qvel = torch.zeros(1, 18, dtype=F64)
    qvel[0, :3] = torch.tensor(lin_vel_world, dtype=F64)
    qvel[0, 3:6] = torch.tensor(ang_vel_body, dtype=F64)
    qvel[0, 6:18] = torch.arange(12, dtype=F64) * -0.2
    return qpos, qvel


def test_read_robot_state_yawed_base_moving_along_world_x():
    """A base facing +y that moves along world +x moves to its right: body -y."""
    qpos, qvel = _qpos_qvel(yaw_quat(torch.tensor(math.pi / 2, dtype=F64)).tolist(), (1.0, 0.0, 0.0))
    s = read_robot_state(qpos, qvel)
    torch.testing.assert_close(s.lin_vel_b[0], torch.tensor([0.0, -1.0, 0.0]), atol=1e-6, rtol=0.0)
    torch.testing.assert_close(s.projected_gravity[0], torch.tensor([0.0, 0.0, -1.0]), atol=1e-6, rtol=0.0)
    assert float(s.yaw[0]) == pytest.approx(math.pi / 2, abs=1e-6)
    assert float(s.up_cos[0]) == pytest.approx(1.0, abs=1e-6)
    torch.testing.assert_close(s.base_pos[0], torch.tensor([0.5, -1.0, 0.3]))
    torch.testing.assert_close(s.joint_pos[0], torch.arange(12, dtype=torch.float32) * 0.1)
    torch.testing.assert_close(s.joint_vel[0], torch.arange(12, dtype=torch.float32) * -0.2)


def test_read_robot_state_upright_gravity_and_rolled_gravity():
    s = read_robot_state(*_qpos_qvel((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    assert s.projected_gravity[0].tolist() == [0.0, 0.0, -1.0]
    # Rolled +90 deg about x: body y points up, so gravity is along body -y.
    rolled = read_robot_state(*_qpos_qvel(axis_angle_quat((1, 0, 0), math.pi / 2), (0.0, 0.0, 0.0)))
    torch.testing.assert_close(rolled.projected_gravity[0], torch.tensor([0.0, -1.0, 0.0]), atol=1e-6, rtol=0.0)
    assert float(rolled.up_cos[0]) == pytest.approx(0.0, abs=1e-6)


def test_read_robot_state_matches_mujoco_body_velocity():
    """lin_vel_b / ang_vel_b are what MuJoCo reports as the trunk's local velocity."""
    robot = get_robot("go1")
    model = build_scene("go1", visual=False).compile()
    data = mujoco.MjData(model)
    trunk = model.body(robot.base_body).id
    rng = np.random.default_rng(0)
    for _ in range(5):
        quat = rng.normal(size=4)
        data.qpos[:3] = rng.normal(size=3)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        data.qpos[7:19] = robot.default_joint_pos
        data.qvel[:] = rng.normal(size=model.nv)
        mujoco.mj_forward(model, data)
        local = np.zeros(6)  # [angular, linear] in the body frame (XBODY, not the inertial frame)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_XBODY, trunk, local, 1)
        s = read_robot_state(torch.from_numpy(data.qpos[None].copy()), torch.from_numpy(data.qvel[None].copy()))
        np.testing.assert_allclose(s.ang_vel_b[0].numpy(), local[:3], atol=1e-5)
        np.testing.assert_allclose(s.lin_vel_b[0].numpy(), local[3:], atol=1e-5)
        xmat = data.xmat[trunk].reshape(3, 3)
        np.testing.assert_allclose(s.projected_gravity[0].numpy(), xmat.T @ [0.0, 0.0, -1.0], atol=1e-6)
        assert float(s.up_cos[0]) == pytest.approx(xmat[2, 2], abs=1e-6)


# -- rotations -----------------------------------------------------------------------
def test_quat_rotate_inverse_matches_mujoco_rotation_matrix():
    rng = np.random.default_rng(1)
    quats = rng.normal(size=(64, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    vecs = rng.normal(size=(64, 3))
    expected = np.stack([mat(q).T @ v for q, v in zip(quats, vecs)])
    got = quat_rotate_inverse(torch.from_numpy(quats), torch.from_numpy(vecs))
    np.testing.assert_allclose(got.numpy(), expected, atol=1e-12)


def test_body_z_cos_matches_rotation_matrix():
    rng = np.random.default_rng(2)
    quats = rng.normal(size=(32, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    expected = np.array([mat(q)[2, 2] for q in quats])
    np.testing.assert_allclose(body_z_cos(torch.from_numpy(quats)).numpy(), expected, atol=1e-12)


def test_yaw_of_matches_rotation_matrix_heading():
    rng = np.random.default_rng(3)
    quats = rng.normal(size=(32, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    expected = np.array([math.atan2(mat(q)[1, 0], mat(q)[0, 0]) for q in quats])  # heading of body x
    np.testing.assert_allclose(yaw_of(torch.from_numpy(quats)).numpy(), expected, atol=1e-9)


def test_yaw_quat_roundtrip_and_matrix():
    angles = torch.linspace(-math.pi + 1e-3, math.pi - 1e-3, 41, dtype=F64)
    q = yaw_quat(angles)
    torch.testing.assert_close(yaw_of(q), angles)
    torch.testing.assert_close(q.norm(dim=-1), torch.ones_like(angles))
    a = 0.7
    c, s = math.cos(a), math.sin(a)
    np.testing.assert_allclose(mat(yaw_quat(torch.tensor(a, dtype=F64)).numpy()),
                               [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]], atol=1e-12)


def test_wrap_angle():
    x = torch.tensor([0.0, 1.0, -1.0, math.pi, -math.pi, 1.5 * math.pi, -1.5 * math.pi, 2 * math.pi, 7.0], dtype=F64)
    expected = [0.0, 1.0, -1.0, -math.pi, -math.pi, -0.5 * math.pi, 0.5 * math.pi, 0.0, 7.0 - 2 * math.pi]
    assert wrap_angle(x).tolist() == pytest.approx(expected, abs=1e-12)
    big = torch.linspace(-20.0, 20.0, 101, dtype=F64)
    w = wrap_angle(big)
    assert torch.all(w >= -math.pi) and torch.all(w < math.pi)
    torch.testing.assert_close(torch.cos(w), torch.cos(big))
    torch.testing.assert_close(torch.sin(w), torch.sin(big))


def test_rotate_planar():
    v = torch.tensor([[1.0, 0.0], [0.0, 2.0]], dtype=F64)
    r = rotate_planar(v, torch.tensor([math.pi / 2, math.pi / 2], dtype=F64))
    torch.testing.assert_close(r, torch.tensor([[0.0, 1.0], [-2.0, 0.0]], dtype=F64))
    # Rotating by -yaw is quat_rotate_inverse of a yaw-only quaternion.
    yaw = torch.tensor([0.3, -2.0], dtype=F64)
    v3 = torch.cat([v, torch.zeros(2, 1, dtype=F64)], -1)
    torch.testing.assert_close(rotate_planar(v, -yaw), quat_rotate_inverse(yaw_quat(yaw), v3)[:, :2])
