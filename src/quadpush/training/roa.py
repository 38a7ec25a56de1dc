"""Regularized Online Adaptation (ROA; Fu et al. 2022, "Deep Whole-Body Control") for rsl-rl-lib 5.x.

Plugs into `OnPolicyRunner` by name, without forking rsl-rl:

    "algorithm": {"class_name": "quadpush.training.roa:ROAPPO", ...},
    "actor": {"class_name": "quadpush.training.roa:ROAActor", ...},
    "critic": {"class_name": "MLPModel", ...},
    "obs_groups": {"actor": ["policy", "privileged"], "critic": ["policy", "privileged"]},

The actor holds two LSTM encoders of the same latent size: the teacher's over the privileged
group's history (z_mu) and the student's over the policy group's history (z_phi; the policy
group carries the previous action, so this is an observation-action history). The policy MLP
reads [policy obs, z], z from the encoder that `latent_mode` names. Both encoders run on every
step whatever the mode, so their recurrent states are always current and stored per transition.

`ROAPPO` trains the teacher with PPO + lambda * ||z_mu - sg(z_phi)||_2 and, every
`student_rollout_every`-th iteration, rolls out with the student latent and runs only the
adaptation update ||sg(z_mu) - z_phi||_2 on the student encoder, with its own Adam.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence
from itertools import chain
from pathlib import Path
from typing import Any

import torch
import torch.nn as nn
from rsl_rl.algorithms import PPO
from rsl_rl.models import MLPModel
from rsl_rl.modules import RNN, EmpiricalNormalization
from rsl_rl.storage import RolloutStorage
from rsl_rl.utils import reduce_gradients_in_buckets, resolve_optimizer, unpad_trajectories
from tensordict import TensorDict

LATENT_MODES = ("teacher", "student")
AUTHORS_SCHEDULE = (0.0, 0.1, 3000.0, 7000.0)

# The actor's recurrent state: (teacher h, teacher c, student h, student c), each (layers, envs, hidden).
ROAHiddenState = tuple[torch.Tensor, ...] | None


def regularization_loss(z_teacher: torch.Tensor, z_student: torch.Tensor) -> torch.Tensor:
    """Batch mean of ||z_mu - sg(z_phi)||_2: pulls the teacher latent toward what the student can infer."""
    return (z_teacher - z_student.detach()).norm(dim=-1).mean()


def adaptation_loss(z_teacher: torch.Tensor, z_student: torch.Tensor) -> torch.Tensor:
    """Batch mean of ||sg(z_mu) - z_phi||_2: the student encoder regresses the teacher latent."""
    return (z_teacher.detach() - z_student).norm(dim=-1).mean()


def regularization_coef(iteration: int, schedule: Sequence[float]) -> float:
    """lambda at `iteration` for schedule [start, end, t0, T]: start until t0, then linear to end at t0 + T."""
    start, end, t0, duration = schedule
    if duration <= 0:
        stage = float(iteration >= t0)
    else:
        stage = min(max((iteration - t0) / duration, 0.0), 1.0)
    return start + stage * (end - start)


class ROAActor(MLPModel):
    """Gaussian policy over [policy obs, z] with a privileged (teacher) and a history (student) LSTM encoder."""

    is_recurrent: bool = True

    def __init__(
        self,
        obs: TensorDict,
        obs_groups: dict[str, list[str]],
        obs_set: str,
        output_dim: int,
        hidden_dims: tuple[int, ...] | list[int] = (256, 256, 256),
        activation: str = "elu",
        obs_normalization: bool = False,
        distribution_cfg: dict | None = None,
        latent_dim: int = 8,
        teacher_rnn_hidden_dim: int = 64,
        student_rnn_hidden_dim: int = 256,
        rnn_num_layers: int = 1,
        policy_group: str = "policy",
        privileged_group: str = "privileged",
        latent_mode: str = "teacher",
    ) -> None:
        if sorted(obs_groups[obs_set]) != sorted([policy_group, privileged_group]):
            raise ValueError(f"ROAActor needs obs_groups['{obs_set}'] = ['{policy_group}', '{privileged_group}'], "
                             f"got {obs_groups[obs_set]}")
        # Read by _get_latent_dim() inside MLPModel.__init__, hence set before it
        self.policy_dim = obs[policy_group].shape[-1]
        self.z_dim = latent_dim
        super().__init__(obs, obs_groups, obs_set, output_dim, hidden_dims, activation, False, distribution_cfg)
        # MLPModel's normalizer spans all groups; each group here has its own (the student sees only one)
        del self.obs_normalizer
        self.policy_group, self.privileged_group = policy_group, privileged_group
        privileged_dim = obs[privileged_group].shape[-1]
        self.obs_normalization = obs_normalization
        self.policy_normalizer = EmpiricalNormalization(self.policy_dim) if obs_normalization else nn.Identity()
        self.privileged_normalizer = EmpiricalNormalization(privileged_dim) if obs_normalization else nn.Identity()
        self.teacher_rnn = RNN(privileged_dim, teacher_rnn_hidden_dim, rnn_num_layers, "lstm")
        self.teacher_head = nn.Linear(teacher_rnn_hidden_dim, latent_dim)
        self.student_rnn = RNN(self.policy_dim, student_rnn_hidden_dim, rnn_num_layers, "lstm")
        self.student_head = nn.Linear(student_rnn_hidden_dim, latent_dim)
        self.latent_mode = latent_mode
        # Latents of the last forward pass, read by ROAPPO's losses
        self.z_teacher: torch.Tensor | None = None
        self.z_student: torch.Tensor | None = None

    @property
    def latent_mode(self) -> str:
        """Which latent drives the actions: "teacher" (z_mu) or "student" (z_phi)."""
        return self._latent_mode

    @latent_mode.setter
    def latent_mode(self, mode: str) -> None:
        if mode not in LATENT_MODES:
            raise ValueError(f"latent_mode must be one of {LATENT_MODES}, got '{mode}'")
        self._latent_mode = mode

    def teacher_latent(self, obs: TensorDict, masks: torch.Tensor | None = None,
                       hidden_state: ROAHiddenState = None) -> torch.Tensor:
        """z_mu; without masks this is one rollout step and advances the teacher's recurrent state."""
        x = self.privileged_normalizer(obs[self.privileged_group])
        return _encode(self.teacher_rnn, self.teacher_head, x, masks, _split_state(hidden_state)[0])

    def student_latent(self, obs: TensorDict, masks: torch.Tensor | None = None,
                       hidden_state: ROAHiddenState = None) -> torch.Tensor:
        """z_phi; without masks this is one rollout step and advances the student's recurrent state."""
        x = self.policy_normalizer(obs[self.policy_group])
        return _encode(self.student_rnn, self.student_head, x, masks, _split_state(hidden_state)[1])

    def get_latent(self, obs: TensorDict, masks: torch.Tensor | None = None,
                   hidden_state: ROAHiddenState = None) -> torch.Tensor:  # type: ignore[override]
        """MLP input [normalized policy obs, z]; with masks, over padded trajectories, unpadded on return."""
        self.z_teacher = self.teacher_latent(obs, masks, hidden_state)
        self.z_student = self.student_latent(obs, masks, hidden_state)
        policy = self.policy_normalizer(obs[self.policy_group])
        if masks is not None:
            policy = unpad_trajectories(policy, masks)
        z = self.z_student if self._latent_mode == "student" else self.z_teacher
        return torch.cat([policy, z], dim=-1)

    def reset(self, dones: torch.Tensor | None = None, hidden_state: ROAHiddenState = None) -> None:  # type: ignore[override]
        teacher, student = _split_state(hidden_state)
        self.teacher_rnn.reset(dones, teacher)
        self.student_rnn.reset(dones, student)

    def get_hidden_state(self) -> ROAHiddenState:  # type: ignore[override]
        if self.teacher_rnn.hidden_state is None:
            return None
        return (*self.teacher_rnn.hidden_state, *self.student_rnn.hidden_state)  # type: ignore[misc]

    def detach_hidden_state(self, dones: torch.Tensor | None = None) -> None:
        self.teacher_rnn.detach_hidden_state(dones)
        self.student_rnn.detach_hidden_state(dones)

    def update_normalization(self, obs: TensorDict) -> None:
        if self.obs_normalization:
            self.policy_normalizer.update(obs[self.policy_group])  # type: ignore[operator]
            self.privileged_normalizer.update(obs[self.privileged_group])  # type: ignore[operator]

    def student_parameters(self) -> list[nn.Parameter]:
        """The student encoder's parameters: trained by the adaptation loss only."""
        return [*self.student_rnn.parameters(), *self.student_head.parameters()]

    def policy_parameters(self) -> list[nn.Parameter]:
        """Everything but the student encoder: trained by PPO + the regularization loss."""
        student = {id(p) for p in self.student_parameters()}
        return [p for p in self.parameters() if id(p) not in student]

    def as_jit(self) -> nn.Module:
        """The deployable student, so that `OnPolicyRunner.export_policy_to_jit` exports it."""
        return StudentPolicy(self)

    def as_onnx(self, verbose: bool = False) -> nn.Module:
        raise NotImplementedError("ROAActor exports to TorchScript only: export_student / export_teacher")

    def _get_latent_dim(self) -> int:
        return self.policy_dim + self.z_dim


