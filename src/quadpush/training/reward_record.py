"""A training run's reward, kept beside its checkpoints so that a resume cannot change it unseen.

Spot's teacher resumed on 2026-12-20 under config.yaml's new reading of the extrinsic term
(`extrinsic_yaw_length` 1.0 where its first 200 iterations had 0), and nothing said so; the
switch showed only in metrics.csv afterwards (docs/training_log.md, "Eleventh step").
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

log = logging.getLogger(__name__)

RECORD = "reward.json"


class RewardChangedError(ValueError):
    """A resumed run's configured reward differs from the one its checkpoints trained under."""


def reward_of(pushing_cfg: dict) -> dict:
    """What defines a pushing run's reward, by config path: Table II's weights and the
    constants of its terms."""
    return {**_by_path("pushing.reward_weights", pushing_cfg["reward_weights"]),
            **_by_path("pushing.reward_constants", pushing_cfg["reward_constants"])}


def walker_reward_of(walker_cfg: dict) -> dict:
    """What defines a walker run's reward, by config path: its term weights, the robot's
    overrides (`walker.robot_rewards`) merged in."""
    return _by_path("walker.rewards", walker_cfg["rewards"])


def _by_path(section: str, values: dict) -> dict:
    return {f"{section}.{name}": value for name, value in values.items()}


def check_reward(log_dir: str | Path, reward: dict) -> None:
    """Raise if `log_dir` holds a run recorded under another reward; record `reward` otherwise.

    A run whose checkpoints came without a record (copied in, or from before records were
    kept) is resumed with a warning, and the record written names today's reward."""
    path = Path(log_dir) / RECORD
    if path.exists():
        recorded = json.loads(path.read_text())
        changed = [f"{key}: {recorded.get(key)} -> {reward.get(key)}"
                   for key in sorted(set(recorded) | set(reward)) if recorded.get(key) != reward.get(key)]
        if changed:
            raise RewardChangedError(
                f"{path.parent} trained under another reward ({'; '.join(changed)}): set it back with "
                f"--set <key>=<recorded value>, or remove {path.parent} (or train into another --out) "
                "to start afresh")
        return
    if any(Path(log_dir).glob("model_*.pt")):
        log.warning("%s has checkpoints but no %s: the reward they trained under is not checked", log_dir, RECORD)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(reward, indent=1, sort_keys=True) + "\n")


def set_aside(log_dir: str | Path) -> Path:
    """Rename a run's folder out of the way (`<dir>.old-<n>`) so that training starts afresh."""
    log_dir = Path(log_dir)
    n = 1
    while (aside := log_dir.with_name(f"{log_dir.name}.old-{n}")).exists():
        n += 1
    log_dir.rename(aside)
    return aside


def guard_reward(log_dir: str | Path, reward: dict, restart: bool) -> None:
    """`check_reward`; with `restart` a run under another reward is set aside instead of refused."""
    try:
        check_reward(log_dir, reward)
    except RewardChangedError:
        if not restart:
            raise
        log.warning("%s trained under another reward: kept as %s, training afresh", log_dir, set_aside(log_dir))
        check_reward(log_dir, reward)
