"""rsl-rl-lib 5.x runner configuration from our config.yaml training sections."""

from __future__ import annotations

import math
from typing import Any


def runner_config(train: dict[str, Any], obs_groups: dict[str, list[str]], actor: dict[str, Any] | None = None,
                  critic: dict[str, Any] | None = None, algorithm: dict[str, Any] | None = None) -> dict[str, Any]:
    """The `train_cfg` dict of OnPolicyRunner; `actor`/`critic`/`algorithm` override the MLP/PPO defaults."""
    distribution = {"class_name": "GaussianDistribution", "init_std": train["init_noise_std"], "std_type": "scalar"}
    if "min_noise_std" in train:  # a floor the library clamps the noise to: PPO cannot shrink it below
        distribution["std_range"] = [train["min_noise_std"], math.inf]
    mlp = {"class_name": "MLPModel", "hidden_dims": list(train["hidden_dims"]), "activation": "elu",
           "obs_normalization": True}
    return {
        "num_steps_per_env": train["num_steps_per_env"],
        "save_interval": train["save_interval"],
        "obs_groups": obs_groups,
        "logger": "tensorboard",
        "check_for_nan": True,
        "algorithm": algorithm or {
            "class_name": "PPO",
            "learning_rate": train["learning_rate"],
            "entropy_coef": train["entropy_coef"],
            "num_learning_epochs": train["num_learning_epochs"],
            "num_mini_batches": train["num_mini_batches"],
            "gamma": train["gamma"],
            "lam": train["lam"],
            "desired_kl": train["desired_kl"],
            "schedule": "adaptive",
            "clip_param": 0.2,
            "value_loss_coef": 1.0,
            "max_grad_norm": 1.0,
        },
        "actor": actor or {**mlp, "distribution_cfg": distribution},
        "critic": critic or dict(mlp),
    }
