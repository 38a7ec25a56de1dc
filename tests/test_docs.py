"""The README's test command is the one CI runs."""

from snakemake_helpers import REPO


def test_ci_runs_the_readme_test_command():
    ci_lines = (REPO / ".ci" / "run").read_text().splitlines()
    command = ci_lines[-1]
    assert command.startswith("python3 -m venv .venv") and command.endswith("pytest")
    assert command in (REPO / "README.md").read_text()
