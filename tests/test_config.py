"""config.yaml validation: schema errors and range checks name the offending key."""

import copy

import pytest

from quadpush.config import ConfigError, load_config, validate_config
from snakemake_helpers import REPO, read_repo_config


def test_repo_config_is_valid():
    config = load_config(REPO / "config.yaml")
    assert config["robots"] == ["go1", "anymal_c", "spot"]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda c: c["objects"].update(famlies={}), "'famlies' was unexpected"),
        (lambda c: c["objects"]["families"]["cuboid"]["id"].update(mas=[1, 2]), "objects.families.cuboid.id"),
        (lambda c: c["objects"]["families"]["cylinder"]["id"].update(mass=[4.0, 1.0]), "objects.families.cylinder.id.mass: empty range"),
        (lambda c: c["objects"]["episode"].update(goal_distance=[2.0, 2.0]), "objects.episode.goal_distance: empty range"),
        (lambda c: c.update(robots=["go1", "atlas"]), "robots.1"),
        (lambda c: c["simulation"].update(backend="physx"), "simulation.backend"),
        (lambda c: c["objects"]["robot_scale"].pop("spot"), "objects.robot_scale: no entry for robot(s) spot"),
        (lambda c: c["objects"]["episode"].update(goal_distance=[1.0, float("inf")]),
         "objects.episode.goal_distance.1: inf is not a finite number"),
        (lambda c: c["pushing"]["reward_weights"].update(progress=float("nan")),
         "pushing.reward_weights.progress: nan is not a finite number"),
        (lambda c: c["objects"]["families"]["cylinder"]["ood_geometry"].pop("height"),
         "ood_geometry suite, cylinder: objects.families.cylinder.ood_geometry must set exactly"),
        (lambda c: c["objects"]["families"]["cuboid"]["ood_physics"].update(mass=[1.5, 3.0]),
         "ood_physics suite, cuboid: OOD range 'cuboid.ood_physics.mass' .* must extend beyond"),
    ],
)
def test_bad_config_names_the_key(edit, message):
    config = copy.deepcopy(read_repo_config())
    edit(config)
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        validate_config(config)


def test_unreadable_config_names_the_file(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("robots: [go1\n")
    with pytest.raises(ConfigError, match="config.yaml"):
        load_config(path)
