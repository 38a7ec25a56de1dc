"""Whole-body quadrupedal pushing across geometry and physics variation, reproduced."""

from quadpush.numerics import pin_cpu_kernels

pin_cpu_kernels()  # before torch or numpy's BLAS load: see quadpush.numerics

__version__ = "0.1.0"
