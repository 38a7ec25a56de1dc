"""Exported policies carry no source path of the machine that exported them."""

from __future__ import annotations

import zipfile

import torch

from quadpush.training.torchscript_files import drop_debug_records


def _records_naming(path, text: str) -> list[str]:
    with zipfile.ZipFile(path) as archive:
        return [name for name in archive.namelist() if text.encode() in archive.read(name)]


def test_dropping_debug_records_removes_the_source_paths_and_keeps_the_module(tmp_path):
    torch.manual_seed(0)
    module = torch.jit.script(torch.nn.Sequential(torch.nn.Linear(3, 4), torch.nn.ELU(), torch.nn.Linear(4, 2)))
    path = tmp_path / "policy.pt"
    module.save(str(path))
    torch_dir = str(torch.__file__).rsplit("/", 1)[0]
    assert _records_naming(path, torch_dir)  # torch.jit.save names torch's own source files
    assert drop_debug_records(path) > 0
    assert _records_naming(path, torch_dir) == []
    assert not [name for name in zipfile.ZipFile(path).namelist() if name.endswith(".debug_pkl")]
    loaded = torch.jit.load(str(path))
    x = torch.randn(5, 3)
    assert torch.equal(loaded(x), module(x))
    assert loaded.code == module.code
