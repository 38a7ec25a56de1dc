"""The README's test command is the one CI runs; the docs the project names exist."""

import csv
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


def test_readme_table3_rows_are_the_committed_table():
    """The README's ID rows of Table III quote paper/table3.csv, so a rerun that changes the table must update them."""
    with open(REPO / "paper" / "table3.csv") as table:
        rate = {(r["robot"], r["policy"], r["family"], r["criterion"]): float(r["rate"])
                for r in csv.DictReader(table) if r["suite"] == "id"}
    quoted = re.findall(r"^\| (\w+) (teacher|student) \| ([\d.]+) / ([\d.]+) \| ([\d.]+) / ([\d.]+) \|$",
                        (REPO / "README.md").read_text(), flags=re.MULTILINE)
    assert len(quoted) == 6, quoted
    for robot, policy, *cells in quoted:
        keys = [(robot, policy, family, criterion) for family in ("cuboid", "cylinder") for criterion in ("C1", "C2")]
        assert [float(c) for c in cells] == [round(rate[k], 1) for k in keys], (robot, policy)
