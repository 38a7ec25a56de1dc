"""The README's test command is the one CI runs; the docs the project names exist."""

import re

from snakemake_helpers import REPO


def test_ci_runs_the_readme_test_command():
    ci_lines = (REPO / ".ci" / "run").read_text().splitlines()
    command = ci_lines[-1]
    assert command.startswith("python3 -m venv .venv") and command.endswith("pytest")
    assert command in (REPO / "README.md").read_text()


def test_every_named_doc_exists():
    """A `docs/<name>.md` named in the README, config.yaml, the docs or the package must exist."""
    sources = [REPO / "README.md", REPO / "config.yaml", *(REPO / "docs").glob("*.md"),
               *(REPO / "src").rglob("*.py")]
    named = {m for path in sources for m in re.findall(r"docs/[A-Za-z0-9_]+\.md", path.read_text())}
    assert named, "no doc reference found: the pattern no longer matches how docs are named"
    missing = sorted(n for n in named if not (REPO / n).is_file())
    assert not missing, f"named but missing: {missing}"
