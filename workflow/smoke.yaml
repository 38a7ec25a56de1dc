# Smoke scale: the same code paths at toy sizes, for CI and a first look (minutes on a
# laptop). Merged over config.yaml: snakemake --configfile workflow/smoke.yaml ...
objects:
  variants_per_suite: 8
  unseen:
    prototypes_per_shape: 1
  coacd:
    threshold: 0.15
    max_convex_hull: 6
    preprocess_resolution: 20
    mcts_iterations: 10
    seed: 0
walker:
  episode_s: 2.0
  train:
    num_envs: 16
    iterations: 2
    num_steps_per_env: 8
    save_interval: 1
    hidden_dims: [64, 64]
  report:
    num_envs: 8
    episode_s: 3.0
    seed: 1
pushing:
  episode_s: 2.0
  train_pool_size: 16
  train:
    num_envs: 16
    iterations: 2
    num_steps_per_env: 8
    save_interval: 1
    hidden_dims: [32]
  roa:
    latent_dim: 4
    teacher_rnn_hidden_dim: 16
    student_rnn_hidden_dim: 16
    reg_coef_schedule: [0.0, 0.1, 0, 2]
    student_rollout_every: 2
    adaptation_learning_rate: 1.0e-3
  student:
    iterations: 1
evaluation:
  mcap_episodes: 1
