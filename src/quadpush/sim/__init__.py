"""Batched physics: one backend interface, MuJoCo C (CPU) and MuJoCo Warp (GPU) behind it."""
