"""Drive the real Snakefile from tests: placeholder outputs, then dry runs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
SNAKEFILE = REPO / "Snakefile"
DIRECTORY_OUTPUTS = {"mcap"}  # outputs declared with directory()


def snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Run snakemake on the repo's Snakefile with `workdir` as working directory."""
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-d", str(workdir), "--cores", "1", *args]
    result = subprocess.run(cmd, cwd=workdir, capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{result.stdout}\n{result.stderr}")
    return result


def write_config(workdir: Path, config: dict) -> None:
    (workdir / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))


def read_repo_config() -> dict:
    return yaml.safe_load((REPO / "config.yaml").read_text())


def summary(workdir: Path, *targets: str) -> dict[str, str]:
    """Output file -> Snakemake's plan for it ("no update", "update pending", ...)."""
    out = snakemake(workdir, "--summary", *targets).stdout
    rows = [line.split("\t") for line in out.splitlines() if "\t" in line]
    header, body = rows[0], rows[1:]
    file_col, plan_col = header.index("output_file"), header.index("plan")
    return {row[file_col]: row[plan_col] for row in body}


def touch_all(workdir: Path, *targets: str) -> None:
    """Create every output of `targets` as an empty placeholder and mark it up to date."""
    for output in summary(workdir, *targets):
        path = workdir / output
        if path.name in DIRECTORY_OUTPUTS:
            path.mkdir(parents=True, exist_ok=True)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.touch()
    snakemake(workdir, "--touch", "--forceall", *targets)
    # --summary does not list benchmark files; a target's missing benchmark reruns it.
    dry = snakemake(workdir, "-n", *targets).stdout
    for line in dry.splitlines():
        if "Missing output files:" in line:
            for output in line.split("Missing output files:", 1)[1].split(","):
                (workdir / output.strip()).parent.mkdir(parents=True, exist_ok=True)
                (workdir / output.strip()).touch()


def pending(workdir: Path, *targets: str) -> set[str]:
    """Outputs a run of `targets` would (re)create now."""
    return {f for f, plan in summary(workdir, *targets).items() if plan != "no update"}


def up_to_date_workdir(workdir: Path, target: str, base: dict | None = None) -> Path:
    """A working directory with `base` (default: the repo's config) and every output of `target` in place."""
    write_config(workdir, base or read_repo_config())
    touch_all(workdir, target)
    assert pending(workdir, target) == set()
    return workdir


def pending_after_edit(workdir: Path, target: str, change, base: dict | None = None) -> set[str]:
    """Outputs of `target` to rerun after `change(config)` of `base` (default: the repo's
    config); `base` is restored after."""
    import copy

    base = base or read_repo_config()
    config = copy.deepcopy(base)
    change(config)
    write_config(workdir, config)
    try:
        return pending(workdir, target)
    finally:
        write_config(workdir, base)
