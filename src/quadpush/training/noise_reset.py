"""Reopen a trained policy's exploration: a copy of its checkpoint with the action noise reset.

    python -m quadpush.training.noise_reset assets/pretrained/go1/teacher/checkpoint.pt \\
        DIR/train/model_790.pt --std 0.5

PPO shrinks the Gaussian action noise as it converges; Go1's shipped teacher ended with a
lateral-command noise of 0.011 m/s (docs/benchmarks.md, "Yaw drift"), so it no longer tries
the off-centre pushes that turn an object. The copy keeps the networks, the optimiser
state and the iteration; only `distribution.std_param` (the per-command standard deviation
of rsl-rl's scalar-std Gaussian) is set to `--std`. Name it `model_<iteration>.pt` in a
training folder, and `train-policy` resumes from it. A one-off edit, not a config key:
a run that resumed after a kill must keep the noise it had reached.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import torch

from quadpush.training.checkpoints import read_checkpoint

STD_KEY = "distribution.std_param"


def reset_action_noise(source: str | Path, target: str | Path, std: float) -> list[float]:
    """Write `source` with its action noise set to `std` to `target`; return the old noise."""
    if not std > 0.0:
        raise ValueError(f"--std must be > 0, got {std}")
    checkpoint = read_checkpoint(source)
    actor = checkpoint["actor_state_dict"]
    if STD_KEY not in actor:
        raise ValueError(f"{source}: no {STD_KEY} in its actor (not a scalar-std Gaussian policy)")
    before = actor[STD_KEY].tolist()
    actor[STD_KEY] = torch.full_like(actor[STD_KEY], std)
    Path(target).parent.mkdir(parents=True, exist_ok=True)
    torch.save(checkpoint, target)
    return before


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("source", help="an rsl-rl checkpoint (checkpoint.pt or model_<it>.pt)")
    parser.add_argument("target", help="where to write the copy")
    parser.add_argument("--std", type=float, default=0.5, help="the new standard deviation of every command")
    args = parser.parse_args(argv)
    before = reset_action_noise(args.source, args.target, args.std)
    print(f"{args.target}: action noise {[round(x, 4) for x in before]} -> {args.std}")


if __name__ == "__main__":
    main()
