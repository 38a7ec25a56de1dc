"""Which families each suite holds, and how each parameter of a (family, suite, robot) is sampled.

Config ranges are for the Go1; `robot_scale` maps them to other robots: sizes scale by
`size_scale`, masses by `mass_scale`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from quadpush.objects.ranges import Sampler, outside, parse_range

PRIMITIVE_FAMILIES = ("cuboid", "cylinder")
PRIMITIVE_SUITES = ("id", "ood_geometry", "ood_physics")
UNSEEN_SUITE = "unseen"
SUITES = (*PRIMITIVE_SUITES, UNSEEN_SUITE)

GEOMETRY_KEYS = {"cuboid": ("size_x", "size_y", "size_z"), "cylinder": ("radius", "height")}
PHYSICS_KEYS = ("mass", "friction")
COM_KEY = "com_offset"
# Lengths [m] that scale with the robot's size_scale.
SIZE_KEYS = frozenset({"size_x", "size_y", "size_z", "radius", "height", COM_KEY})
MASS_KEYS = frozenset({"mass"})


def robot_scales(objects_cfg: Mapping[str, Any], robot: str) -> tuple[float, float]:
    """(size_scale, mass_scale) of `robot`."""
    scales = objects_cfg["robot_scale"]
    if robot not in scales:
        raise ValueError(f"robot {robot!r} has no objects.robot_scale entry (have {sorted(scales)})")
    return float(scales[robot]["size_scale"]), float(scales[robot]["mass_scale"])


def unseen_families(objects_cfg: Mapping[str, Any]) -> list[str]:
    """Procedural shape names (sorted), then user mesh names (sorted)."""
    unseen = objects_cfg["unseen"]
    shapes, meshes = sorted(unseen["shapes"]), sorted(unseen["meshes"])
    clash = set(shapes) & set(meshes)
    if clash:
        raise ValueError(f"objects.unseen.meshes reuse procedural shape names: {sorted(clash)}")
    return shapes + meshes


def suite_families(objects_cfg: Mapping[str, Any], suite: str) -> list[str]:
    if suite in PRIMITIVE_SUITES:
        return list(PRIMITIVE_FAMILIES)
    if suite == UNSEEN_SUITE:
        return unseen_families(objects_cfg)
    raise ValueError(f"unknown suite {suite!r} (have {SUITES})")


def prototype_ids(objects_cfg: Mapping[str, Any], family: str) -> list[str]:
    """Prototype ids `<family>_<k>`, k < prototypes_per_shape, of an unseen family.

    User meshes get as many prototypes as shapes (identical ones, CoACD being seeded),
    so every unseen family has the same layout.
    """
    if family not in unseen_families(objects_cfg):
        raise ValueError(f"{family!r} is not an unseen family (have {unseen_families(objects_cfg)})")
    return [f"{family}_{k}" for k in range(int(objects_cfg["unseen"]["prototypes_per_shape"]))]


def _scale(key: str, sampler: Sampler, size_scale: float, mass_scale: float) -> Sampler:
    if key in SIZE_KEYS:
        return sampler.scaled(size_scale)
    if key in MASS_KEYS:
        return sampler.scaled(mass_scale)
    return sampler


def _primitive_spec(objects_cfg: Mapping[str, Any], family: str, suite: str) -> dict[str, Sampler]:
    if family not in objects_cfg["families"]:
        raise ValueError(f"objects.families lacks {family!r}")
    cfg = objects_cfg["families"][family]
    required = (*GEOMETRY_KEYS[family], *PHYSICS_KEYS, COM_KEY)
    missing = [k for k in required if k not in cfg["id"]]
    if missing:
        raise ValueError(f"objects.families.{family}.id lacks {missing}")
    spec: dict[str, Sampler] = {k: parse_range(f"{family}.id.{k}", cfg["id"][k]) for k in required}
    if suite == "id":
        return spec
    ood_keys = GEOMETRY_KEYS[family] if suite == "ood_geometry" else PHYSICS_KEYS
    ood = cfg.get(suite, {})
    if set(ood) != set(ood_keys):
        raise ValueError(f"objects.families.{family}.{suite} must set exactly {list(ood_keys)}, got {sorted(ood)}")
    for k in ood_keys:
        name = f"{family}.{suite}.{k}"
        spec[k] = outside(name, parse_range(name, ood[k]), spec[k])
    return spec


def _unseen_spec(objects_cfg: Mapping[str, Any]) -> dict[str, Sampler]:
    unseen = objects_cfg["unseen"]
    return {k: parse_range(f"unseen.{k}", unseen[k]) for k in (*PHYSICS_KEYS, COM_KEY)}


def sampling_spec(objects_cfg: Mapping[str, Any], family: str, suite: str, robot: str) -> dict[str, Sampler]:
    """Per-key sampler of (family, suite, robot), already scaled to the robot.

    Primitive families: `id` ranges, with the geometry keys (ood_geometry) or mass and
    friction (ood_physics) drawn outside the ID range. Unseen families: mass, friction
    and optional com_offset from `objects.unseen`.
    """
    if family not in suite_families(objects_cfg, suite):
        raise ValueError(f"family {family!r} is not in suite {suite!r}")
    size_scale, mass_scale = robot_scales(objects_cfg, robot)
    spec = _unseen_spec(objects_cfg) if suite == UNSEEN_SUITE else _primitive_spec(objects_cfg, family, suite)
    return {k: _scale(k, s, size_scale, mass_scale) for k, s in spec.items()}
