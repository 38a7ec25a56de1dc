"""Per-robot constants: Menagerie names, joint order, walker PD settings, commands.

Joint tuples are in actuator order (FR, FL, RR, RL for Go1; LF, RF, LH, RH for
ANYmal-C; fl, fr, hl, hr for Spot), i.e. the order of MjData.ctrl.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RobotConfig:
    """Everything the rest of the workflow needs to know about one quadruped."""

    name: str
    menagerie_name: str
    menagerie_entry: str
    base_body: str
    joint_names: tuple[str, ...]
    default_joint_pos: tuple[float, ...]
    standing_height: float  # base origin height [m] with default joints and feet on z = 0
    kp: float  # position-servo stiffness [N m / rad]
    kd: float  # position-servo damping [N m s / rad]
    action_scale: float  # joint target = default + action_scale * action [rad]
    effort_limit: tuple[float, ...]  # per joint [N m]
    foot_geoms: tuple[str, ...]
    foot_bodies: tuple[str, ...]
    contact_bodies: tuple[str, ...]  # touching the ground ends an episode
    lin_vel_x: tuple[float, float]  # command ranges [m/s], [rad/s]
    lin_vel_y: tuple[float, float]
    ang_vel_z: tuple[float, float]
    front_reach: float  # r_c: base origin to front-most collision point, in the base's heading [m]


def _legs(prefixes: tuple[str, ...], suffixes: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(f"{leg}{suffix}" for leg in prefixes for suffix in suffixes)


# Measured quantities (tests/test_robots.py re-measures both to 1 mm / 5 mm):
# - standing_height: base height at which the lowest foot sphere touches z = 0 with the
#   default joints, by forward kinematics. A robot spawned there starts without floor
#   penetration; holding the pose, the soft Menagerie feet sink ~1.5 cm and the servos
#   sag, settling 8-12 % lower (Go1 0.254, ANYmal-C 0.499, Spot 0.426 m).
# - front_reach: at that pose, the largest support value of any collision geom along
#   the base x axis, i.e. how far in front of the base origin the robot first touches.

# Unitree Go1 (12.7 kg).
# - Pose: Menagerie keyframe "home" (hip 0, thigh 0.9, calf -1.8). Its z 0.27 has the
#   feet 1.8 cm inside the floor; touching height is 0.288.
# - Action scale 0.5: MuJoCo Playground Go1 joystick, which uses kp 35, kd 0.5. At kp 35
#   the base sags 16 % below standing height holding the default pose, so kp 50 and
#   kd 1.0 (damping ratio ~0.6 on the calf, 0.016 kg m^2 with armature).
# - Effort: Menagerie actuator forcerange (hip/thigh 23.7, calf 35.55).
# - Commands: IsaacLab velocity task ranges, lateral narrowed to +-0.6 for a 12 kg robot.
# - front_reach: the front of the trunk.
GO1 = RobotConfig(
    name="go1",
    menagerie_name="unitree_go1",
    menagerie_entry="go1",
    base_body="trunk",
    joint_names=_legs(("FR", "FL", "RR", "RL"), ("_hip_joint", "_thigh_joint", "_calf_joint")),
    default_joint_pos=(0.0, 0.9, -1.8) * 4,
    standing_height=0.288,
    kp=50.0,
    kd=1.0,
    action_scale=0.5,
    effort_limit=(23.7, 23.7, 35.55) * 4,
    foot_geoms=("FR", "FL", "RR", "RL"),
    foot_bodies=("FR_calf", "FL_calf", "RR_calf", "RL_calf"),
    contact_bodies=("trunk", "FR_thigh", "FL_thigh", "RR_thigh", "RL_thigh"),
    lin_vel_x=(-1.0, 1.0),
    lin_vel_y=(-0.6, 0.6),
    ang_vel_z=(-1.0, 1.0),
    front_reach=0.276,
)

# ANYbotics ANYmal-C (45 kg). Menagerie has no keyframe.
# - Pose: legged_gym anymal_c (HAA 0; HFE +0.4 front / -0.4 hind; KFE -0.8 front / +0.8
#   hind). With Menagerie's joint axes the knees point inwards, as on the robot.
# - kp 80, kd 2, action scale 0.5: legged_gym anymal_c.
# - Effort: Menagerie actuator forcerange (80 N m on every joint).
# - Commands: legged_gym anymal_c ranges (+-1 on all three).
# - front_reach: the front face of the base cylinder.
ANYMAL_C = RobotConfig(
    name="anymal_c",
    menagerie_name="anybotics_anymal_c",
    menagerie_entry="anymal_c",
    base_body="base",
    joint_names=_legs(("LF", "RF", "LH", "RH"), ("_HAA", "_HFE", "_KFE")),
    default_joint_pos=(0.0, 0.4, -0.8) * 2 + (0.0, -0.4, 0.8) * 2,
    standing_height=0.549,
    kp=80.0,
    kd=2.0,
    action_scale=0.5,
    effort_limit=(80.0,) * 12,
    foot_geoms=("LF_foot", "RF_foot", "LH_foot", "RH_foot"),
    foot_bodies=("LF_SHANK", "RF_SHANK", "LH_SHANK", "RH_SHANK"),
    contact_bodies=("base", "LF_THIGH", "RF_THIGH", "LH_THIGH", "RH_THIGH"),
    lin_vel_x=(-1.0, 1.0),
    lin_vel_y=(-1.0, 1.0),
    ang_vel_z=(-1.0, 1.0),
    front_reach=0.524,
)

# Boston Dynamics Spot (50.3 kg).
# - Pose: Menagerie keyframe "home" (hx 0, hy 1.04, kn -1.8; its z 0.46 is 3 mm low).
#   IsaacLab's pose (hy 0.9 front / 1.1 hind, kn -1.5) leaves the base pitched.
# - kp 300, action scale 0.3: MuJoCo Playground Spot. kd 5: damping ratio 0.4 on hip-y
#   (0.15 kg m^2) to 1.2 on the knee (0.015 kg m^2); dt * kd / I = 1.6 < 2 keeps it stable
#   with Euler (every robot integrates with Euler: `quadpush.robots.loading`).
#   IsaacLab's kp 60 / kd 1.5 relies on its remotized knee model: here the robot folds.
# - Effort: Menagerie Spot has no forcerange; IsaacLab SPOT_CFG hip limit 45 N m and the
#   peak (113 N m) of its knee torque lookup table.
# - Commands: IsaacLab Spot flat task samples vx (-2, 3), vy +-1.5, wz +-2; capped here
#   at pushing speeds.
# - front_reach: the front of the body (original mesh and fitted capsule agree to 1 mm).
SPOT = RobotConfig(
    name="spot",
    menagerie_name="boston_dynamics_spot",
    menagerie_entry="spot",
    base_body="body",
    joint_names=_legs(("fl", "fr", "hl", "hr"), ("_hx", "_hy", "_kn")),
    default_joint_pos=(0.0, 1.04, -1.8) * 4,
    standing_height=0.464,
    kp=300.0,
    kd=5.0,
    action_scale=0.3,
    effort_limit=(45.0, 45.0, 113.0) * 4,
    foot_geoms=("FL", "FR", "HL", "HR"),
    foot_bodies=("fl_lleg", "fr_lleg", "hl_lleg", "hr_lleg"),
    contact_bodies=("body", "fl_uleg", "fr_uleg", "hl_uleg", "hr_uleg"),
    lin_vel_x=(-1.5, 1.5),
    lin_vel_y=(-1.0, 1.0),
    ang_vel_z=(-1.5, 1.5),
    front_reach=0.452,
)

ROBOTS: dict[str, RobotConfig] = {robot.name: robot for robot in (GO1, ANYMAL_C, SPOT)}


def get_robot(name: str) -> RobotConfig:
    """The registry entry for `name`; KeyError naming the valid robots otherwise."""
    try:
        return ROBOTS[name]
    except KeyError:
        raise KeyError(f"unknown robot {name!r}; valid robots: {', '.join(sorted(ROBOTS))}") from None
