"""Loading and validating config.yaml.

The JSON schema (workflow/schemas/config.schema.yaml) catches unknown keys, wrong types
and empty ranges (its custom keyword `increasing`); the check here catches robots
without object scaling. Every error names the dotted path of the offending key.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import jsonschema
import yaml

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


def validate_config(config: dict, schema_path: Path = SCHEMA_PATH) -> dict:
    """Check `config` against the schema and the range rules; return it unchanged."""
    schema = yaml.safe_load(schema_path.read_text())
    validator = Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        lines = [f"{_dotted(e.absolute_path)}: {e.message}" for e in errors]
        raise ConfigError("invalid config:\n  " + "\n  ".join(lines))
    missing = [r for r in config["robots"] if r not in config["objects"]["robot_scale"]]
    if missing:
        raise ConfigError(f"objects.robot_scale: no entry for robot(s) {', '.join(missing)}")
    return config


def load_config(path: str | Path) -> dict:
    """Read and validate a YAML config file."""
    path = Path(path)
    try:
        config = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read config: {exc}") from exc
    return validate_config(config)
