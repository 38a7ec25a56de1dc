"""Loading and validating config.yaml.

The JSON schema (workflow/schemas/config.schema.yaml) catches unknown keys, wrong types
and empty ranges (its custom keyword `increasing`); the checks here catch numbers that
are not finite (YAML's .nan and .inf pass as numbers), robots without object scaling and
object ranges the samplers refuse (an OOD range that does not extend beyond its ID
range), so that a dry run stops on them rather than the job that samples. Every error
names the dotted path of the offending key.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from quadpush.objects.families import PRIMITIVE_SUITES, UNSEEN_SUITE, sampling_spec, suite_families

SCHEMA_PATH = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """A config value is missing, misspelt, of the wrong type or out of range."""


def _dotted(path: Iterator[Any]) -> str:
    return ".".join(str(p) for p in path) or "<root>"


def _increasing(validator, enabled, instance, schema) -> Iterator[jsonschema.ValidationError]:
    """Custom schema keyword of [low, high] ranges: low < high."""
    if enabled and isinstance(instance, list) and len(instance) == 2 and not instance[0] < instance[1]:
        yield jsonschema.ValidationError(f"empty range [{instance[0]}, {instance[1]}] (need low < high)")


Validator = jsonschema.validators.extend(jsonschema.Draft202012Validator, {"increasing": _increasing})


def _non_finite(node: Any, path: tuple = ()) -> Iterator[str]:
    """Dotted paths of the NaN and infinite numbers in `node`."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _non_finite(value, (*path, key))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from _non_finite(value, (*path, index))
    elif isinstance(node, float) and not math.isfinite(node):
        yield f"{_dotted(iter(path))}: {node} is not a finite number"


def _sampler_errors(objects: dict, robot: str) -> Iterator[str]:
    """What the object samplers would refuse, for every suite and family (the robot only
    scales ranges the samplers have accepted)."""
    for suite in (*PRIMITIVE_SUITES, UNSEEN_SUITE):
        for family in suite_families(objects, suite):
            try:
                sampling_spec(objects, family, suite, robot)
            except ValueError as exc:
                yield f"objects, {suite} suite, {family}: {exc}"


def validate_config(config: dict, schema_path: Path = SCHEMA_PATH) -> dict:
    """Check `config` against the schema and the range rules; return it unchanged."""
    schema = yaml.safe_load(schema_path.read_text())
    validator = Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    lines = [f"{_dotted(e.absolute_path)}: {e.message}" for e in errors] + list(_non_finite(config))
    if lines:
        raise ConfigError("invalid config:\n  " + "\n  ".join(lines))
    missing = [r for r in config["robots"] if r not in config["objects"]["robot_scale"]]
    if missing:
        raise ConfigError(f"objects.robot_scale: no entry for robot(s) {', '.join(missing)}")
    refused = list(_sampler_errors(config["objects"], config["robots"][0]))
    if refused:
        raise ConfigError("invalid object ranges:\n  " + "\n  ".join(refused))
    return config


def load_config(path: str | Path) -> dict:
    """Read and validate a YAML config file."""
    path = Path(path)
    try:
        config = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read config: {exc}") from exc
    return validate_config(config)
