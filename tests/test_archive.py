"""Reviewer archive: a clean archive verifies; tampering and truncation are named."""

from __future__ import annotations

import os
import tarfile
from pathlib import Path

import numpy as np
import pytest

from quadpush.archive import ArchiveError, build_archive, verify_archive
from quadpush.evaluation.pushing_eval import write_records
from quadpush.paper.table3 import make_table3
from snakemake_helpers import read_repo_config

CELL = ["go1", "teacher", "id", "cuboid"]


@pytest.fixture()
def archive(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = read_repo_config()
    cell_dir = Path("results/eval/go1/teacher/id/cuboid")
    cell_dir.mkdir(parents=True)
    errors = np.array([0.05, 0.12, 0.5, 0.08])
    records = [{"index": i, "final_position_error": float(e), "final_yaw_error": 0.05, "fell": False,
                "early_termination": False, "steps": 200, "episode_s": 20.0} for i, e in enumerate(errors)]
    write_records(records, cell_dir / "records.csv")
    traces = np.stack([np.full((200,), e) for e in errors])[:, :, None].repeat(2, axis=2).astype(np.float32)
    traces[:, :, 1] = 0.05
    np.savez_compressed(cell_dir / "traces.npz", errors=traces, dt=0.1)
    Path("paper").mkdir()
    make_table3([CELL], [str(cell_dir / "records.csv")], [str(cell_dir / "traces.npz")], config["evaluation"],
                config["objects"], "paper/table3.md", "paper/table3.tex", "paper/table3.csv")
    files = [*cell_dir.iterdir(), *Path("paper").iterdir()]
    out = tmp_path / "artifacts.tar.gz"
    build_archive(files, config, [CELL], "summary", out)
    return out


def test_clean_archive_verifies(archive):
    assert verify_archive(archive) == []


def _rewrite(archive: Path, name: str, data: bytes, rehash: bool = False) -> None:
    """Replace one member; with `rehash`, its manifest line too (a consistent forgery)."""
    from quadpush.archive import MANIFEST, sha256

    root = archive.parent / "unpacked"
    with tarfile.open(archive) as tar:
        tar.extractall(root, filter="data")
    (root / name).write_bytes(data)
    if rehash:
        manifest = root / MANIFEST
        lines = [f"{sha256(root / name)}  {name}" if line.endswith(f"  {name}") else line
                 for line in manifest.read_text().splitlines()]
        manifest.write_text("\n".join(lines) + "\n")
    with tarfile.open(archive, "w:gz") as tar:
        for path in sorted(root.rglob("*")):
            if path.is_file():
                tar.add(path, arcname=path.relative_to(root).as_posix())


def test_tampered_file_is_named(archive):
    _rewrite(archive, "paper/table3.csv", b"robot,policy\n")
    problems = verify_archive(archive)
    assert problems == ["paper/table3.csv: SHA-256 differs from the manifest"]


def test_table_that_does_not_follow_from_the_records_is_reported(archive):
    with tarfile.open(archive) as tar:
        table = tar.extractfile("paper/table3.csv").read().decode()
    assert ",4,3,75.00," in table
    _rewrite(archive, "paper/table3.csv", table.replace(",4,3,75.00,", ",4,4,100.00,").encode(), rehash=True)
    problems = verify_archive(archive)
    assert problems and all(p.startswith("paper/table3.csv row") for p in problems)


def test_an_emptied_manifest_names_what_table3_is_recomputed_from(archive):
    _rewrite(archive, "MANIFEST.sha256", b"")
    assert verify_archive(archive) == [f"{name}: not in the manifest" for name in
                                       ("config.resolved.yaml", "cells.json", "paper/table3.csv")]


def test_an_archived_config_the_table_cannot_read_is_reported(archive):
    _rewrite(archive, "config.resolved.yaml", b"robots: [go1]\n", rehash=True)
    assert verify_archive(archive) == ["cannot recompute Table III from the archive: KeyError: 'evaluation'"]


def test_truncated_archive_is_named(archive):
    size = os.path.getsize(archive)
    with open(archive, "r+b") as f:
        f.truncate(size // 2)
    with pytest.raises(ArchiveError, match="artifacts.tar.gz"):
        verify_archive(archive)
