"""Experiment suites: the paper's evaluation and its baselines, rerun with one command."""
