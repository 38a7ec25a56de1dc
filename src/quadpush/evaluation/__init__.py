"""Evaluation of trained policies: walker tracking reports, pushing suites."""
