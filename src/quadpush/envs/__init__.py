"""Batched, backend-agnostic environments: locomotion (walkers) and pushing (high level)."""
