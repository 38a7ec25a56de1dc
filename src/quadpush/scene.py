"""Scene assembly: robot + pushable object + goal marker + floor as one MjSpec.

Order matters to every later stage: the robot's free joint is the model's first joint
(qpos[0:7]), its 12 leg joints follow (qpos[7:19]), then the object's free joint
(qpos[19:26]). The goal is a mocap body, so each world can move it without recompiling.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco

from quadpush.objects.decompose import Prototype
from quadpush.objects.mjcf import add_object
from quadpush.objects.variants import ObjectVariant
from quadpush.robots.loading import robot_spec
from quadpush.robots.registry import get_robot

OBJECT_BODY = "object"
OBJECT_BOX_GEOM = "object_box"
OBJECT_CYLINDER_GEOM = "object_cylinder"
GOAL_BODY = "goal"
FLOOR_GEOM = "floor"
FLOOR_FRICTION = 1.0
FOOT_SENSOR_PREFIX = "foot_pos_"
INACTIVE_SIZE = 1e-3  # [m] half size of the pair collider a world does not use


def _add_floor(spec: mujoco.MjSpec) -> None:
    texture = spec.add_texture(
        name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D, builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.82, 0.84, 0.86], rgb2=[0.70, 0.72, 0.75], width=256, height=256,
    )
    material = spec.add_material(name="grid", texrepeat=[8, 8], reflectance=0.1)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name
    spec.worldbody.add_geom(
        name=FLOOR_GEOM, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
        friction=[FLOOR_FRICTION, 0.005, 0.0001], material="grid",
    )
    spec.worldbody.add_light(pos=[0, 0, 6], dir=[0, 0, -1], diffuse=[0.8, 0.8, 0.8], castshadow=True)


def _add_goal_marker(spec: mujoco.MjSpec) -> None:
    """A flat disc with a pointer along the goal's x axis; visual only (no contacts)."""
    goal = spec.worldbody.add_body(name=GOAL_BODY, mocap=True, pos=[0, 0, 0])
    visual = {"contype": 0, "conaffinity": 0, "group": 2}
    goal.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.12, 0.002, 0], pos=[0, 0, 0.002],
                  rgba=[0.1, 0.8, 0.2, 0.5], **visual)
    goal.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.015, 0.003], pos=[0.1, 0, 0.004],
                  rgba=[0.1, 0.6, 0.1, 0.8], **visual)


def _add_foot_sensors(spec: mujoco.MjSpec, robot: str) -> None:
    """World positions of the feet, read by gait rewards on either backend."""
    for geom in get_robot(robot).foot_geoms:
        spec.add_sensor(name=f"{FOOT_SENSOR_PREFIX}{geom}", type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                        objtype=mujoco.mjtObj.mjOBJ_GEOM, objname=geom)


def _add_primitive_pair(spec: mujoco.MjSpec, kind: str) -> None:
    """Give the object both a box and a cylinder collider; the unused one is a 1 mm point.

    One compiled model then holds either family, so batched backends can switch a
    world's object by editing model fields (see quadpush.sim.object_params).
    """
    active = spec.geom(f"{OBJECT_BODY}_collider")
    active.name = OBJECT_BOX_GEOM if kind == "box" else OBJECT_CYLINDER_GEOM
    other_type = mujoco.mjtGeom.mjGEOM_CYLINDER if kind == "box" else mujoco.mjtGeom.mjGEOM_BOX
    other = spec.body(OBJECT_BODY).add_geom(
        name=OBJECT_CYLINDER_GEOM if kind == "box" else OBJECT_BOX_GEOM, type=other_type,
        size=[INACTIVE_SIZE, INACTIVE_SIZE, INACTIVE_SIZE if kind != "box" else 0.0],
    )
    for attr in ("contype", "conaffinity", "condim", "friction", "priority", "rgba"):
        setattr(other, attr, getattr(active, attr))


SOLVERS = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG}
CONES = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC, "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}
# The optional config.simulation keys that override the model's solver options: the
# mjOption field each sets, and how its config value becomes that field's.
SOLVER_OPTIONS = {
    "solver_iterations": ("iterations", int),
    "ls_iterations": ("ls_iterations", int),
    "solver": ("solver", SOLVERS.__getitem__),
    "solver_tolerance": ("tolerance", float),
    "cone": ("cone", CONES.__getitem__),
}


def physics_options(sim_cfg: dict) -> dict:
    """build_scene's physics arguments from config.simulation."""
    return {"colliders": sim_cfg["colliders"], "timestep": sim_cfg["timestep"],
            "solver_options": {key: sim_cfg[key] for key in SOLVER_OPTIONS if sim_cfg.get(key) is not None},
            "object_friction": sim_cfg.get("object_friction", "max")}


def _object_contact_priority(spec: mujoco.MjSpec, object_friction: str) -> int:
    """Under "max", MuJoCo's rule, a contact takes the larger friction of its two geoms, so
    the floor's 1.0 governs the object's sliding whatever the object's own coefficient.
    Under "own" the object's colliders outrank every other geom (the robot's feet have
    priority 1), so each of its contacts takes the object's coefficient."""
    if object_friction == "max":
        return 0
    if object_friction == "own":
        return 1 + max((geom.priority for geom in spec.geoms), default=0)
    raise ValueError(f"simulation.object_friction must be 'max' or 'own', got {object_friction!r}")


def build_scene(
    robot: str,
    variant: ObjectVariant | None = None,
    prototype: Prototype | None = None,
    colliders: str = "primitive",
    timestep: float = 0.005,
    visual: bool = True,
    solver_options: Mapping[str, object] | None = None,
    object_friction: str = "max",
) -> mujoco.MjSpec:
    """The spec of one world: `robot` on a floor with `variant`'s object and a goal marker.

    Without a variant the scene is for locomotion: robot and floor only. Box and cylinder
    variants get the primitive pair; mesh variants their convex parts. `visual=False`
    drops what only rendering needs (MuJoCo C worlds are one model each: keep them small).
    `solver_options` overrides the model's solver options, keyed as config.simulation
    keys them (SOLVER_OPTIONS: iteration caps, algorithm, tolerance, friction cones).
    `object_friction` says which friction the object's contacts take (_object_contact_priority).
    """
    spec = robot_spec(robot, colliders)
    spec.option.timestep = timestep
    for key, value in (solver_options or {}).items():
        field, convert = SOLVER_OPTIONS[key]
        setattr(spec.option, field, convert(value))
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720
    _add_floor(spec)
    _add_foot_sensors(spec, robot)
    if variant is not None:
        add_object(spec, variant, prototype, name=OBJECT_BODY,
                   contact_priority=_object_contact_priority(spec, object_friction))
        if variant.kind in ("box", "cylinder"):
            _add_primitive_pair(spec, variant.kind)
        _add_goal_marker(spec)
    if not visual:
        spec.discard_visual()
    return spec


def object_scene(variant: ObjectVariant, timestep: float = 0.005, object_friction: str = "max") -> mujoco.MjSpec:
    """The object alone on build_scene's floor, its contacts under the same friction rule:
    for probing how an object answers a push without a robot in the way."""
    spec = mujoco.MjSpec()
    spec.option.timestep = timestep
    _add_floor(spec)
    add_object(spec, variant, name=OBJECT_BODY, contact_priority=_object_contact_priority(spec, object_friction))
    return spec
