"""Per-world object parameters, batched, and how they map onto MuJoCo model fields.

A primitive-pair scene (quadpush.scene.add_primitive_pair) gives the object a box and a
cylinder collider; each world activates one and shrinks the other to a point at the body
origin, inside the active collider, where it never touches anything. One compiled model
thus holds both training families, which MuJoCo Warp needs (its model fields batch over
worlds; its geom types do not). The body's inertial is explicit, so geoms carry no mass.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import torch

from quadpush.objects.decompose import Prototype
from quadpush.objects.variants import ObjectVariant
from quadpush.scene import INACTIVE_SIZE

BOX, CYLINDER, MESH = 0, 1, 2
KIND_CODES = {"box": BOX, "cylinder": CYLINDER, "mesh": MESH}
PRIVILEGED_DIM = 10
FLOAT_FIELDS = ("half_extents", "mass", "friction", "com", "inertia", "rest_z")


@dataclass
class ObjectBatch:
    """Object parameters of N worlds, each a tensor with leading dimension N."""

    kind: torch.Tensor  # (N,) long: BOX, CYLINDER or MESH
    half_extents: torch.Tensor  # (N, 3): box (hx, hy, hz); cylinder (r, r, h/2); mesh bounds
    mass: torch.Tensor  # (N,)
    friction: torch.Tensor  # (N,) sliding friction of the object's colliders
    com: torch.Tensor  # (N, 3) centre of mass in the body frame (offset from the centre)
    inertia: torch.Tensor  # (N, 3) principal inertia about the CoM, body-aligned axes
    rest_z: torch.Tensor  # (N,) height of the body origin when the object rests on the floor

    def __len__(self) -> int:
        return int(self.kind.shape[0])

    def to(self, device: torch.device | str, dtype: torch.dtype = torch.float32) -> ObjectBatch:
        return ObjectBatch(
            kind=self.kind.to(device),
            **{k: getattr(self, k).to(device, dtype) for k in FLOAT_FIELDS},
        )

    def select(self, rows: torch.Tensor) -> ObjectBatch:
        return ObjectBatch(kind=self.kind[rows], **{k: getattr(self, k)[rows] for k in FLOAT_FIELDS})

    def privileged(self) -> torch.Tensor:
        """(N, PRIVILEGED_DIM) context for the ROA teacher: mass, friction, size, CoM, family."""
        onehot = torch.stack([self.kind == BOX, self.kind == CYLINDER], dim=-1).to(self.mass.dtype)
        return torch.cat([self.mass[:, None], self.friction[:, None], self.half_extents, self.com, onehot], dim=-1)


def solid_inertia(kind: torch.Tensor, half_extents: torch.Tensor, mass: torch.Tensor) -> torch.Tensor:
    """Principal inertia of a solid box or cylinder of uniform density."""
    hx, hy, hz = half_extents.unbind(-1)
    box = torch.stack([hy**2 + hz**2, hx**2 + hz**2, hx**2 + hy**2], dim=-1) * (mass / 3.0)[:, None]
    radial = mass * (3.0 * hx**2 + 4.0 * hz**2) / 12.0
    cylinder = torch.stack([radial, radial, mass * hx**2 / 2.0], dim=-1)
    return torch.where((kind == BOX)[:, None], box, cylinder)


def batch_from_variants(rows: Sequence[ObjectVariant]) -> ObjectBatch:
    """Object parameters of primitive variants (cuboid and cylinder rows)."""
    meshes = [r.index for r in rows if r.kind == "mesh"]
    if meshes:
        raise ValueError(f"rows {meshes[:5]} are meshes: build their worlds from their own scenes")
    kind = torch.tensor([KIND_CODES[r.kind] for r in rows], dtype=torch.long)
    half = torch.tensor(
        [[r.hx, r.hy, r.hz] if r.kind == "box" else [r.radius, r.radius, r.half_height] for r in rows],
        dtype=torch.float64,
    )
    mass = torch.tensor([r.mass for r in rows], dtype=torch.float64)
    return ObjectBatch(
        kind=kind,
        half_extents=half,
        mass=mass,
        friction=torch.tensor([r.friction for r in rows], dtype=torch.float64),
        com=torch.tensor([[r.cx, r.cy, r.cz] for r in rows], dtype=torch.float64),
        inertia=solid_inertia(kind, half, mass),
        rest_z=half[:, 2].clone(),
    )


def batch_from_mesh_variants(rows: Sequence[ObjectVariant], prototypes: Mapping[str, Prototype]) -> ObjectBatch:
    """Object parameters of unseen-mesh rows: bounds of the scaled convex parts as size,
    mass properties from the source mesh (as the compiled body has them)."""
    half, rest, inertia = [], [], []
    for r in rows:
        proto = prototypes[r.prototype]
        verts = np.concatenate([p.vertices for p in proto.scaled_parts(r.scale)])
        lo, hi = verts.min(0), verts.max(0)
        half.append((hi - lo) / 2)
        rest.append(-lo[2])
        inertia.append(np.linalg.eigvalsh(proto.inertia_for(r.scale, r.mass)))
    return ObjectBatch(
        kind=torch.full((len(rows),), MESH, dtype=torch.long),
        half_extents=torch.tensor(np.array(half)),
        mass=torch.tensor([r.mass for r in rows], dtype=torch.float64),
        friction=torch.tensor([r.friction for r in rows], dtype=torch.float64),
        com=torch.tensor([[r.cx, r.cy, r.cz] for r in rows], dtype=torch.float64),
        inertia=torch.tensor(np.array(inertia)),
        rest_z=torch.tensor(rest, dtype=torch.float64),
    )


@dataclass
class PairGeomFields:
    """Values of the box and cylinder colliders' size, bounding radius and AABB per world."""

    box_size: torch.Tensor  # (N, 3)
    cylinder_size: torch.Tensor  # (N, 3), MuJoCo cylinder size = (r, h/2, unused)
    box_rbound: torch.Tensor  # (N,)
    cylinder_rbound: torch.Tensor
    box_aabb_half: torch.Tensor  # (N, 3), centred on the geom (centre is 0)
    cylinder_aabb_half: torch.Tensor


def pair_geom_fields(objects: ObjectBatch) -> PairGeomFields:
    """Geometry fields of the primitive pair that realise each world's object."""
    half = objects.half_extents
    point = torch.full_like(half, INACTIVE_SIZE)
    is_box = (objects.kind == BOX)[:, None]
    box_size = torch.where(is_box, half, point)
    r, hh = half[:, 0], half[:, 2]
    cyl = torch.stack([r, hh, torch.zeros_like(r)], dim=-1)
    cylinder_size = torch.where(is_box, torch.stack([point[:, 0], point[:, 0], torch.zeros_like(r)], -1), cyl)
    cylinder_aabb = torch.stack([cylinder_size[:, 0], cylinder_size[:, 0], cylinder_size[:, 1]], dim=-1)
    return PairGeomFields(
        box_size=box_size,
        cylinder_size=cylinder_size,
        box_rbound=box_size.norm(dim=-1),
        cylinder_rbound=cylinder_size[:, :2].norm(dim=-1),
        box_aabb_half=box_size,
        cylinder_aabb_half=cylinder_aabb,
    )
