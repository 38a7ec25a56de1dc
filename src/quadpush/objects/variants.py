"""Variant tables: one row per evaluation episode, sampled deterministically and stored as CSV.

Each row fixes the object (kind, size, mass, friction, CoM offset) and the episode's
initial conditions in the object's frame at reset: the object sits at the origin with
yaw `yaw`, the robot base at (robot_x, robot_y) with heading `robot_yaw`, the goal at
(goal_x, goal_y) with yaw `goal_yaw`.
"""

from __future__ import annotations

import csv
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import astuple, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from quadpush.objects.families import (
    COM_KEY,
    SUITES,
    UNSEEN_SUITE,
    prototype_ids,
    robot_scales,
    sampling_spec,
)
from quadpush.objects.ranges import Range, Sampler, parse_range

KINDS = ("box", "cylinder", "mesh")
_KIND_FIELDS = {
    "box": ("hx", "hy", "hz"),
    "cylinder": ("radius", "half_height"),
    "mesh": ("scale",),
}


@dataclass(frozen=True)
class ObjectVariant:
    """One episode. Size fields of other kinds are 0 (and `prototype` empty unless a mesh)."""

    robot: str
    suite: str
    family: str
    index: int
    seed: int  # per-episode seed for whatever the episode randomises beyond this row
    kind: str
    hx: float
    hy: float
    hz: float
    radius: float
    half_height: float
    prototype: str
    scale: float
    mass: float
    friction: float
    cx: float
    cy: float
    cz: float
    yaw: float
    robot_x: float
    robot_y: float
    robot_yaw: float
    goal_x: float
    goal_y: float
    goal_yaw: float

    def __post_init__(self) -> None:
        if self.suite not in SUITES:
            raise ValueError(f"suite {self.suite!r} not in {SUITES}")
        if self.kind not in KINDS:
            raise ValueError(f"kind {self.kind!r} not in {KINDS}")
        used = _KIND_FIELDS[self.kind]
        for name in ("hx", "hy", "hz", "radius", "half_height", "scale"):
            value = getattr(self, name)
            if (name in used) != (value != 0.0) or not math.isfinite(value) or value < 0.0:
                rule = "> 0" if name in used else "0"
                raise ValueError(f"{self.kind} row {self.index}: {name} = {value}, must be {rule}")
        if (self.kind == "mesh") != bool(self.prototype):
            raise ValueError(f"row {self.index}: prototype {self.prototype!r} is for mesh rows only, and required there")
        if not (self.mass > 0.0 and self.friction > 0.0):
            raise ValueError(f"row {self.index}: mass {self.mass} and friction {self.friction} must be > 0")


COLUMNS = tuple(f.name for f in fields(ObjectVariant))
_PARSERS = {f.name: {"str": str, "int": int, "float": float}[f.type] for f in fields(ObjectVariant)}


def _wrap(angle: float) -> float:
    """Angle in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _row_rng(seed: int, robot: str, suite: str, family: str, index: int) -> np.random.Generator:
    """Independent stream per row, so a table's first k rows do not depend on its length."""
    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    key = zlib.crc32(f"{robot}/{suite}/{family}".encode())
    return np.random.default_rng([seed, key, index])


def _object_fields(
    family: str, spec: Mapping[str, Sampler], protos: Sequence[str], size_scale: float, rng: np.random.Generator
) -> dict[str, Any]:
    sizes = dict(hx=0.0, hy=0.0, hz=0.0, radius=0.0, half_height=0.0, prototype="", scale=0.0)
    if family == "cuboid":
        kind = "box"
        sizes.update(hx=spec["size_x"].sample(rng) / 2, hy=spec["size_y"].sample(rng) / 2,
                     hz=spec["size_z"].sample(rng) / 2)
    elif family == "cylinder":
        kind = "cylinder"
        sizes.update(radius=spec["radius"].sample(rng), half_height=spec["height"].sample(rng) / 2)
    else:
        kind = "mesh"
        sizes.update(prototype=protos[int(rng.integers(len(protos)))], scale=size_scale)
    mass, friction = spec["mass"].sample(rng), spec["friction"].sample(rng)
    com = [spec[COM_KEY].sample(rng) for _ in range(3)]
    return dict(kind=kind, **sizes, mass=mass, friction=friction, cx=com[0], cy=com[1], cz=com[2])


