"""ROA (quadpush.training.roa) with real torch and rsl-rl-lib: losses, schedule, and a short
OnPolicyRunner run on a toy VecEnv shaped like PushingEnv (policy (N, 71), privileged (N, 10))."""

from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest
import torch
import torch.multiprocessing as mp
from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner
from tensordict import TensorDict

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.training.pushing import roa_runner_config
from quadpush.training.roa import (
    ROAActor,
    ROAPPO,
    adaptation_loss,
    export_student,
    export_teacher,
    regularization_coef,
    regularization_loss,
)

from snakemake_helpers import REPO

POLICY_DIM, PRIVILEGED_DIM, ACTION_DIM, STATE_DIM = 71, 10, 3, 8
ITERATIONS, EVERY = 25, 5
STUDENT_ITERATIONS = [k for k in range(ITERATIONS) if (k + 1) % EVERY == 0]
SCHEDULE = [0.0, 0.5, 2, 10]


class ToyEnv(VecEnv):
    """Linear dynamics whose action gain is the episode's first privileged value, so the student
    can infer it from the observation-action history; random terminations, time-outs, auto-reset."""

    def __init__(self, num_envs: int = 8, max_episode_length: int = 12, seed: int = 0) -> None:
        self.num_envs, self.num_actions, self.max_episode_length = num_envs, ACTION_DIM, max_episode_length
        self.device, self.cfg = "cpu", {}
        self.gen = torch.Generator().manual_seed(seed)
        self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
        self.state = torch.zeros(num_envs, STATE_DIM)
        self.prev_action = torch.zeros(num_envs, ACTION_DIM)
        self.privileged = torch.zeros(num_envs, PRIVILEGED_DIM)
        self._reset(torch.ones(num_envs, dtype=torch.bool))

    def _rand(self, *shape: int) -> torch.Tensor:
        return torch.rand(*shape, generator=self.gen)

    def _reset(self, ids: torch.Tensor) -> None:
        n = int(ids.sum())
        self.state[ids] = self._rand(n, STATE_DIM) * 2 - 1
        self.prev_action[ids] = 0.0
        self.privileged[ids] = self._rand(n, PRIVILEGED_DIM) * 2 - 1
        self.episode_length_buf[ids] = 0

    def get_observations(self) -> TensorDict:
        noise = self._rand(self.num_envs, POLICY_DIM - STATE_DIM - ACTION_DIM) * 0.1
        policy = torch.cat([self.state, self.prev_action, noise], dim=-1)
        return TensorDict({"policy": policy, "privileged": self.privileged.clone()}, batch_size=[self.num_envs])

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        actions = actions.clamp(-2.0, 2.0)
        gain = 1.0 + 0.5 * self.privileged[:, :1]
        self.state = 0.9 * self.state
        self.state[:, :ACTION_DIM] += 0.2 * gain * actions
        self.prev_action = actions
        self.episode_length_buf += 1
        rewards = -self.state[:, :ACTION_DIM].square().sum(-1)
        time_outs = self.episode_length_buf >= self.max_episode_length
        dones = time_outs | (self._rand(self.num_envs) < 0.03)
        extras = {"time_outs": time_outs, "log": {"/toy/reward": rewards.mean()}}
        self._reset(dones)
        return self.get_observations(), rewards, dones, extras


def train_cfg() -> dict:
    return {
        "num_steps_per_env": 16,
        "save_interval": 1000,
        "check_for_nan": True,
        "obs_groups": {"actor": ["policy", "privileged"], "critic": ["policy", "privileged"]},
        "algorithm": {
            "class_name": "quadpush.training.roa:ROAPPO",
            "num_learning_epochs": 2,
            "num_mini_batches": 2,
            "learning_rate": 1e-3,
            "reg_coef_schedule": SCHEDULE,
            "student_rollout_every": EVERY,
            "adaptation_learning_rate": 1e-2,
        },
        "actor": {
            "class_name": "quadpush.training.roa:ROAActor",
            "hidden_dims": [32, 32],
            "obs_normalization": True,
            "latent_dim": 4,
            "teacher_rnn_hidden_dim": 16,
            "student_rnn_hidden_dim": 32,
            "distribution_cfg": {"class_name": "GaussianDistribution", "init_std": 0.5},
        },
        "critic": {"class_name": "MLPModel", "hidden_dims": [32, 32], "obs_normalization": True},
    }


def _runner(seed: int = 0) -> OnPolicyRunner:
    torch.manual_seed(seed)
    return OnPolicyRunner(ToyEnv(seed=seed), train_cfg(), log_dir=None, device="cpu")


def _snapshot(params: list[torch.nn.Parameter]) -> list[torch.Tensor]:
    return [p.detach().clone() for p in params]


