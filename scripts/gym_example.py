"""Run two policies through the `quadclimb/FootstepClimb-v0` Gymnasium environment and print
their returns: the shipped value function's one-step greedy policy and a random one.

Greedy (eq. 7): a = argmax_a R(s, a) + γ V̂(s'), with V̂(s') = θᵀφ(s') from
`configs/params/value.yaml` (the observation is φ without its constant `bias`, so
V̂ = θ[:-1]·obs' + θ[-1]) and no future value after a terminal s' (the goal, or a failed move), as
the fit and the planner's search assume. The successors s' come from the environment's own
`lookahead(a)`: each of the 15 placements simulated from the current state in the planner's
noise-free world, leaving the episode as it was (16 simulated footsteps per step taken).
Ties go to the first action. Random: uniform actions from `action_space.sample()`, seeded.

    .venv/bin/python scripts/gym_example.py [--obstacle step2_6cm] [--random-episodes 3]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

import quadclimb  # noqa: F401  (registers the quadclimb/ environments)
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.value import load_value
from quadclimb.resources import configs_dir


def greedy_policy(value_path):
    theta = load_value(value_path, FEATURE_NAMES).theta

    def act(env: gym.Env, obs: np.ndarray) -> int:
        base = env.unwrapped
        gamma = base.mdp.settings.gamma
        scores = []
        for a in range(base.action_space.n):
            next_obs, reward, terminated, _, _ = base.lookahead(a)
            future = 0.0 if terminated else gamma * float(theta[:-1] @ next_obs + theta[-1])
            scores.append(reward + future)
        return int(np.argmax(scores))

    return act


def random_action(env: gym.Env, obs: np.ndarray) -> int:
    return int(env.action_space.sample())  # seeded by run_episode


def run_episode(env: gym.Env, act, seed: int) -> tuple[float, float, int, str]:
    """(return, discounted return, footsteps, how it ended)."""
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    gamma = env.unwrapped.mdp.settings.gamma
    ret = disc = 0.0
    for k in range(10**6):
        obs, reward, terminated, truncated, info = env.step(act(env, obs))
        ret += reward
        disc += gamma**k * reward
        if terminated or truncated:
            end = "climbed" if info["success"] else ("truncated" if truncated else f"move failed ({info['status']})")
            return ret, disc, info["steps"], end
    raise AssertionError("unreachable")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--obstacle", default="step2_6cm")
    parser.add_argument("--random-episodes", type=int, default=3)
    args = parser.parse_args()
    env = gym.make("quadclimb/FootstepClimb-v0", obstacle=args.obstacle)
    print(f"FootstepClimb-v0 on {args.obstacle}: {env.action_space}, observation {env.observation_space.shape}")
    policies = [("greedy (eq. 7, shipped value)", greedy_policy(configs_dir() / "params" / "value.yaml"), 0)]
    policies += [(f"random (seed {s})", random_action, s) for s in range(args.random_episodes)]
    for name, act, seed in policies:
        start = time.perf_counter()
        ret, disc, steps, end = run_episode(env, act, seed)
        print(f"{name:32s} return {ret:+8.2f}  discounted {disc:+8.2f}  {steps:2d} footsteps  {end}  "
              f"({time.perf_counter() - start:.0f} s)")
    env.close()


if __name__ == "__main__":
    main()
