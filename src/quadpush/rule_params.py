"""The slice of config each Snakemake rule receives as `params:`.

Snakemake reruns a job when its params change, and tracks nothing a script reads from
`snakemake.config`. Each function here returns only the keys one job reads, shaped like
the config section it comes from, so the package functions take it unchanged and an
edit elsewhere in config.yaml leaves the job alone.
"""

from __future__ import annotations

from pathlib import Path

from quadpush.objects.families import PRIMITIVE_FAMILIES, UNSEEN_SUITE
from quadpush.objects.families import unseen_families as _unseen_families


def unseen_families(config: dict) -> list[str]:
    """Names of the unseen objects: procedural shapes, then user meshes."""
    return _unseen_families(config["objects"])


def prototype_params(config: dict, shape: str) -> dict:
    """What one prototype of `shape` depends on: its dimension ranges or its mesh file."""
    unseen = config["objects"]["unseen"]
    if shape in unseen["shapes"]:
        return {"kind": "procedural", "ranges": unseen["shapes"][shape], "seed": config["simulation"]["seed"]}
    if shape in unseen["meshes"]:
        entry = unseen["meshes"][shape]
        return {"kind": "mesh", "path": entry["path"], "scale": entry.get("scale", 1.0)}
    raise ValueError(f"objects.unseen: no shape or mesh named {shape!r}")


def prototype_mesh_input(config: dict, shape: str) -> list[str]:
    """The user mesh file a prototype reads, so editing the file reruns it."""
    entry = config["objects"]["unseen"]["meshes"].get(shape)
    return [entry["path"]] if entry else []


def prototype_paths(config: dict, shape: str, results: str) -> list[str]:
    """Every prototype file of one unseen shape."""
    count = config["objects"]["unseen"]["prototypes_per_shape"]
    return [f"{results}/objects/prototypes/{shape}/{k}.json" for k in range(count)]


def table_prototypes(config: dict, suite: str, family: str, results: str) -> list[str]:
    """Prototypes a variant table refers to (none for cuboids and cylinders)."""
    return prototype_paths(config, family, results) if suite == UNSEEN_SUITE else []


def variant_params(config: dict, robot: str, suite: str, family: str) -> dict:
    """The part of config.objects that one (robot, suite, family) table samples from."""
    objects = config["objects"]
    sliced = {
        "variants_per_suite": objects["variants_per_suite"],
        "robot_scale": {robot: objects["robot_scale"][robot]},
        "episode": objects["episode"],
    }
    if family in PRIMITIVE_FAMILIES:
        ranges = objects["families"][family]
        sliced["families"] = {family: {"id": ranges["id"], suite: ranges[suite]}}
        return sliced
    unseen = objects["unseen"]
    sliced["unseen"] = {
        "prototypes_per_shape": unseen["prototypes_per_shape"],
        "mass": unseen["mass"],
        "friction": unseen["friction"],
        "com_offset": unseen["com_offset"],
        "shapes": {k: v for k, v in unseen["shapes"].items() if k == family},
        "meshes": {k: v for k, v in unseen["meshes"].items() if k == family},
    }
    return sliced


def walker_params(config: dict, robot: str) -> dict:
    """config.walker for one robot: its reward overrides merged in, other robots' dropped."""
    walker = {k: v for k, v in config["walker"].items() if k not in ("robot_rewards", "retrain", "report")}
    walker["rewards"] = {**walker["rewards"], **config["walker"]["robot_rewards"].get(robot, {})}
    return walker


def walker_sources(config: dict, pretrained_root: str) -> tuple[list[str], list[str]]:
    """(robots whose walker is trained, robots whose shipped walker is used)."""
    shipped = [r for r in config["robots"] if (Path(pretrained_root) / r / "walker" / "policy.pt").is_file()]
    retrain = set(config["walker"]["retrain"])
    use_shipped = [r for r in shipped if r not in retrain]
    return [r for r in config["robots"] if r not in use_shipped], use_shipped
