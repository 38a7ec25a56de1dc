"""Where the robot, the object and the sensors sit in a compiled scene's arrays.

Every world of a batch shares one layout (the scene's structure is identical; only
object parameters differ), so environments index backend tensors with these numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from quadpush.scene import FOOT_SENSOR_PREFIX, GOAL_BODY, OBJECT_BODY, OBJECT_BOX_GEOM, OBJECT_CYLINDER_GEOM


@dataclass(frozen=True)
class SceneLayout:
    nq: int
    nv: int
    nu: int
    nbody: int
    base_body: int
    object_body: int | None
    object_qpos: int | None  # start of the object's 7 free-joint coordinates
    object_qvel: int | None  # start of its 6 velocity coordinates
    object_geoms: tuple[int, ...]  # every collider of the object
    box_geom: int | None  # the primitive pair (see scene.add_primitive_pair); None for meshes
    cylinder_geom: int | None
    goal_mocap: int | None
    foot_sensor_adr: tuple[int, ...]  # sensordata start of each foot's world position

    @property
    def has_primitive_pair(self) -> bool:
        return self.box_geom is not None


def _named_id(model: mujoco.MjModel, objtype: mujoco.mjtObj, name: str) -> int | None:
    index = mujoco.mj_name2id(model, objtype, name)
    return None if index < 0 else index


def scene_layout(model: mujoco.MjModel, base_body: str) -> SceneLayout:
    """Read the layout of a scene built by quadpush.scene."""
    object_body = _named_id(model, mujoco.mjtObj.mjOBJ_BODY, OBJECT_BODY)
    object_qpos = object_qvel = None
    object_geoms: tuple[int, ...] = ()
    if object_body is not None:
        joint = model.body_jntadr[object_body]
        object_qpos, object_qvel = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
        object_geoms = tuple(
            g for g in range(model.ngeom)
            if model.geom_bodyid[g] == object_body and (model.geom_contype[g] or model.geom_conaffinity[g])
        )
    goal_body = _named_id(model, mujoco.mjtObj.mjOBJ_BODY, GOAL_BODY)
    feet = [
        int(model.sensor_adr[s]) for s in range(model.nsensor)
        if model.sensor(s).name.startswith(FOOT_SENSOR_PREFIX)
    ]
    return SceneLayout(
        nq=model.nq, nv=model.nv, nu=model.nu, nbody=model.nbody,
        base_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, base_body),
        object_body=object_body, object_qpos=object_qpos, object_qvel=object_qvel,
        object_geoms=object_geoms,
        box_geom=_named_id(model, mujoco.mjtObj.mjOBJ_GEOM, OBJECT_BOX_GEOM),
        cylinder_geom=_named_id(model, mujoco.mjtObj.mjOBJ_GEOM, OBJECT_CYLINDER_GEOM),
        goal_mocap=None if goal_body is None else int(model.body_mocapid[goal_body]),
        foot_sensor_adr=tuple(feet),
    )
