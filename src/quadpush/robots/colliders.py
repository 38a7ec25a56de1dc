"""Replace mesh collision geoms of a robot spec by fitted capsules or boxes.

Mesh colliders collide through their convex hulls (general convex-convex narrow
phase) where primitives have cheap dedicated pairs, and they make GPU compilation
slow. Each mesh collider is swapped in place for the capsule or oriented box that best matches its
convex hull, so the geom keeps its body, friction, contact bits, condim, priority,
solver parameters and class. Visual geoms (contype = conaffinity = 0) are untouched.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh
from scipy.spatial import ConvexHull

# Capsule radius = this quantile of the hull points' distances from the capsule
# axis: covers most of the cross-section without letting one flange inflate it.
RADIUS_QUANTILE = 0.9
# Grid resolution per axis used to estimate hull/primitive mismatch volumes.
GRID_RESOLUTION = 32


@dataclass(frozen=True)
class Primitive:
    """A fitted collider in its body's frame (MuJoCo geom size convention)."""

    type: mujoco.mjtGeom
    size: np.ndarray  # box: half extents; capsule: (radius, half length, 0)
    pos: np.ndarray
    rot: np.ndarray  # (3, 3), columns are the geom's axes; capsule axis is z

    def contains(self, points: np.ndarray) -> np.ndarray:
        """(n,) bool: which of the (n, 3) body-frame `points` lie inside."""
        local = (points - self.pos) @ self.rot
        if self.type == mujoco.mjtGeom.mjGEOM_BOX:
            return np.all(np.abs(local) <= self.size, axis=1)
        radius, half_length = self.size[0], self.size[1]
        local[:, 2] -= np.clip(local[:, 2], -half_length, half_length)
        return np.linalg.norm(local, axis=1) <= radius

    def corners(self) -> np.ndarray:
        """Corners of the primitive's own bounding box, in the body frame."""
        if self.type == mujoco.mjtGeom.mjGEOM_BOX:
            half = self.size
        else:
            half = np.array([self.size[0], self.size[0], self.size[0] + self.size[1]])
        signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        return self.pos + (signs * half) @ self.rot.T


def _right_handed(rot: np.ndarray) -> np.ndarray:
    if np.linalg.det(rot) < 0:
        rot = rot.copy()
        rot[:, 0] *= -1
    return rot


def fit_capsule(points: np.ndarray) -> Primitive:
    """Capsule along the principal axis of `points`, centred on their extents."""
    centered = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centered, full_matrices=False)
    # Columns: two minor axes, then the principal axis as the capsule's z.
    rot = _right_handed(np.column_stack([vt[1], vt[2], vt[0]]))
    local = centered @ rot
    lo, hi = local.min(axis=0), local.max(axis=0)
    mid = (lo + hi) / 2
    radial = np.linalg.norm(local[:, :2] - mid[:2], axis=1)
    radius = float(np.quantile(radial, RADIUS_QUANTILE))
    half_length = max((hi[2] - lo[2]) / 2 - radius, 0.0)
    pos = points.mean(axis=0) + rot @ mid
    return Primitive(mujoco.mjtGeom.mjGEOM_CAPSULE, np.array([radius, half_length, 0.0]), pos, rot)


def fit_box(points: np.ndarray) -> Primitive:
    """Minimum-volume oriented bounding box of `points`."""
    to_origin, extents = trimesh.bounds.oriented_bounds(points)
    from_origin = np.linalg.inv(to_origin)
    rot = _right_handed(from_origin[:3, :3])
    return Primitive(mujoco.mjtGeom.mjGEOM_BOX, np.asarray(extents) / 2, from_origin[:3, 3].copy(), rot)


def mismatch_volume(primitive: Primitive, points: np.ndarray) -> float:
    """Volume of the symmetric difference between `primitive` and the hull of `points`.

    Plain volume excess would favour a capsule whose quantile radius leaves parts of
    the hull uncovered, so uncovered hull volume counts as well.
    """
    hull = ConvexHull(points)
    both = np.vstack([points, primitive.corners()])
    lo, hi = both.min(axis=0), both.max(axis=0)
    step = (hi - lo) / GRID_RESOLUTION
    axes = [lo[i] + step[i] * (np.arange(GRID_RESOLUTION) + 0.5) for i in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    in_hull = np.all(grid @ hull.equations[:, :3].T + hull.equations[:, 3] <= 0.0, axis=1)
    in_primitive = primitive.contains(grid)
    return float(np.count_nonzero(in_hull ^ in_primitive) * np.prod(step))


def fit_primitive(points: np.ndarray) -> Primitive:
    """The capsule or box that matches the convex hull of `points` best."""
    candidates = [fit_capsule(points), fit_box(points)]
    return min(candidates, key=lambda primitive: mismatch_volume(primitive, points))


def _is_mesh_collider(geom: mujoco.MjsGeom) -> bool:
    return geom.type == mujoco.mjtGeom.mjGEOM_MESH and (geom.contype != 0 or geom.conaffinity != 0)


def _body_frame_vertices(model: mujoco.MjModel, geom_id: int) -> np.ndarray:
    mesh_id = model.geom_dataid[geom_id]
    start = model.mesh_vertadr[mesh_id]
    vertices = model.mesh_vert[start : start + model.mesh_vertnum[mesh_id]].astype(float)
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, model.geom_quat[geom_id])
    return vertices @ rot.reshape(3, 3).T + model.geom_pos[geom_id]


def replace_mesh_colliders(spec: mujoco.MjSpec) -> int:
    """Swap every mesh collider in `spec` for its fitted primitive; returns how many.

    Vertices come from a compiled copy, where geom pos/quat already include MuJoCo's
    re-centring of the mesh, so the fitted pose is in the body frame. Meshes that only
    the replaced geoms used are deleted so they are not compiled.
    """
    geoms = [geom for geom in spec.geoms if _is_mesh_collider(geom)]
    if not geoms:
        return 0
    if any(geom.frame is not None for geom in geoms):
        raise ValueError("mesh colliders inside <frame> elements are not supported")
    replaced_meshes = {geom.meshname for geom in geoms}
    model = spec.compile()
    for geom in geoms:
        primitive = fit_primitive(_body_frame_vertices(model, geom.id))
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, primitive.rot.flatten())
        geom.type = primitive.type
        geom.size = primitive.size
        geom.pos = primitive.pos
        geom.quat = quat
        geom.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
        geom.meshname = ""
    still_used = {geom.meshname for geom in spec.geoms if geom.type == mujoco.mjtGeom.mjGEOM_MESH}
    unused = replaced_meshes - still_used
    for mesh in [mesh for mesh in spec.meshes if mesh.name in unused]:
        spec.delete(mesh)
    return len(geoms)
