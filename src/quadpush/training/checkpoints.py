"""Finding and loading the checkpoints rsl-rl-lib writes (`model_<iteration>.pt`)."""

from __future__ import annotations

import logging
import re
from pathlib import Path

import torch

log = logging.getLogger(__name__)
PATTERN = re.compile(r"model_(\d+)\.pt$")


class CheckpointError(RuntimeError):
    """A checkpoint file exists but cannot be read."""


def checkpoints_by_iteration(log_dir: str | Path) -> list[tuple[int, Path]]:
    """(iteration, path) of the checkpoints in `log_dir`, newest iteration first."""
    found = [(int(m.group(1)), p) for p in Path(log_dir).glob("model_*.pt") if (m := PATTERN.search(p.name))]
    return sorted(found, reverse=True)


def checkpoints(log_dir: str | Path) -> list[Path]:
    """Checkpoints in `log_dir`, newest iteration first."""
    return [p for _, p in checkpoints_by_iteration(log_dir)]


def read_checkpoint(path: str | Path) -> dict:
    """torch.load a checkpoint; CheckpointError naming the file if it is corrupt."""
    try:
        data = torch.load(path, weights_only=False, map_location="cpu")
    except Exception as exc:  # torch raises several types for truncated or garbled files
        raise CheckpointError(f"checkpoint {path} is corrupt or unreadable: {exc}") from exc
    if not isinstance(data, dict) or "iter" not in data:
        raise CheckpointError(f"checkpoint {path} is not an rsl-rl checkpoint (no 'iter')")
    return data


def latest_readable(log_dir: str | Path) -> Path | None:
    """Newest checkpoint that loads; corrupt ones are reported by name and skipped."""
    for path in checkpoints(log_dir):
        try:
            read_checkpoint(path)
        except CheckpointError as exc:
            log.error("%s; trying an older checkpoint", exc)
            continue
        return path
    return None
