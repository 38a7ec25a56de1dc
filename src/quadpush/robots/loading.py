"""Load a registry robot from MuJoCo Menagerie as an editable, walker-ready MjSpec."""

from __future__ import annotations

import functools

import mujoco
import mujoco_menagerie
import numpy as np

from quadpush.robots.colliders import replace_mesh_colliders
from quadpush.robots.registry import RobotConfig, get_robot

COLLIDER_VARIANTS = ("primitive", "original")


def _name_feet(spec: mujoco.MjSpec, cfg: RobotConfig) -> None:
    """Give each foot sphere its registry name (ANYmal-C's are unnamed)."""
    for body_name, geom_name in zip(cfg.foot_bodies, cfg.foot_geoms, strict=True):
        if spec.geom(geom_name) is not None:
            continue
        spheres = [
            geom
            for geom in spec.body(body_name).geoms
            if geom.type == mujoco.mjtGeom.mjGEOM_SPHERE and (geom.contype or geom.conaffinity)
        ]
        if len(spheres) != 1:
            raise ValueError(f"{cfg.name}: expected one foot sphere on {body_name}, found {len(spheres)}")
        spheres[0].name = geom_name


def _set_servos(spec: mujoco.MjSpec, cfg: RobotConfig) -> None:
    """Make every actuator a PD position servo with the registry's gains and limits."""
    actuated = [actuator.target for actuator in spec.actuators]
    if actuated != list(cfg.joint_names):
        raise ValueError(f"{cfg.name}: actuator order {actuated} differs from the registry")
    for actuator, effort in zip(spec.actuators, cfg.effort_limit, strict=True):
        joint = spec.joint(actuator.target)
        actuator.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        actuator.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        actuator.gainprm[:] = 0.0
        actuator.biasprm[:] = 0.0
        actuator.gainprm[0] = cfg.kp
        actuator.biasprm[:3] = [0.0, -cfg.kp, -cfg.kd]
        # Targets outside the joint range only press the servo into the limit.
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.ctrlrange = joint.range
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-effort, effort]


@functools.cache
def _prepared_spec(name: str, colliders: str) -> mujoco.MjSpec:
    cfg = get_robot(name)
    spec = mujoco_menagerie.get(cfg.menagerie_name).spec(cfg.menagerie_entry)
    for key in list(spec.keys):
        spec.delete(key)
    _name_feet(spec, cfg)
    _set_servos(spec, cfg)
    # Euler for every robot. Menagerie's Spot asks for implicitfast, which in contact with a
    # pushed object fails ("inertia matrix too close to singular", then NaN accelerations)
    # and launches the object: 6 of 64 scripted pushes, against 0 of 64 with Euler
    # (python -m quadpush.benchmarks.push_stability; docs/benchmarks.md). Go1 and ANYmal-C
    # use Euler in Menagerie already.
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_EULER
    if colliders == "primitive":
        replace_mesh_colliders(spec)
    return spec


def robot_spec(name: str, colliders: str = "primitive") -> mujoco.MjSpec:
    """A fresh copy of robot `name` (no floor, no keyframes) with registry servos and named feet.

    colliders: "primitive" replaces mesh collision geoms by fitted capsules/boxes;
    "original" keeps Menagerie's. Go1 and ANYmal-C collide through primitives only
    (their meshes are visual), so both variants are the same model for them; only
    Spot changes. Keyframes are dropped because they stop compiling once a scene
    adds bodies; use `standing_qpos` instead. Loading and fitting (about 1 s for Spot)
    happen once per process; each call copies the result.
    """
    if colliders not in COLLIDER_VARIANTS:
        raise ValueError(f"unknown colliders {colliders!r}; expected one of {COLLIDER_VARIANTS}")
    return _prepared_spec(name, colliders).copy()


def standing_qpos(cfg: RobotConfig) -> np.ndarray:
    """(19,) qpos: base upright at the standing height facing +x, default joints."""
    return np.concatenate([[0.0, 0.0, cfg.standing_height, 1.0, 0.0, 0.0, 0.0], cfg.default_joint_pos])