def _changed(before: list[torch.Tensor], params: list[torch.nn.Parameter]) -> bool:
    return any(not torch.equal(b, p) for b, p in zip(before, params))


@pytest.fixture(scope="module")
def trained() -> tuple[OnPolicyRunner, list[dict]]:
    """25 iterations; each update recorded with its rollout mode and which parameter sets moved."""
    runner = _runner()
    alg: ROAPPO = runner.alg  # type: ignore[assignment]
    actor = alg.get_policy()
    teacher_side = actor.policy_parameters() + list(alg.critic.parameters())
    student_side = actor.student_parameters()
    records: list[dict] = []
    update = alg.update

    def recorded_update() -> dict[str, float]:
        mode, iteration = actor.latent_mode, alg.iteration
        teacher_before, student_before = _snapshot(teacher_side), _snapshot(student_side)
        losses = update()
        records.append({"iteration": iteration, "mode": mode, "losses": losses,
                        "teacher_moved": _changed(teacher_before, teacher_side),
                        "student_moved": _changed(student_before, student_side)})
        return losses

    alg.update = recorded_update  # type: ignore[method-assign]
    # Tiny networks: one thread is as fast, and far faster when other jobs share the cores
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        runner.learn(ITERATIONS)
    finally:
        torch.set_num_threads(threads)
    return runner, records


def _actor(seed: int = 0) -> tuple[ROAActor, TensorDict]:
    torch.manual_seed(seed)
    obs = ToyEnv(seed=seed).get_observations()
    groups = {"actor": ["policy", "privileged"]}
    actor = ROAActor(obs, groups, "actor", ACTION_DIM, hidden_dims=[16], latent_dim=4, teacher_rnn_hidden_dim=8,
                     student_rnn_hidden_dim=8, distribution_cfg={"class_name": "GaussianDistribution"})
    return actor, obs


def _grads(*modules: torch.nn.Module) -> list[bool]:
    """Per parameter: has a gradient. (At the first step LSTM weight_hh's is exactly zero, so
    the test asks for any nonzero gradient on a side rather than on every tensor.)"""
    return [p.grad is not None for m in modules for p in m.parameters()]


def _grad_norm(*modules: torch.nn.Module) -> float:
    return sum(float(p.grad.norm()) for m in modules for p in m.parameters() if p.grad is not None)


# -- losses and schedule -------------------------------------------------------------------


def test_regularization_loss_is_batch_mean_of_l2_norms_with_student_detached() -> None:
    z_teacher = torch.tensor([[3.0, 4.0], [1.0, 1.0], [0.0, -2.0]], requires_grad=True)
    z_student = torch.tensor([[0.0, 0.0], [7.0, 9.0], [0.0, 0.0]], requires_grad=True)
    loss = regularization_loss(z_teacher, z_student)
    assert loss.item() == pytest.approx((5.0 + 10.0 + 2.0) / 3)
    loss.backward()
    assert z_student.grad is None
    # d/dz_mu of the mean norm: unit difference vectors over the batch size
    diff = (z_teacher - z_student).detach()
    assert torch.allclose(z_teacher.grad, diff / diff.norm(dim=-1, keepdim=True) / 3)


def test_adaptation_loss_has_the_same_value_with_teacher_detached() -> None:
    z_teacher = torch.tensor([[3.0, 4.0], [6.0, 8.0]], requires_grad=True)
    z_student = torch.zeros(2, 2, requires_grad=True)
    loss = adaptation_loss(z_teacher, z_student)
    assert loss.item() == pytest.approx(7.5)
    loss.backward()
    assert z_teacher.grad is None and z_student.grad is not None


def test_losses_reach_only_their_side_of_the_actor() -> None:
    actor, obs = _actor()
    actor(obs)
    regularization_loss(actor.z_teacher, actor.z_student).backward()
    assert all(_grads(actor.teacher_rnn, actor.teacher_head)) and _grad_norm(actor.teacher_rnn) > 0
    assert not any(_grads(actor.student_rnn, actor.student_head, actor.mlp))

    actor, obs = _actor()
    actor(obs)
    adaptation_loss(actor.z_teacher, actor.z_student).backward()
    assert all(_grads(actor.student_rnn, actor.student_head)) and _grad_norm(actor.student_rnn) > 0
    assert not any(_grads(actor.teacher_rnn, actor.teacher_head, actor.mlp))


def test_latent_mode_selects_which_encoder_drives_the_action() -> None:
    actor, obs = _actor()
    with torch.no_grad():
        teacher = actor(obs)
        actor.reset()
        actor.latent_mode = "student"
        student = actor(obs)
    assert not torch.allclose(teacher, student)
    with pytest.raises(ValueError, match="latent_mode"):
        actor.latent_mode = "expert"


