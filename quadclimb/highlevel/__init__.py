"""The footstep planner (paper section IV): actions and reward of the footstep MDP, state
features, labelling, value fitting and beam search."""
