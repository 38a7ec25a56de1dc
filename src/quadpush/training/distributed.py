"""Several training processes (torchrun), one per GPU, gradients all-reduced by rsl-rl-lib.

    torchrun --nproc_per_node 4 -m quadpush.cli train-walker go1 --out results/walkers/go1 \\
        --set simulation.backend=warp --set simulation.device=cuda

Each rank simulates `num_envs / world_size` worlds of its own on cuda:LOCAL_RANK with a
seed of its own, so an iteration holds as many samples as a single-process run; rank 0
alone logs, checkpoints and exports. On CUDA rsl-rl sets up NCCL itself; on the CPU
(tests, laptops) `Runner` sets up gloo instead, which rsl-rl does not offer.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass

import torch
from rsl_rl.runners import OnPolicyRunner


@dataclass(frozen=True)
class Rank:
    rank: int
    local_rank: int
    world_size: int

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    def device(self, configured: str) -> str:
        """cuda:LOCAL_RANK for a CUDA run, else the configured device."""
        return f"cuda:{self.local_rank}" if configured.startswith("cuda") and self.world_size > 1 else configured

    def share(self, num_envs: int) -> int:
        if num_envs % self.world_size:
            raise ValueError(f"num_envs {num_envs} is not divisible by the {self.world_size} processes")
        return num_envs // self.world_size

    def seed(self, seed: int) -> int:
        return seed + 1000 * self.rank


def torchrun_command(processes: int) -> list[str]:
    """The start of a command line that runs `processes` ranks on this host (append `-m
    module args`); `--standalone` picks a free port, so several launches do not collide."""
    return [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", str(processes)]


def current_rank() -> Rank:
    """This process's place in a torchrun launch (rank 0 of 1 without one)."""
    return Rank(int(os.getenv("RANK", "0")), int(os.getenv("LOCAL_RANK", "0")), int(os.getenv("WORLD_SIZE", "1")))


class Runner(OnPolicyRunner):
    """OnPolicyRunner that also trains distributed on the CPU, over gloo."""

    def _configure_multi_gpu(self) -> None:
        rank = current_rank()
        if rank.world_size == 1 or str(self.device).startswith("cuda"):
            super()._configure_multi_gpu()
            return
        self.gpu_world_size, self.is_distributed = rank.world_size, True
        self.gpu_local_rank, self.gpu_global_rank = rank.local_rank, rank.rank
        self.cfg["multi_gpu"] = {"global_rank": rank.rank, "local_rank": rank.local_rank,
                                 "world_size": rank.world_size}
        if not torch.distributed.is_initialized():
            torch.distributed.init_process_group(backend="gloo", rank=rank.rank, world_size=rank.world_size)


def broadcast_from_main(flag: bool) -> bool:
    """Rank 0's `flag`, on every rank of a distributed run (the flag itself otherwise)."""
    value = torch.tensor([flag], dtype=torch.int32)
    if torch.distributed.is_available() and torch.distributed.is_initialized():
        if torch.distributed.get_backend() == "nccl":
            value = value.cuda()
        torch.distributed.broadcast(value, src=0)
    return bool(value.item())


def on_main_first(step: Callable[[], None]) -> None:
    """Run `step` on rank 0 while the other ranks wait for it; if it raises, every rank stops
    (rank 0 with its error), so that no rank is left waiting in a collective."""
    error = None
    if current_rank().is_main:
        try:
            step()
        except Exception as raised:  # re-raised below, once the other ranks know
            error = raised
    if broadcast_from_main(error is not None):
        raise error or RuntimeError("rank 0 stopped before training; its log says why")