def _episode_spec(episode_cfg: Mapping[str, Any], size_scale: float) -> dict[str, Range]:
    heading_noise = float(episode_cfg["robot_heading_noise"])
    if heading_noise < 0.0:
        raise ValueError(f"episode.robot_heading_noise must be >= 0, got {heading_noise}")
    return dict(
        robot_distance=parse_range("episode.robot_distance", episode_cfg["robot_distance"]).scaled(size_scale),
        goal_distance=parse_range("episode.goal_distance", episode_cfg["goal_distance"]).scaled(size_scale),
        goal_yaw_offset=parse_range("episode.goal_yaw_offset", episode_cfg["goal_yaw_offset"]),
        # A closed interval that may be a point (no noise), so not built with parse_range.
        heading_noise=Range(-heading_noise, heading_noise),
    )


def _footprint(obj: Mapping[str, Any], footprints: Mapping[str, float]) -> float:
    """Radius of the object's horizontal bounding circle."""
    if obj["kind"] == "box":
        return math.hypot(obj["hx"], obj["hy"])
    if obj["kind"] == "cylinder":
        return obj["radius"]
    if obj["prototype"] not in footprints:
        raise ValueError(f"no footprint radius given for prototype {obj['prototype']!r}")
    return footprints[obj["prototype"]] * obj["scale"]


def _episode_fields(spec: Mapping[str, Range], footprint: float, rng: np.random.Generator) -> dict[str, float]:
    """Initial conditions; the robot base starts `robot_distance` outside the footprint circle."""
    yaw = float(rng.uniform(-math.pi, math.pi))
    d = footprint + spec["robot_distance"].sample(rng)
    bearing = float(rng.uniform(-math.pi, math.pi))
    # The robot faces the object (bearing + pi), perturbed.
    robot_yaw = _wrap(bearing + math.pi + spec["heading_noise"].sample(rng))
    g, direction = spec["goal_distance"].sample(rng), float(rng.uniform(-math.pi, math.pi))
    return dict(
        yaw=yaw,
        robot_x=d * math.cos(bearing), robot_y=d * math.sin(bearing), robot_yaw=robot_yaw,
        goal_x=g * math.cos(direction), goal_y=g * math.sin(direction),
        goal_yaw=_wrap(yaw + spec["goal_yaw_offset"].sample(rng)),
    )


def sample_variant_table(
    objects_cfg: Mapping[str, Any],
    robot: str,
    suite: str,
    family: str,
    n: int,
    seed: int,
    footprints: Mapping[str, float] | None = None,
) -> list[ObjectVariant]:
    """`n` episodes of (robot, suite, family); identical for identical arguments.

    `footprints` maps each prototype id of an unseen family to its footprint radius at
    scale 1 (Prototype.footprint_radius), so the robot starts clear of the object.
    """
    if n < 1:
        raise ValueError(f"a variant table needs n >= 1 rows, got {n}")
    spec = sampling_spec(objects_cfg, family, suite, robot)
    size_scale, _ = robot_scales(objects_cfg, robot)
    protos = prototype_ids(objects_cfg, family) if suite == UNSEEN_SUITE else []
    episode_spec = _episode_spec(objects_cfg["episode"], size_scale)
    rows = []
    for index in range(n):
        rng = _row_rng(seed, robot, suite, family, index)
        row_seed = int(rng.integers(2**31))
        obj = _object_fields(family, spec, protos, size_scale, rng)
        episode = _episode_fields(episode_spec, _footprint(obj, footprints or {}), rng)
        rows.append(ObjectVariant(robot=robot, suite=suite, family=family, index=index, seed=row_seed,
                                  **obj, **episode))
    return rows


def write_variant_table(rows: Sequence[ObjectVariant], path: str | Path) -> None:
    """CSV with a header of `COLUMNS`; floats as repr, so reading back is exact."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        writer.writerows(astuple(row) for row in rows)


def read_variant_table(path: str | Path) -> list[ObjectVariant]:
    """Rows of a table written by `write_variant_table`; ValueError naming the file if malformed."""
    path = Path(path)
    with path.open(newline="") as f:
        reader = csv.reader(f)
        header = tuple(next(reader, ()))
        if header != COLUMNS:
            raise ValueError(f"{path}: columns {list(header)} differ from {list(COLUMNS)}")
        rows = []
        for line, values in enumerate(reader, start=2):
            if len(values) != len(COLUMNS):
                raise ValueError(f"{path}:{line}: {len(values)} fields, expected {len(COLUMNS)}")
            try:
                rows.append(ObjectVariant(**{c: _PARSERS[c](v) for c, v in zip(COLUMNS, values)}))
            except ValueError as err:
                raise ValueError(f"{path}:{line}: {err}") from err
    if not rows:
        raise ValueError(f"{path}: variant table has no rows")
    return rows