def _split_state(hidden_state: ROAHiddenState) -> tuple[Any, Any]:
    if hidden_state is None:
        return None, None
    return tuple(hidden_state[:2]), tuple(hidden_state[2:])


def _encode(rnn: RNN, head: nn.Linear, x: torch.Tensor, masks: torch.Tensor | None, state: Any) -> torch.Tensor:
    out = rnn(x, masks, state)
    # Rollout steps come back as (1, envs, hidden); padded batches as (time, envs, hidden)
    return head(out if masks is not None else out.squeeze(0))


class ROAPPO(PPO):
    """PPO with ROA's latent regularization, adaptation update and periodic student rollouts.

    Student rollouts are the iterations k (0-based, counting every update) with
    (k + 1) % student_rollout_every == 0; lambda follows `reg_coef_schedule` over k.
    """

    actor: ROAActor

    def __init__(
        self,
        actor: ROAActor,
        critic: MLPModel,
        storage: RolloutStorage,
        reg_coef_schedule: Sequence[float] = AUTHORS_SCHEDULE,
        student_rollout_every: int = 20,
        adaptation_learning_rate: float = 1e-3,
        **ppo_kwargs: Any,
    ) -> None:
        if not isinstance(actor, ROAActor):
            raise TypeError(f"ROAPPO needs a ROAActor, got {type(actor).__name__}")
        if ppo_kwargs.get("rnd_cfg") or ppo_kwargs.get("symmetry_cfg"):
            raise ValueError("ROAPPO supports neither RND nor symmetry augmentation")
        if len(reg_coef_schedule) != 4:
            raise ValueError(f"reg_coef_schedule is [start, end, t0, T], got {reg_coef_schedule}")
        if student_rollout_every < 1:
            raise ValueError(f"student_rollout_every must be >= 1, got {student_rollout_every}")
        super().__init__(actor, critic, storage, **ppo_kwargs)
        self.reg_coef_schedule = tuple(float(v) for v in reg_coef_schedule)
        self.student_rollout_every = student_rollout_every
        self._policy_params = actor.policy_parameters()
        self._student_params = actor.student_parameters()
        # PPO's optimizer must not hold the student encoder: that one has its own
        self.optimizer = resolve_optimizer(ppo_kwargs.get("optimizer", "adam"))(
            chain(self._policy_params, self.critic.parameters()), lr=self.learning_rate
        )  # type: ignore[operator]
        self.adaptation_optimizer = torch.optim.Adam(self._student_params, lr=adaptation_learning_rate)
        self.iteration = 0
        self._set_rollout_mode()

    @property
    def student_rollout(self) -> bool:
        """Whether the current iteration rolls out with the student latent (and trains only the student)."""
        return (self.iteration + 1) % self.student_rollout_every == 0

    @property
    def reg_coef(self) -> float:
        """lambda of the current iteration."""
        return regularization_coef(self.iteration, self.reg_coef_schedule)

    def update(self) -> dict[str, float]:
        losses = self._adaptation_update() if self.student_rollout else self._policy_update()
        losses["lambda"] = self.reg_coef
        self.storage.clear()
        self.iteration += 1
        self._set_rollout_mode()
        return losses

    def save(self) -> dict:
        saved = super().save()
        saved["adaptation_optimizer_state_dict"] = self.adaptation_optimizer.state_dict()
        saved["roa_iteration"] = self.iteration
        return saved

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        if load_cfg is None:
            load_cfg = {"actor": True, "critic": True, "optimizer": True, "iteration": True}
        load_iteration = super().load(loaded_dict, load_cfg, strict)
        if load_cfg.get("optimizer"):
            self.adaptation_optimizer.load_state_dict(loaded_dict["adaptation_optimizer_state_dict"])
        if load_iteration:
            self.iteration = loaded_dict["roa_iteration"]
        self._set_rollout_mode()
        return load_iteration

    def _set_rollout_mode(self) -> None:
        self._raw_actor.latent_mode = "student" if self.student_rollout else "teacher"

    def _mini_batches(self) -> Iterator[RolloutStorage.Batch]:
        return self.storage.recurrent_mini_batch_generator(self.num_mini_batches, self.num_learning_epochs)

    def _policy_update(self) -> dict[str, float]:
        actor, coef = self._raw_actor, self.reg_coef
        totals = dict.fromkeys(("value", "surrogate", "entropy", "regularization"), 0.0)
        # Leftover student gradients would otherwise be all-reduced with PPO's
        self.adaptation_optimizer.zero_grad()
        for batch in self._mini_batches():
            advantages = batch.advantages
            if self.normalize_advantage_per_mini_batch:
                advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
            with torch.autocast(device_type=torch.device(self.device).type, enabled=self.use_mixed_precision,
                                dtype=torch.bfloat16):
                self.actor(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[0],
                           stochastic_output=True)
                log_prob = self.actor.get_output_log_prob(batch.actions)  # type: ignore[arg-type]
                values = self.critic(batch.observations, masks=batch.masks, hidden_state=batch.hidden_states[1])
                entropy = self.actor.output_entropy.mean()
                self._adapt_learning_rate(batch.old_distribution_params, self.actor.output_distribution_params)
                surrogate = self._surrogate_loss(log_prob, batch.old_actions_log_prob, advantages)
                value = self._value_loss(values, batch.values, batch.returns)
                regularization = regularization_loss(actor.z_teacher, actor.z_student)  # type: ignore[arg-type]
                loss = (surrogate + self.value_loss_coef * value - self.entropy_coef * entropy
                        + coef * regularization)
            self.optimizer.zero_grad()
            loss.backward()
            if self.is_multi_gpu:
                self.reduce_parameters()
            nn.utils.clip_grad_norm_(self._policy_params, self.max_grad_norm)
            nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
            self.optimizer.step()
            for key, term in zip(totals, (value, surrogate, entropy, regularization)):
                totals[key] += term.item()
        obs = self.storage.observations.flatten(0, 1)
        actor.update_normalization(obs)
        self._raw_critic.update_normalization(obs)
        updates = self.num_learning_epochs * self.num_mini_batches
        return {key: total / updates for key, total in totals.items()}

    def _adaptation_update(self) -> dict[str, float]:
        actor, total = self._raw_actor, 0.0
        for batch in self._mini_batches():
            with torch.no_grad():
                target = actor.teacher_latent(batch.observations, batch.masks, batch.hidden_states[0])
            loss = adaptation_loss(target, actor.student_latent(batch.observations, batch.masks,
                                                                batch.hidden_states[0]))
            self.adaptation_optimizer.zero_grad()
            loss.backward()
            if self.is_multi_gpu:
                reduce_gradients_in_buckets(self._student_params, self.gpu_world_size, self.grad_reduce_bucket_mb)
            nn.utils.clip_grad_norm_(self._student_params, self.max_grad_norm)
            self.adaptation_optimizer.step()
            total += loss.item()
        return {"adaptation": total / (self.num_learning_epochs * self.num_mini_batches)}

    def _surrogate_loss(self, log_prob: torch.Tensor, old_log_prob: torch.Tensor,
                        advantages: torch.Tensor) -> torch.Tensor:
        ratio = torch.exp(log_prob - old_log_prob.squeeze(-1))
        advantages = advantages.squeeze(-1)
        clipped = torch.clamp(ratio, 1.0 - self.clip_param, 1.0 + self.clip_param)
        return torch.max(-advantages * ratio, -advantages * clipped).mean()

    def _value_loss(self, values: torch.Tensor, old_values: torch.Tensor, returns: torch.Tensor) -> torch.Tensor:
        if not self.use_clipped_value_loss:
            return (returns - values).pow(2).mean()
        clipped = old_values + (values - old_values).clamp(-self.clip_param, self.clip_param)
        return torch.max((values - returns).pow(2), (clipped - returns).pow(2)).mean()

    def _adapt_learning_rate(self, old_params: tuple[torch.Tensor, ...], new_params: tuple[torch.Tensor, ...]) -> None:
        """rsl-rl's adaptive schedule: shrink or grow the step size to keep KL near desired_kl, same on all ranks."""
        if self.desired_kl is None or self.schedule != "adaptive":
            return
        with torch.inference_mode():
            kl = self.actor.get_kl_divergence(old_params, new_params).mean()
            if self.is_multi_gpu:
                torch.distributed.all_reduce(kl, op=torch.distributed.ReduceOp.SUM)
                kl /= self.gpu_world_size
            if self.gpu_global_rank == 0:
                if kl > self.desired_kl * 2.0:
                    self.learning_rate = max(1e-5, self.learning_rate / 1.5)
                elif 0.0 < kl < self.desired_kl / 2.0:
                    self.learning_rate = min(1e-2, self.learning_rate * 1.5)
            if self.is_multi_gpu:
                lr = torch.tensor(self.learning_rate, device=self.device)
                torch.distributed.broadcast(lr, src=0)
                self.learning_rate = lr.item()
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate


