"""The reviewer archive: every checkpoint, record, log and paper output, with provenance
and a SHA-256 manifest, and its verification.

    quadpush verify results/archive/quadpush-artifacts.tar.gz

Verification checks every file against the manifest, then recomputes Table III from the
archived evaluation records and traces under the archived config's criteria and compares
it with the archived paper/table3.csv.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import platform
import subprocess
import sys
import tarfile
import tempfile
from collections.abc import Iterable
from importlib import metadata
from pathlib import Path

import yaml

from quadpush.numerics import cpu_description

MANIFEST = "MANIFEST.sha256"
PROVENANCE = "provenance.json"
RESOLVED_CONFIG = "config.resolved.yaml"
CELLS = "cells.json"
REQUIRED = (RESOLVED_CONFIG, CELLS, "paper/table3.csv")  # what verification recomputes Table III from


class ArchiveError(RuntimeError):
    """An archive that is unreadable, incomplete or does not match its manifest."""


def sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def provenance(detailed_summary: str) -> dict:
    """Git commit and dirty flag, exact package versions, machine and CPU, Snakemake's summary."""
    return {
        "git_commit": _git("rev-parse", "HEAD"),
        "git_dirty": _git("status", "--porcelain", "--untracked-files=no") not in ("", "unknown"),
        "python": sys.version,
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor(),
        "cpu": cpu_description(),  # outcomes depend on the CPU's kernels: quadpush.numerics
        "packages": sorted(f"{d.metadata['Name']}=={d.version}" for d in metadata.distributions()),
        "snakemake_detailed_summary": detailed_summary,
    }


def build_archive(files: Iterable[str | Path], config: dict, cells: list, detailed_summary: str,
                  out: str | Path) -> int:
    """Pack `files` (paths relative to the working directory), the resolved config, the
    evaluation cell list and provenance into `out` (tar.gz) with a manifest; returns the
    number of files."""
    extra = {
        RESOLVED_CONFIG: yaml.safe_dump(config, sort_keys=False).encode(),
        CELLS: json.dumps(cells, indent=1).encode(),
        PROVENANCE: json.dumps(provenance(detailed_summary), indent=1).encode(),
    }
    paths = sorted({Path(f) for f in files})
    lines = [f"{sha256(p)}  {p.as_posix()}" for p in paths]
    lines += [f"{hashlib.sha256(data).hexdigest()}  {name}" for name, data in extra.items()]
    extra[MANIFEST] = ("\n".join(lines) + "\n").encode()
    with tarfile.open(out, "w:gz") as tar:
        for p in paths:
            tar.add(p, arcname=p.as_posix())
        for name, data in extra.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return len(paths) + len(extra)


def _extract(archive: Path, into: Path) -> None:
    try:
        with tarfile.open(archive, "r:gz") as tar:
            tar.extractall(into, filter="data")
    except (OSError, tarfile.TarError, EOFError) as exc:
        raise ArchiveError(f"{archive}: cannot read archive: {exc}") from exc


def _check_manifest(root: Path) -> list[str]:
    manifest = root / MANIFEST
    if not manifest.is_file():
        return [f"{MANIFEST} is missing"]
    problems, listed = [], set()
    for line in manifest.read_text().splitlines():
        digest, _, name = line.partition("  ")
        listed.add(name)
        path = root / name
        if not path.is_file():
            problems.append(f"{name}: listed in the manifest but missing")
        elif sha256(path) != digest:
            problems.append(f"{name}: SHA-256 differs from the manifest")
    # What Table III is recomputed from must be there, and checked.
    problems += [f"{name}: not in the manifest" for name in REQUIRED if name not in listed]
    return problems


def _recompute_table(root: Path, scratch: Path) -> list[str]:
    from quadpush.paper.table3 import make_table3

    outs = [scratch / name for name in ("table3.md", "table3.tex", "table3.csv")]
    try:
        config = yaml.safe_load((root / RESOLVED_CONFIG).read_text())
        cells = json.loads((root / CELLS).read_text())
        records = [str(root / f"results/eval/{r}/{p}/{s}/{f}/records.csv") for r, p, s, f in cells]
        traces = [str(root / f"results/eval/{r}/{p}/{s}/{f}/traces.npz") for r, p, s, f in cells]
        make_table3(cells, records, traces, config["evaluation"], config["objects"], *outs)
    except (KeyError, TypeError, ValueError, OSError, yaml.YAMLError) as exc:  # what the table cannot read
        return [f"cannot recompute Table III from the archive: {type(exc).__name__}: {exc}"]
    archived = root / "paper" / "table3.csv"
    with archived.open() as a, outs[2].open() as b:
        old, new = list(csv.reader(a)), list(csv.reader(b))
    problems = [f"paper/table3.csv row {i}: archived {o} but recomputed {n}"
                for i, (o, n) in enumerate(zip(old, new)) if o != n]
    if len(old) != len(new):
        problems.append(f"paper/table3.csv: {len(old)} rows archived, {len(new)} recomputed")
    return problems


def verify_archive(archive: str | Path) -> list[str]:
    """Problems found (empty when the archive checks out)."""
    archive = Path(archive)
    if not archive.is_file():
        raise ArchiveError(f"{archive}: no such archive")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "archive"
        _extract(archive, root)
        problems = _check_manifest(root)
        if not problems:
            scratch = Path(tmp) / "recomputed"
            scratch.mkdir()
            problems += _recompute_table(root, scratch)
        return problems


def archive_files(inputs: Iterable[str | Path], extra_dirs: Iterable[str | Path]) -> list[Path]:
    """Every file of `inputs` (directories expanded) and of `extra_dirs` (training logs)."""
    files: set[Path] = set()
    for item in [*inputs, *extra_dirs]:
        path = Path(item)
        if path.is_dir():
            files.update(p for p in path.rglob("*") if p.is_file())
        elif path.is_file():
            files.add(path)
    return sorted(files)


def detailed_summary(snakefile: str | Path, config: dict) -> str:
    """Snakemake's --detailed-summary of the workflow under `config` (without its lock)."""
    with tempfile.NamedTemporaryFile("w", suffix=".yaml") as resolved:
        yaml.safe_dump(config, resolved)
        resolved.flush()
        cmd = [sys.executable, "-m", "snakemake", "-s", str(snakefile), "--configfile", resolved.name,
               "--detailed-summary", "--nolock", "--cores", "1"]
        result = subprocess.run(cmd, capture_output=True, text=True)
    return result.stdout if result.returncode == 0 else f"unavailable: {result.stderr[-2000:]}"
