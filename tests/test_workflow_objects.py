"""The objects stage on the real Snakefile: config edits rerun only the affected jobs."""

from __future__ import annotations


import pytest

from snakemake_helpers import pending_after_edit, read_repo_config, snakemake, up_to_date_workdir, write_config


@pytest.fixture()
def workdir(tmp_path):
    return up_to_date_workdir(tmp_path, "objects")


def _edit(workdir, change) -> set[str]:
    return pending_after_edit(workdir, "objects", change)


def test_id_range_edit_reruns_that_familys_tables_only(workdir):
    changed = _edit(workdir, lambda c: c["objects"]["families"]["cuboid"]["id"].update(mass=[1.0, 3.5]))
    expected = {f"results/objects/{r}/{s}/cuboid.csv" for r in ("go1", "anymal_c", "spot")
                for s in ("id", "ood_geometry", "ood_physics")}
    assert changed == expected


def test_ood_range_edit_reruns_that_suite_only(workdir):
    changed = _edit(workdir, lambda c: c["objects"]["families"]["cylinder"]["ood_physics"].update(friction=[0.1, 1.2]))
    assert changed == {f"results/objects/{r}/ood_physics/cylinder.csv" for r in ("go1", "anymal_c", "spot")}


def test_robot_scale_edit_reruns_that_robot_only(workdir):
    changed = _edit(workdir, lambda c: c["objects"]["robot_scale"]["spot"].update(mass_scale=4.0))
    assert changed and all(path.startswith("results/objects/spot/") for path in changed)
    assert len(changed) == 9  # 6 primitive suites + 3 unseen shapes


def test_chair_edit_reruns_chair_prototypes_and_tables(workdir):
    changed = _edit(workdir, lambda c: c["objects"]["unseen"]["shapes"]["chair"].update(back_height=[0.2, 0.3]))
    prototypes = {f"results/objects/prototypes/chair/{k}.json" for k in range(3)}
    tables = {f"results/objects/{r}/unseen/chair.csv" for r in ("go1", "anymal_c", "spot")}
    assert changed == prototypes | tables


@pytest.mark.parametrize(
    ("family", "key", "value", "message"),
    [
        ("cuboid", "mas", [1.0, 2.0], "objects.families.cuboid.id: 'mas' is not one of"),
        ("cylinder", "radius", [0.3, 0.3], "objects.families.cylinder.id.radius: empty range"),
    ],
    ids=["unknown key", "empty range"],
)
def test_bad_id_range_stops_with_its_name(tmp_path, family, key, value, message):
    config = read_repo_config()
    config["objects"]["families"][family]["id"][key] = value
    write_config(tmp_path, config)
    result = snakemake(tmp_path, "-n", "objects", check=False)
    assert result.returncode != 0
    assert message in result.stdout + result.stderr
