"""Procedural unseen shapes and user meshes as trimesh meshes: z-up, resting on z=0,
bounding box centred on the z axis.

Shapes are assembled from boxes that touch but do not overlap, or extruded from a 2D
triangulation, because trimesh's boolean union needs manifold3d (not a dependency).
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from quadpush.objects.ranges import parse_range

Params = Mapping[str, float]


def _box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> trimesh.Trimesh:
    lo_, hi_ = np.asarray(lo, float), np.asarray(hi, float)
    return trimesh.creation.box(extents=hi_ - lo_, transform=trimesh.transformations.translation_matrix((lo_ + hi_) / 2))


def recentre(mesh: trimesh.Trimesh) -> trimesh.Trimesh:
    """Translate so the bounding box is centred in xy and its bottom lies on z=0."""
    lo, hi = mesh.bounds
    mesh = mesh.copy()
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    return mesh


def chair(params: Params) -> trimesh.Trimesh:
    """Four legs, a seat whose top is at `seat_height`, a backrest rising from the seat's +y edge."""
    w, d = params["seat_width"], params["seat_depth"]
    top, seat_t = params["seat_height"], params["seat_thickness"]
    leg_t, back_h, back_t = params["leg_thickness"], params["back_height"], params["back_thickness"]
    under = top - seat_t
    if not (0 < under and 2 * leg_t < min(w, d) and back_t < d):
        raise ValueError(f"inconsistent chair parameters {dict(params)}")
    legs = [
        _box((x, y, 0.0), (x + leg_t, y + leg_t, under))
        for x in (-w / 2, w / 2 - leg_t)
        for y in (-d / 2, d / 2 - leg_t)
    ]
    seat = _box((-w / 2, -d / 2, under), (w / 2, d / 2, top))
    back = _box((-w / 2, d / 2 - back_t, top), (w / 2, d / 2, top + back_h))
    return recentre(trimesh.util.concatenate([*legs, seat, back]))


def _extrude(polygon: np.ndarray, triangles: np.ndarray, height: float) -> trimesh.Trimesh:
    return recentre(trimesh.creation.extrude_triangulation(polygon, triangles, height))


def l_block(params: Params) -> trimesh.Trimesh:
    """L-shaped prism: a `length` x `arm_width` bar along x with an arm along y to total `width`."""
    length, width, arm, height = params["length"], params["width"], params["arm_width"], params["height"]
    if not arm < min(length, width):
        raise ValueError(f"l_block arm_width {arm} must be below length {length} and width {width}")
    polygon = np.array([[0, 0], [length, 0], [length, arm], [arm, arm], [arm, width], [0, width]], float)
    triangles = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]])
    return _extrude(polygon, triangles, height)


def star_prism(params: Params) -> trimesh.Trimesh:
    """Prism over a star with `points` tips at `outer_radius`, notches at `inner_ratio` of it."""
    points, r_out, height = int(params["points"]), params["outer_radius"], params["height"]
    r_in = r_out * params["inner_ratio"]
    if points < 3 or not 0 < r_in < r_out:
        raise ValueError(f"inconsistent star_prism parameters {dict(params)}")
    angles = np.arange(2 * points) * math.pi / points
    radii = np.where(np.arange(2 * points) % 2 == 0, r_out, r_in)
    # The star is star-shaped about its centre (vertex 0), so a fan triangulates it.
    polygon = np.vstack([[0.0, 0.0], np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])])
    rim = np.arange(1, 2 * points + 1)
    triangles = np.column_stack([np.zeros_like(rim), rim, np.roll(rim, -1)])
    return _extrude(polygon, triangles, height)


SHAPES: dict[str, Callable[[Params], trimesh.Trimesh]] = {
    "chair": chair,
    "l_block": l_block,
    "star_prism": star_prism,
}


def build_shape(shape: str, params: Params) -> trimesh.Trimesh:
    if shape not in SHAPES:
        raise ValueError(f"unknown procedural shape {shape!r} (have {sorted(SHAPES)})")
    return SHAPES[shape](params)


def sample_shape_params(shape_cfg: Mapping[str, Any], rng: np.random.Generator) -> dict[str, float | int]:
    """One value per configured key, in the config's key order."""
    return {key: parse_range(key, value).sample(rng) for key, value in shape_cfg.items()}


def prototype_params(shape: str, shape_cfg: Mapping[str, Any], index: int, seed: int) -> dict[str, float | int]:
    """Parameters of prototype `index` of `shape`, fixed by (seed, shape, index)."""
    rng = np.random.default_rng([seed, zlib.crc32(shape.encode()), index])
    return sample_shape_params(shape_cfg, rng)


def load_user_mesh(path: str | Path, scale: float) -> trimesh.Trimesh:
    """An OBJ/STL scaled by `scale` and recentred; ValueError naming the file if unusable."""
    path = Path(path)
    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as err:  # trimesh raises many types for unreadable files
        raise ValueError(f"{path}: cannot load mesh ({err})") from err
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError(f"{path}: no triangles loaded")
    if not mesh.is_volume:
        raise ValueError(f"{path}: mesh does not enclose a volume (must be watertight and consistently wound)")
    mesh.apply_scale(scale)
    return recentre(mesh)