# -- deployment (TorchScript) -------------------------------------------------------------


class _LatentEncoder(nn.Module):
    """A frozen copy of one encoder with its own LSTM state, sized to the batch on first use."""

    def __init__(self, rnn: RNN, head: nn.Linear) -> None:
        super().__init__()
        self.lstm = copy.deepcopy(rnn.rnn).cpu()
        self.head = copy.deepcopy(head).cpu()
        empty = torch.zeros(self.lstm.num_layers, 0, self.lstm.hidden_size)
        self.register_buffer("h", empty)
        self.register_buffer("c", empty.clone())

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.h.shape[1] != x.shape[0]:
            self.h = torch.zeros(self.lstm.num_layers, x.shape[0], self.lstm.hidden_size, dtype=x.dtype,
                                 device=x.device)
            self.c = torch.zeros_like(self.h)
        out, (h, c) = self.lstm(x.unsqueeze(0), (self.h, self.c))
        # Detached so that a caller without no_grad does not grow one autograd graph over the episode
        self.h, self.c = h.detach(), c.detach()
        return self.head(out.squeeze(0))

    @torch.jit.export
    def reset(self, dones: torch.Tensor | None = None) -> None:
        if dones is None:
            self.h = torch.zeros_like(self.h)
            self.c = torch.zeros_like(self.c)
        elif self.h.shape[1] == dones.shape[0]:
            keep = (dones == 0).to(self.h.dtype).view(1, -1, 1)
            self.h = self.h * keep
            self.c = self.c * keep