@pytest.mark.parametrize(("floor", "expected"), [("config", 0.15), (0.2, 0.2), (None, 0.01)])
def test_min_noise_std_floors_the_action_noise(floor: float | str | None, expected: float) -> None:
    """config.yaml's pushing section as the workflow builds it: under pushing.train.min_noise_std
    (config.yaml's 0.15, or another) a std parameter that PPO has shrunk below the floor still
    samples with the floor's noise; without the key it samples with its own."""
    config = load_config(REPO / "config.yaml")
    if floor is None:
        del config["pushing"]["train"]["min_noise_std"]
    elif floor != "config":
        config = apply_overrides(config, [f"pushing.train.min_noise_std={floor}"])
    actor_cfg = dict(roa_runner_config(config["pushing"], student_only=False)["actor"])
    del actor_cfg["class_name"]
    obs = ToyEnv().get_observations()
    actor = ROAActor(obs, {"actor": ["policy", "privileged"]}, "actor", ACTION_DIM, **actor_cfg)
    with torch.no_grad():
        actor.distribution.std_param.fill_(0.01)
        actor(obs, stochastic_output=True)
    assert torch.allclose(actor.output_std, torch.full_like(actor.output_std, expected))


@pytest.mark.parametrize(("iteration", "expected"), [(0, 0.0), (3000, 0.0), (6500, 0.05), (10000, 0.1), (20000, 0.1)])
def test_regularization_coef_follows_the_authors_schedule(iteration: int, expected: float) -> None:
    assert regularization_coef(iteration, [0.0, 0.1, 3000, 7000]) == pytest.approx(expected)


def test_regularization_coef_with_nonzero_start_and_step() -> None:
    assert regularization_coef(5, [0.2, 1.0, 10, 10]) == pytest.approx(0.2)
    assert regularization_coef(15, [0.2, 1.0, 10, 10]) == pytest.approx(0.6)
    assert [regularization_coef(k, [0.0, 1.0, 3, 0]) for k in (2, 3)] == [0.0, 1.0]


# -- a short run through OnPolicyRunner -----------------------------------------------------


def test_runner_builds_roa_models_from_names(trained: tuple[OnPolicyRunner, list[dict]]) -> None:
    runner, _ = trained
    assert isinstance(runner.alg, ROAPPO) and isinstance(runner.alg.get_policy(), ROAActor)
    assert runner.cfg["obs_groups"]["actor"] == ["policy", "privileged"]
    for group in runner.alg.optimizer.param_groups:
        assert not {id(p) for p in group["params"]} & {id(p) for p in runner.alg.get_policy().student_parameters()}


def test_no_nan_in_losses_or_parameters(trained: tuple[OnPolicyRunner, list[dict]]) -> None:
    runner, records = trained
    assert len(records) == ITERATIONS
    assert all(torch.isfinite(torch.tensor(list(r["losses"].values()))).all() for r in records)
    models = (runner.alg.get_policy(), runner.alg.critic)
    assert all(torch.isfinite(p).all() for m in models for p in m.parameters())


def test_student_rollouts_run_only_the_adaptation_update(trained: tuple[OnPolicyRunner, list[dict]]) -> None:
    _, records = trained
    assert [r["iteration"] for r in records if r["mode"] == "student"] == STUDENT_ITERATIONS
    for r in records:
        assert r["losses"]["lambda"] == pytest.approx(regularization_coef(r["iteration"], SCHEDULE))
        if r["mode"] == "student":
            assert set(r["losses"]) == {"adaptation", "lambda"}
            assert r["student_moved"] and not r["teacher_moved"]
        else:
            assert set(r["losses"]) == {"value", "surrogate", "entropy", "regularization", "lambda"}
            assert r["teacher_moved"] and not r["student_moved"]


def test_adaptation_loss_decreases(trained: tuple[OnPolicyRunner, list[dict]]) -> None:
    _, records = trained
    losses = [r["losses"]["adaptation"] for r in records if r["mode"] == "student"]
    assert losses[-1] < losses[0], losses


