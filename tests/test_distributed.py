"""Distributed training (torchrun, gloo on the CPU): the same samples per iteration as one
process, distinct worlds per rank, identical parameters on every rank after the updates,
and only rank 0 checkpointing."""

import shutil
import socket
import subprocess
import sys
from pathlib import Path

import torch

WORKER = Path(__file__).with_name("distributed_worker.py")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_two_ranks_train_in_lockstep(tmp_path):
    torchrun = shutil.which("torchrun", path=str(Path(sys.executable).parent))
    cmd = [torchrun, "--nproc_per_node", "2", "--master_addr", "127.0.0.1", "--master_port", str(_free_port()),
           str(WORKER), str(tmp_path)]
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    ranks = [torch.load(tmp_path / f"rank{r}.pt") for r in (0, 1)]
    assert [r["num_envs"] for r in ranks] == [4, 4]  # 8 worlds per iteration in total, as one process
    assert not torch.equal(ranks[0]["first_obs"], ranks[1]["first_obs"])  # each rank its own worlds
    for name, value in ranks[0]["actor"].items():
        assert torch.equal(value, ranks[1]["actor"][name]), name
    assert sorted(p.name for p in (tmp_path / "log0").glob("model_*.pt")) == ["model_0.pt", "model_1.pt"]
    assert not list((tmp_path / "log1").glob("model_*.pt"))  # rank 1 never checkpoints
