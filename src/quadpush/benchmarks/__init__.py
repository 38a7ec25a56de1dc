"""Benchmark scripts that print their figures (python -m quadpush.benchmarks.<name>)."""