def _same(a: object, b: object) -> bool:
    if isinstance(a, torch.Tensor):
        return isinstance(b, torch.Tensor) and torch.equal(a, b)
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def test_save_load_restores_every_model_and_optimizer(trained: tuple[OnPolicyRunner, list[dict]],
                                                      tmp_path: Path) -> None:
    runner, _ = trained
    path = tmp_path / "model.pt"
    runner.save(str(path))
    fresh = _runner(seed=1)
    before = fresh.alg.save()
    assert not _same(before["actor_state_dict"], runner.alg.save()["actor_state_dict"])
    fresh.load(str(path))
    saved, loaded = runner.alg.save(), fresh.alg.save()
    assert saved.keys() == loaded.keys() >= {"actor_state_dict", "critic_state_dict", "optimizer_state_dict",
                                            "adaptation_optimizer_state_dict", "roa_iteration"}
    for key in saved:
        assert _same(saved[key], loaded[key]), key
    assert fresh.alg.iteration == runner.alg.iteration == ITERATIONS
    assert fresh.alg.learning_rate == runner.alg.learning_rate
    assert fresh.alg.get_policy().latent_mode == ("student" if fresh.alg.student_rollout else "teacher")


@pytest.mark.parametrize("mode", ["student", "teacher"])
def test_exported_policy_matches_the_actor(trained: tuple[OnPolicyRunner, list[dict]], tmp_path: Path,
                                           mode: str) -> None:
    runner, _ = trained
    actor = runner.alg.get_policy()
    path = tmp_path / f"{mode}.pt"
    (export_student if mode == "student" else export_teacher)(actor, path)
    exported = torch.jit.load(str(path))
    actor.latent_mode = mode
    actor.reset()
    env = ToyEnv(seed=7)
    obs, resets = env.get_observations(), 0
    for _ in range(30):
        with torch.no_grad():
            expected = actor(obs)
            inputs = (obs["policy"],) if mode == "student" else (obs["policy"], obs["privileged"])
            got = exported(*inputs)
        assert torch.allclose(got, expected, atol=1e-5)
        obs, _, dones, _ = env.step(expected)
        resets += int(dones.sum())
        actor.reset(dones)
        exported.reset(dones)
    assert resets > 0
    exported.reset()
    actor.reset()
    with torch.no_grad():
        inputs = (obs["policy"],) if mode == "student" else (obs["policy"], obs["privileged"])
        assert torch.allclose(exported(*inputs), actor(obs), atol=1e-5)


def test_runner_jit_export_is_the_student(trained: tuple[OnPolicyRunner, list[dict]], tmp_path: Path) -> None:
    runner, _ = trained
    runner.export_policy_to_jit(str(tmp_path), "policy.pt")
    exported = torch.jit.load(str(tmp_path / "policy.pt"))
    reference = tmp_path / "student.pt"
    export_student(runner.alg.get_policy(), reference)
    obs = ToyEnv(seed=3).get_observations()["policy"]
    with torch.no_grad():
        assert torch.equal(exported(obs), torch.jit.load(str(reference))(obs))


def test_roappo_rejects_a_plain_actor() -> None:
    cfg = train_cfg()
    cfg["actor"] = {"class_name": "RNNModel", "hidden_dims": [8], "rnn_hidden_dim": 8,
                    "distribution_cfg": {"class_name": "GaussianDistribution"}}
    with pytest.raises(TypeError, match="ROAActor"):
        OnPolicyRunner(ToyEnv(), cfg, log_dir=None, device="cpu")


def _distributed_worker(rank: int, world_size: int, port: int, out_dir: str) -> None:
    """One rank of a gloo run of ROAPPO's multi-GPU path: own seed, own env data."""
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port))
    torch.distributed.init_process_group("gloo", rank=rank, world_size=world_size)
    torch.set_num_threads(1)
    torch.manual_seed(rank)
    env = ToyEnv(seed=rank)
    cfg = train_cfg()
    cfg["multi_gpu"] = {"global_rank": rank, "local_rank": rank, "world_size": world_size}
    alg = ROAPPO.construct_algorithm(env.get_observations(), env, cfg, "cpu")
    alg.broadcast_parameters()
    obs = env.get_observations()
    for _ in range(EVERY):
        with torch.inference_mode():
            for _ in range(cfg["num_steps_per_env"]):
                obs, rewards, dones, extras = env.step(alg.act(obs))
                alg.process_env_step(obs, rewards, dones, extras)
            alg.compute_returns(obs)
        alg.update()
    torch.save(alg.save(), Path(out_dir) / f"rank{rank}.pt")
    torch.distributed.destroy_process_group()


def test_distributed_ranks_stay_in_sync(tmp_path: Path) -> None:
    """Different data per rank; identical models after PPO and adaptation updates only if the
    policy's and the student encoder's gradients are both all-reduced."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    mp.spawn(_distributed_worker, args=(2, port, str(tmp_path)), nprocs=2)
    ranks = [torch.load(tmp_path / f"rank{r}.pt", weights_only=False) for r in range(2)]
    assert ranks[0]["roa_iteration"] == EVERY  # the last one a student rollout
    for key in ("actor_state_dict", "critic_state_dict"):
        assert _same(ranks[0][key], ranks[1][key]), key
