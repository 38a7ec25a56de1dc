"""The slice of config each Snakemake rule receives as `params:`.

Snakemake reruns a job when its params change, and tracks nothing a script reads from
`snakemake.config`. Each function here returns only the keys one job reads, shaped like
the config section it comes from, so the package functions take it unchanged and an
edit elsewhere in config.yaml leaves the job alone.
"""

from __future__ import annotations

import hashlib
from functools import cache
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


def shipped_sources(config: dict, pretrained_root: str, stage: str, retrain: list[str]) -> tuple[list[str], list[str]]:
    """(robots that train `stage`, robots that use the `stage` shipped under `pretrained_root`)."""
    shipped = [r for r in config["robots"] if (Path(pretrained_root) / r / stage / "policy.pt").is_file()]
    use_shipped = [r for r in shipped if r not in set(retrain)]
    return [r for r in config["robots"] if r not in use_shipped], use_shipped


def pushing_params(config: dict, robot: str) -> dict:
    """What a pushing job reads: the pushing, walker and simulation sections, and the
    objects section sliced to this robot's ID training families."""
    objects = config["objects"]
    return {
        "pushing": {k: v for k, v in config["pushing"].items() if k != "retrain"},
        "walker": {k: config["walker"][k] for k in ("action_clip", "termination")},
        "simulation": config["simulation"],
        "objects": {
            "robot_scale": {robot: objects["robot_scale"][robot]},
            "episode": objects["episode"],
            "families": {f: {"id": objects["families"][f]["id"]} for f in PRIMITIVE_FAMILIES},
        },
    }


def evaluation_params(config: dict, robot: str) -> dict:
    """What an evaluation job's records depend on: never the success criteria (those are
    scored later), nor the Table II reward, which no record holds. So an edit to a reward
    weight or constant retrains what the workflow trains (and re-evaluates it, through its
    new policy file), but leaves the evaluations of shipped policies alone."""
    return {
        "simulation": config["simulation"],
        "pushing": {k: config["pushing"][k] for k in ("high_level_decimation", "episode_s", "termination")},
        "walker": {k: config["walker"][k] for k in ("action_clip", "termination")},
        "robot_scale": config["objects"]["robot_scale"][robot],
        "mcap_episodes": config["evaluation"]["mcap_episodes"],
    }


def scored_evaluation_params(config: dict, robot: str) -> dict:
    """`evaluation_params` with the Table II reward, for benchmarks and tests that read
    the reward an evaluation rollout earns (`PushingEnv` pays none without it)."""
    params = evaluation_params(config, robot)
    params["pushing"].update({k: config["pushing"][k] for k in ("reward_weights", "reward_constants")})
    return params


PACKAGE_ROOT = Path(__file__).resolve().parent
# The package code each stage runs, beyond its own script (which Snakemake tracks itself).
_SIMULATION = ("objects", "robots", "scene.py", "sim", "envs")
_EVALUATION = (*_SIMULATION, "evaluation/pushing_eval.py", "evaluation/mcap_log.py")
STAGE_CODE = {
    "objects": ("objects",),
    "walker": (*_SIMULATION, "training"),
    "walker_report": (*_SIMULATION, "training", "evaluation/walker_report.py"),
    "pushing": (*_SIMULATION, "training"),
    "evaluate": _EVALUATION,
    "table3": ("paper/table3.py", "paper/scoring.py", "evaluation/pushing_eval.py"),
    "figures": ("paper/figures.py", "paper/scoring.py", "paper/table3.py", "evaluation/pushing_eval.py",
                "objects/families.py"),
    "figure5": (*_EVALUATION, "paper/render.py", "paper/figures.py"),  # re-simulates an evaluation episode
    "archive": ("archive.py",),
}


@cache
def source_hash(stage: str) -> str:
    """SHA-256 over the package sources a stage runs, as a rule param: Snakemake tracks a
    script's own file but not the modules it imports, so an edit there reruns the stage."""
    digest = hashlib.sha256()
    for part in STAGE_CODE[stage]:
        path = PACKAGE_ROOT / part
        for source in sorted(path.rglob("*.py")) if path.is_dir() else [path]:
            digest.update(source.relative_to(PACKAGE_ROOT).as_posix().encode())
            digest.update(source.read_bytes())
    return digest.hexdigest()[:16]
