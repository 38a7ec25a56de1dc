"""Exported TorchScript archives without the exporting machine's source paths.

`torch.jit.save` writes, beside each module's code, a `.debug_pkl` record of source
ranges that names every source file by its absolute path on the machine that exported
it (the virtual environment's site-packages, the checkout). Loading and running a policy
never reads those records; they only add source lines to TorchScript error messages.
Shipped policies must not carry the paths of the machine they were trained on.
"""

from __future__ import annotations

from pathlib import Path

import torch


def drop_debug_records(path: str | Path) -> int:
    """Rewrite the TorchScript archive at `path` without its `.debug_pkl` records, through
    torch's own archive reader and writer (which keep the record alignment); returns how
    many were dropped."""
    reader = torch._C.PyTorchFileReader(str(path))
    names = reader.get_all_records()
    kept = {name: reader.get_record(name) for name in names if not name.endswith(".debug_pkl")}
    del reader
    writer = torch._C.PyTorchFileWriter(str(path))
    for name, data in kept.items():
        writer.write_record(name, data, len(data))
    writer.write_end_of_file()
    return len(names) - len(kept)
