"""Convex decomposition of unseen shapes with CoACD, stored as robot-independent prototypes.

A prototype is built once at the config's nominal scale. Scaling it by s for a robot
scales the hull vertices by s (hulls stay convex), the volume by s^3 and the unit-density
inertia by s^5; mass properties always come from the source mesh, not the hulls, so the
collision approximation does not change the dynamics.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import coacd
import numpy as np
import trimesh

from quadpush.objects.shapes import build_shape

_COACD_KEYS = ("threshold", "max_convex_hull", "preprocess_resolution", "mcts_iterations", "seed")


@dataclass(frozen=True, eq=False)
class ConvexPart:
    vertices: np.ndarray  # (V, 3) float
    faces: np.ndarray  # (F, 3) int


@dataclass(frozen=True, eq=False)
class Prototype:
    """Convex colliders plus the source mesh's unit-density mass properties, at scale 1."""

    shape: str
    params: dict[str, Any]
    parts: list[ConvexPart]
    volume: float
    com: np.ndarray  # (3,) centre of mass
    inertia: np.ndarray  # (3, 3) unit-density inertia about `com`

    def scaled_parts(self, scale: float) -> list[ConvexPart]:
        return [ConvexPart(p.vertices * scale, p.faces) for p in self.parts]

    def footprint_radius(self) -> float:
        """Largest horizontal distance of a collider vertex from the body origin, at scale 1."""
        return max(float(np.linalg.norm(p.vertices[:, :2], axis=1).max()) for p in self.parts)

    def inertia_for(self, scale: float, mass: float) -> np.ndarray:
        """Inertia about the CoM of the prototype scaled by `scale` with total `mass`."""
        return self.inertia * scale**5 * mass / (self.volume * scale**3)


def decompose(mesh: trimesh.Trimesh, coacd_cfg: Mapping[str, Any]) -> list[trimesh.Trimesh]:
    """Convex parts of `mesh` from CoACD with the config's settings."""
    missing = [k for k in _COACD_KEYS if k not in coacd_cfg]
    if missing:
        raise ValueError(f"objects.coacd lacks {missing}")
    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int32)),
        threshold=float(coacd_cfg["threshold"]),
        max_convex_hull=int(coacd_cfg["max_convex_hull"]),
        preprocess_mode="auto",
        preprocess_resolution=int(coacd_cfg["preprocess_resolution"]),
        mcts_iterations=int(coacd_cfg["mcts_iterations"]),
        seed=int(coacd_cfg["seed"]),
    )
    if not parts:
        raise RuntimeError("CoACD returned no convex parts")
    return [trimesh.Trimesh(vertices=v, faces=f, process=False) for v, f in parts]


def build_prototype(
    shape: str, source: Mapping[str, Any] | trimesh.Trimesh, coacd_cfg: Mapping[str, Any]
) -> Prototype:
    """Prototype of procedural `shape` with parameters `source`, or of a loaded user mesh."""
    if isinstance(source, trimesh.Trimesh):
        mesh, params = source, {}
    else:
        mesh, params = build_shape(shape, source), dict(source)
    if not mesh.volume > 0:
        raise ValueError(f"{shape}: source mesh has no positive volume")
    props = trimesh.triangles.mass_properties(mesh.triangles, density=1.0)  # inertia about the CoM
    parts = [ConvexPart(np.asarray(p.vertices, float), np.asarray(p.faces, np.int64)) for p in decompose(mesh, coacd_cfg)]
    return Prototype(
        shape=shape,
        params=params,
        parts=parts,
        volume=float(props.volume),
        com=np.asarray(props.center_mass, float),
        inertia=np.asarray(props.inertia, float),
    )


def save_prototype(proto: Prototype, path: str | Path) -> None:
    """JSON; floats are written with repr precision, so `load_prototype` is exact."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {
        "shape": proto.shape,
        "params": proto.params,
        "volume": proto.volume,
        "com": proto.com.tolist(),
        "inertia": proto.inertia.tolist(),
        "parts": [{"vertices": p.vertices.tolist(), "faces": p.faces.tolist()} for p in proto.parts],
    }
    path.write_text(json.dumps(doc))


def load_prototype(path: str | Path) -> Prototype:
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
        return Prototype(
            shape=doc["shape"],
            params=doc["params"],
            parts=[ConvexPart(np.array(p["vertices"], float).reshape(-1, 3), np.array(p["faces"], np.int64).reshape(-1, 3))
                   for p in doc["parts"]],
            volume=float(doc["volume"]),
            com=np.array(doc["com"], float),
            inertia=np.array(doc["inertia"], float),
        )
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(f"{path}: not a prototype file ({err!r})") from err


def load_prototypes(paths: Sequence[str | Path]) -> dict[str, Prototype]:
    """Prototype files keyed as variant tables name them: `<shape folder>_<index>`."""
    return {f"{Path(p).parent.name}_{Path(p).stem}": load_prototype(p) for p in paths}
