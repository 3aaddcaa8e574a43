"""Baseline planners the paper compares the footstep planner against (section V)."""
