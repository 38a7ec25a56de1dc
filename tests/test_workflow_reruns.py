"""Partial reruns on the real Snakefile: placeholder outputs marked up to date with
--touch, then a config edit and a dry run list exactly the jobs that must rerun."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from snakemake_helpers import (REPO, SNAKEFILE, pending_after_edit, read_repo_config, snakemake, up_to_date_workdir,
                               write_config)

ROBOTS = ("go1", "anymal_c", "spot")
PAPER = {"paper/table3.md", "paper/table3.tex", "paper/table3.csv", "results/archive/quadpush-artifacts.tar.gz"}
# The repo's config with ANYmal-C's walker trained rather than shipped.
BASE = read_repo_config()
BASE["walker"]["retrain"] = ["anymal_c"]


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return up_to_date_workdir(tmp_path_factory.mktemp("reruns"), "archive", BASE)


def _after_edit(workdir, change) -> set[str]:
    return pending_after_edit(workdir, "archive", change, BASE)


def _paper_only(changed: set[str]) -> set[str]:
    return {p for p in changed if p.startswith("paper/") or "/archive/" in p}


def test_tolerance_edit_reruns_only_the_paper_stage(workdir):
    changed = _after_edit(workdir, lambda c: c["evaluation"]["criteria"]["C1"].update(position=0.2))
    assert changed == _paper_only(changed) and PAPER <= changed


def test_walker_reward_edit_reruns_that_robot_and_downstream(workdir):
    # anymal_c's walker trains (BASE), so the edit reaches it.
    changed = _after_edit(workdir, lambda c: c["walker"]["robot_rewards"].update(anymal_c={"torques": -0.05}))
    upstream = changed - _paper_only(changed)
    assert {"results/walkers/anymal_c/policy.pt", "results/pushing/anymal_c/teacher/policy.pt",
            "results/pushing/anymal_c/student/policy.pt", "results/eval/anymal_c/teacher/id/cuboid/records.csv"} <= upstream
    assert all("/anymal_c/" in path for path in upstream)
    assert PAPER <= changed


def test_reward_edit_of_a_robot_with_a_shipped_walker_keeps_it(workdir):
    changed = _after_edit(workdir, lambda c: c["walker"]["robot_rewards"].update(go1={"torques": -0.05}))
    # Only the tracking report (its environment computes rewards) is redone.
    assert {p for p in changed if "/go1/" in p} == {"results/walkers/go1/report.json", "results/walkers/go1/report.png"}


def test_pushing_reward_edit_retrains_the_trained_policies_only(workdir):
    # anymal_c's pushing policies train (on its trained walker, BASE); go1's and spot's are
    # shipped, and no evaluation record holds the reward, so their evaluations stay.
    changed = _after_edit(workdir, lambda c: c["pushing"]["reward_constants"].update(extrinsic_yaw_length=0.0))
    upstream = changed - _paper_only(changed)
    assert {"results/pushing/anymal_c/teacher/policy.pt", "results/pushing/anymal_c/student/policy.pt",
            "results/eval/anymal_c/student/id/cuboid/records.csv"} <= upstream
    assert all("/anymal_c/" in path for path in upstream)
    assert PAPER <= changed


def test_training_processes_edit_reruns_nothing(workdir):
    # An execution choice, like --cores: a resource of the training rules, not a param;
    # only the archive, which records the resolved config, is packed again.
    assert _after_edit(workdir, lambda c: c.update(training_processes=2)) == {"results/archive/quadpush-artifacts.tar.gz"}


def test_object_range_edit_reruns_the_affected_suites(workdir):
    changed = _after_edit(workdir, lambda c: c["objects"]["families"]["cuboid"]["ood_physics"].update(mass=[0.4, 8.0]))
    upstream = changed - _paper_only(changed)
    assert upstream and all("ood_physics/cuboid" in path for path in upstream)
    assert {f"results/objects/{r}/ood_physics/cuboid.csv" for r in ROBOTS} <= upstream
    assert {f"results/eval/{r}/teacher/ood_physics/cuboid/records.csv" for r in ROBOTS} <= upstream
    assert PAPER <= changed


@pytest.mark.parametrize(("edited", "stages"), [
    ("evaluation/walker_report.py", {"walker_report"}),
    ("paper/render.py", {"figure5"}),
    ("paper/scoring.py", {"table3", "figures"}),
    ("evaluation/pushing_eval.py", {"evaluate", "table3", "figures", "figure5"}),
    ("sim/backend.py", {"walker", "walker_report", "pushing", "evaluate", "figure5"}),
    ("archive.py", {"archive"}),
])
def test_package_code_edit_changes_the_hash_of_the_stages_that_run_it(tmp_path, monkeypatch, edited, stages):
    from quadpush import rule_params

    package = tmp_path / "quadpush"
    shutil.copytree(rule_params.PACKAGE_ROOT, package, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(rule_params, "PACKAGE_ROOT", package)
    rule_params.source_hash.cache_clear()
    before = {stage: rule_params.source_hash(stage) for stage in rule_params.STAGE_CODE}
    with (package / edited).open("a") as source:
        source.write("\n# an edit\n")
    rule_params.source_hash.cache_clear()
    after = {stage: rule_params.source_hash(stage) for stage in rule_params.STAGE_CODE}
    rule_params.source_hash.cache_clear()  # the real package's hashes for later tests
    assert {stage for stage in before if before[stage] != after[stage]} == stages


def test_shipped_walker_is_used_unless_retrain_lists_the_robot(tmp_path):
    write_config(tmp_path, read_repo_config())
    rules = _rules_of(tmp_path)
    assert rules["results/walkers/go1/policy.pt"] == "walker_shipped"
    for robot in read_repo_config()["robots"]:
        shipped = (REPO / "assets/pretrained" / robot / "walker" / "policy.pt").is_file()
        assert rules[f"results/walkers/{robot}/policy.pt"] == ("walker_shipped" if shipped else "walker"), robot
    config = read_repo_config()
    config["walker"]["retrain"] = ["go1"]
    write_config(tmp_path, config)
    assert _rules_of(tmp_path)["results/walkers/go1/policy.pt"] == "walker"


def test_shipped_pushing_policies_are_used_unless_retrain_lists_the_robot(tmp_path):
    write_config(tmp_path, read_repo_config())
    rules = _rules_of(tmp_path, "pushing")
    assert rules["results/pushing/go1/teacher/policy.pt"] == "pushing_shipped"
    for robot in read_repo_config()["robots"]:
        shipped = (REPO / "assets/pretrained" / robot / "teacher" / "policy.pt").is_file()
        for policy in ("teacher", "student"):
            expected = "pushing_shipped" if shipped else "pushing_policy"
            assert rules[f"results/pushing/{robot}/{policy}/policy.pt"] == expected, (robot, policy)
    config = read_repo_config()
    config["pushing"]["retrain"] = ["go1"]
    write_config(tmp_path, config)
    rules = _rules_of(tmp_path, "pushing")
    assert rules["results/pushing/go1/teacher/policy.pt"] == rules["results/pushing/go1/student/policy.pt"] == "pushing_policy"


def test_a_retrained_walker_retrains_that_robots_shipped_pushing_policies(tmp_path):
    config = read_repo_config()
    config["walker"]["retrain"] = ["go1"]
    write_config(tmp_path, config)
    rules = _rules_of(tmp_path, "pushing")
    assert rules["results/walkers/go1/policy.pt"] == "walker"
    assert rules["results/pushing/go1/teacher/policy.pt"] == rules["results/pushing/go1/student/policy.pt"] == "pushing_policy"
    assert rules["results/pushing/anymal_c/teacher/policy.pt"] == "pushing_shipped"


def _rules_of(workdir, target: str = "walkers") -> dict[str, str]:
    out = snakemake(workdir, "--summary", target).stdout
    rows = [line.split("\t") for line in out.splitlines() if "\t" in line]
    header = rows[0]
    return {row[header.index("output_file")]: row[header.index("rule")] for row in rows[1:]}


def test_unlock_after_a_kill_runs_without_cores(tmp_path):
    # Snakemake tells a user whose run was killed to run --unlock, which is typed without
    # --cores; rules whose threads are every core must not need the count to parse.
    write_config(tmp_path, read_repo_config())
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-d", str(tmp_path), "--unlock"]
    result = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "Unlocked working directory" in result.stdout + result.stderr
