"""Loading and validating config.yaml.

The JSON schema (workflow/schemas/config.schema.yaml) catches unknown keys and wrong
types; the checks here catch what a schema cannot say well: empty ranges and robots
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


def _numeric_pairs(node: Any, path: tuple[str, ...] = ()) -> Iterator[tuple[str, list]]:
    """Every [low, high] list in the config, with its dotted key."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _numeric_pairs(value, (*path, str(key)))
    elif (
        isinstance(node, list)
        and len(node) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in node)
    ):
        yield ".".join(path), node


def validate_config(config: dict, schema_path: Path = SCHEMA_PATH) -> dict:
    """Check `config` against the schema and the range rules; return it unchanged."""
    schema = yaml.safe_load(schema_path.read_text())
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        lines = [f"{_dotted(e.absolute_path)}: {e.message}" for e in errors]
        raise ConfigError("invalid config:\n  " + "\n  ".join(lines))
    for key, (low, high) in _numeric_pairs(config):
        if not low < high:
            raise ConfigError(f"{key}: empty range [{low}, {high}] (need low < high)")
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
