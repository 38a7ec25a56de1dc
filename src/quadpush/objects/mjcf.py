"""The pushed object as a free MuJoCo body built from a variant row.

The body frame sits at the object's geometric reference (box/cylinder centre, mesh
origin) with the object resting on z=0 at the world origin and identity orientation;
the episode's initial yaw is applied through the free joint at reset. The inertial is
explicit: its mass is the row's mass, its position the geometric CoM plus the row's
CoM offset, and its inertia the uniform-density tensor about the geometric CoM, placed
unchanged at the shifted CoM (an offset-CoM object is modelled as non-uniform density,
not as a parallel-axis shift).
"""

from __future__ import annotations

import mujoco
import numpy as np

from quadpush.objects.decompose import Prototype
from quadpush.objects.variants import ObjectVariant

# MuJoCo's default torsional and rolling friction; only the sliding coefficient varies.
_TORSIONAL_FRICTION = 0.005
_ROLLING_FRICTION = 0.0001


def inertial(variant: ObjectVariant, prototype: Prototype | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(CoM position in the body frame, 3x3 inertia about the CoM) for the variant's mass."""
    offset = np.array([variant.cx, variant.cy, variant.cz])
    m = variant.mass
    if variant.kind == "box":
        hx2, hy2, hz2 = variant.hx**2, variant.hy**2, variant.hz**2
        return offset, np.diag([hy2 + hz2, hx2 + hz2, hx2 + hy2]) * m / 3.0
    if variant.kind == "cylinder":
        r2, h2 = variant.radius**2, variant.half_height**2
        side = m * (3.0 * r2 + 4.0 * h2) / 12.0
        return offset, np.diag([side, side, m * r2 / 2.0])
    if prototype is None:
        raise ValueError(f"mesh variant {variant.prototype!r} needs its prototype")
    return prototype.com * variant.scale + offset, prototype.inertia_for(variant.scale, variant.mass)


def _collider_defaults(geom: mujoco.MjsGeom, friction: float, priority: int) -> None:
    geom.contype = 1
    geom.conaffinity = 1
    geom.friction = [friction, _TORSIONAL_FRICTION, _ROLLING_FRICTION]
    geom.priority = priority


def add_object(
    spec: mujoco.MjSpec, variant: ObjectVariant, prototype: Prototype | None = None, name: str = "object",
    contact_priority: int = 0,
) -> mujoco.MjsBody:
    """Add the variant as free body `name` (joint `<name>_root`) to `spec.worldbody`.

    `contact_priority` is its colliders' MuJoCo geom priority: a contact takes the friction
    of the geom of higher priority, and between equals the larger of the two."""
    if spec.compiler.inertiafromgeom == mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_TRUE:
        raise ValueError("compiler inertiafromgeom='true' would override the object's explicit inertial")
    ipos, inertia = inertial(variant, prototype)
    body = spec.worldbody.add_body(name=name)
    body.explicitinertial = True
    body.mass = variant.mass
    body.ipos = ipos
    body.fullinertia = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
    body.add_freejoint(name=f"{name}_root")

    if variant.kind == "box":
        body.pos = [0.0, 0.0, variant.hz]
        geom = body.add_geom(name=f"{name}_collider", type=mujoco.mjtGeom.mjGEOM_BOX,
                             size=[variant.hx, variant.hy, variant.hz])
        _collider_defaults(geom, variant.friction, contact_priority)
    elif variant.kind == "cylinder":
        body.pos = [0.0, 0.0, variant.half_height]
        geom = body.add_geom(name=f"{name}_collider", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                             size=[variant.radius, variant.half_height, 0.0])
        _collider_defaults(geom, variant.friction, contact_priority)
    else:
        assert prototype is not None  # checked by inertial()
        parts = prototype.scaled_parts(variant.scale)
        body.pos = [0.0, 0.0, -min(float(p.vertices[:, 2].min()) for p in parts)]
        for i, part in enumerate(parts):
            mesh_name = f"{name}_part{i}"
            spec.add_mesh(name=mesh_name, uservert=part.vertices.ravel().tolist(),
                          userface=part.faces.ravel().tolist(), inertia=mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX)
            geom = body.add_geom(name=mesh_name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=mesh_name)
            _collider_defaults(geom, variant.friction, contact_priority)
    return body