def _deterministic_head(actor: ROAActor) -> nn.Module:
    if actor.distribution is None:
        return nn.Identity()
    return actor.distribution.as_deterministic_output_module()


class StudentPolicy(nn.Module):
    """Deployable student: forward(policy_obs (N, D)) -> mean action; reset(dones=None) clears the history."""

    def __init__(self, actor: ROAActor) -> None:
        super().__init__()
        self.normalizer = copy.deepcopy(actor.policy_normalizer).cpu()
        self.encoder = _LatentEncoder(actor.student_rnn, actor.student_head)
        self.mlp = copy.deepcopy(actor.mlp).cpu()
        self.deterministic_output = _deterministic_head(actor)

    def forward(self, policy_obs: torch.Tensor) -> torch.Tensor:
        x = self.normalizer(policy_obs)
        return self.deterministic_output(self.mlp(torch.cat([x, self.encoder(x)], dim=-1)))

    @torch.jit.export
    def reset(self, dones: torch.Tensor | None = None) -> None:
        self.encoder.reset(dones)


class TeacherPolicy(nn.Module):
    """Privileged teacher: forward(policy_obs, privileged) -> mean action; reset(dones=None) clears the history."""

    def __init__(self, actor: ROAActor) -> None:
        super().__init__()
        self.policy_normalizer = copy.deepcopy(actor.policy_normalizer).cpu()
        self.privileged_normalizer = copy.deepcopy(actor.privileged_normalizer).cpu()
        self.encoder = _LatentEncoder(actor.teacher_rnn, actor.teacher_head)
        self.mlp = copy.deepcopy(actor.mlp).cpu()
        self.deterministic_output = _deterministic_head(actor)

    def forward(self, policy_obs: torch.Tensor, privileged: torch.Tensor) -> torch.Tensor:
        z = self.encoder(self.privileged_normalizer(privileged))
        return self.deterministic_output(self.mlp(torch.cat([self.policy_normalizer(policy_obs), z], dim=-1)))

    @torch.jit.export
    def reset(self, dones: torch.Tensor | None = None) -> None:
        self.encoder.reset(dones)


def export_student(actor: ROAActor, path: str | Path) -> None:
    """Write the student as TorchScript (CPU); load it with torch.jit.load."""
    torch.jit.script(StudentPolicy(actor)).save(str(path))


def export_teacher(actor: ROAActor, path: str | Path) -> None:
    """Write the teacher as TorchScript (CPU); load it with torch.jit.load."""
    torch.jit.script(TeacherPolicy(actor)).save(str(path))
