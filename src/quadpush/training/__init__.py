"""Policy training with rsl-rl-lib: walkers (PPO) and pushing policies (ROA)."""
