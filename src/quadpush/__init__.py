"""Whole-body quadrupedal pushing across geometry and physics variation, reproduced."""

__version__ = "0.1.0"
