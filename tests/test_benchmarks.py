"""The throughput benchmark's step breakdown on the MuJoCo C backend, 4 Go1 worlds."""

from __future__ import annotations

import pytest

from quadpush.benchmarks import sim_throughput
from quadpush.config import load_config
from quadpush.envs import pushing as pushing_module
from quadpush.envs.robot_state import read_robot_state
from snakemake_helpers import REPO


def test_step_breakdown_times_every_phase_inside_the_step_and_restores_the_env_module():
    config = load_config(REPO / "config.yaml")
    rows = sim_throughput._rows(config, "go1", 4)
    models = sim_throughput._models(config, "go1", rows, per_world=True)
    env = sim_throughput._pushing_env(config, "go1", rows, models, "mujoco", 1, "cpu")
    ms = sim_throughput.step_breakdown(env, 2)
    assert set(ms) == {*sim_throughput.BREAKDOWN_PHASES, "rest", "total"}
    assert all(ms[p] > 0.0 for p in sim_throughput.BREAKDOWN_PHASES)
    # the phases run inside env.step, so their sum stays below the step's wall time
    assert ms["rest"] > 0.0
    assert sum(ms[p] for p in (*sim_throughput.BREAKDOWN_PHASES, "rest")) == pytest.approx(ms["total"])
    assert pushing_module.read_robot_state is read_robot_state
