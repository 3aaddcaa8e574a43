"""The Gymnasium environments: registration, Gymnasium's own checker, seeding, the footstep MDP
behind FootstepClimb-v0, the potential-field policy through FootMove-v0 against `quadclimb move`,
and vectorised use."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import quadclimb
from quadclimb.config import load_terrain, resolve_obstacle
from quadclimb.envs import OBSERVATION_NAMES, FootMoveEnv, FootstepClimbEnv
from quadclimb.envs.common import default_params_path
from quadclimb.envs.foot_move import OBS_FOOT, OBS_GOAL, OBS_STATE
from quadclimb.highlevel.features import FEATURE_NAMES
from quadclimb.highlevel.mdp import FootstepMDP
from quadclimb.lowlevel import PotentialFieldPolicy, load_params
from quadclimb.lowlevel.inspect import run_single_move
from quadclimb.lowlevel.move import FAILURE_KINDS, MoveLimits
from quadclimb.lowlevel.tasks import load_tasks
from quadclimb.resources import configs_dir

FOOTSTEP = "quadclimb/FootstepClimb-v0"
FOOT_MOVE = "quadclimb/FootMove-v0"


def episode(env: gym.Env, actions, seed: int | None = None) -> list:
    """reset(seed) then the actions until the episode ends: every returned value, in order."""
    out = [env.reset(seed=seed)]
    for a in actions:
        result = env.step(a)
        out.append(result)
        if result[2] or result[3]:
            break
    return out


def assert_same(a, b) -> None:
    """Bit-identical nested results (arrays, dicts, tuples, numbers, strings)."""
    assert type(a) is type(b)
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    elif isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y)
    else:
        assert a == b


def test_import_quadclimb_registers_cheaply_and_works_without_gymnasium():
    code = (
        "import sys; import quadclimb; import gymnasium; "
        "assert 'quadclimb/FootstepClimb-v0' in gymnasium.registry and 'quadclimb/FootMove-v0' in gymnasium.registry; "
        "heavy = [m for m in ('pybullet', 'quadclimb.envs', 'quadclimb.sim', 'scipy') if m in sys.modules]; "
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    blocked = "import sys; sys.modules['gymnasium'] = None; import quadclimb; print(quadclimb.__version__)"
    run = subprocess.run([sys.executable, "-c", blocked], check=True, capture_output=True, text=True)
    assert run.stdout.strip() == quadclimb.__version__


def test_make_gives_the_documented_spaces():
    with gym.make(FOOTSTEP, obstacle="step4cm") as env:
        assert isinstance(env.unwrapped, FootstepClimbEnv)
        assert env.action_space == gym.spaces.Discrete(15)
        assert env.observation_space.shape == (27,) and OBSERVATION_NAMES == FEATURE_NAMES[:-1]
        assert OBSERVATION_NAMES[-4:] == ("next_lf", "next_rf", "next_lr", "next_rr")
        obs, info = env.reset(seed=0)
        state = env.unwrapped.state
        assert np.array_equal(obs, env.unwrapped.mdp.features(state)[:-1])
        assert obs[-4:].tolist() == [1.0, 0.0, 0.0, 0.0]  # LF moves first
        assert info["state36"].shape == (36,) and np.array_equal(info["state36"][:18], state.omega)
    with gym.make(FOOT_MOVE, obstacle="flat", foot="rr", goal=(0.03, 0.01)) as env:
        assert isinstance(env.unwrapped, FootMoveEnv)
        obs, _ = env.reset()
        move = env.unwrapped.move
        assert env.action_space.shape == (12,) and np.array_equal(env.action_space.high, move.max_delta)
        assert np.array_equal(env.action_space.low, -move.max_delta)
        assert obs.shape == (43,) and env.observation_space.contains(obs)
        assert np.array_equal(obs[OBS_STATE][:18], move.omega) and np.array_equal(obs[OBS_GOAL], move.goal)
        assert obs[OBS_FOOT].tolist() == [0.0, 0.0, 0.0, 1.0]
        start = move.feet_start[3]
        assert obs[OBS_GOAL][:2] == pytest.approx(start[:2] + [0.03, 0.01], abs=1e-5)  # from the start before settling
    tasks = configs_dir() / "lowlevel" / "tasks.yaml"
    crawl = next(t for t in load_tasks(tasks) if t.posture is not None)  # a start taken from a crawl
    with gym.make(FOOT_MOVE, tasks=tasks, task=crawl.name) as env:
        obs, _ = env.reset()
        assert obs[OBS_FOOT].tolist() == np.eye(4)[crawl.foot].tolist()
        assert obs[OBS_STATE][:3] == pytest.approx(crawl.posture[:3], abs=0.01)


@pytest.mark.parametrize(
    "env_id, kwargs",
    [
        (FOOTSTEP, {"obstacle": "step2_6cm"}),
        (FOOTSTEP, {"obstacle": "step4cm", "noise": "default"}),
        (FOOT_MOVE, {"obstacle": "step4cm", "foot": "lf", "goal": (0.06, 0.0), "body_x": -0.005, "noise_seed": 1}),
    ],
)
def test_check_env_passes_without_warnings(env_id, kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, render_mode="rgb_array", **kwargs)
        check_env(env.unwrapped)
        env.reset(seed=0)
        frame = env.render()
        assert frame.shape == (300, 400, 3) and frame.dtype == np.uint8
        env.close()


def test_footstep_seeding_twice_gives_identical_episodes():
    actions = [7, 10, 4, 7]
    with gym.make(FOOTSTEP, obstacle="step2_6cm", noise="default") as env:
        first = episode(env, actions, seed=7)
        second = episode(env, actions, seed=7)
        assert_same(first, second)
        assert first[0][1]["scenario_seed"] == 7 and len(first) > 2
        other = episode(env, actions[:1], seed=8)
        assert not np.array_equal(other[0][0], first[0][0])  # another scenario, another start
    with gym.make(FOOTSTEP, obstacle="step2_6cm", noise="default") as fresh:  # a new env, the same draw
        assert_same(episode(fresh, actions, seed=7), first)


def test_footstep_step_is_the_planners_transition_and_lookahead_leaves_the_episode():
    cfg = load_terrain(resolve_obstacle("step4cm"))
    mdp = FootstepMDP(cfg, load_params(default_params_path()))
    with gym.make(FOOTSTEP, obstacle="step4cm") as env:
        env.reset()
        env.step(4)
        obs, _ = env.reset()  # a second episode starts where `quadclimb plan` does, too
        root = mdp.root()
        assert np.array_equal(obs, mdp.features(root)[:-1])
        ahead = env.unwrapped.lookahead(9)
        env.unwrapped.lookahead(3)  # another successor in between must not matter
        obs, reward, terminated, truncated, info = env.step(9)
        planned = mdp.step(root, mdp.actions(root)[9])
        assert reward == planned.reward and info["reward_parts"] == planned.info["record"].reward_parts
        assert reward == sum(info["reward_parts"].values())
        assert np.array_equal(obs, mdp.features(planned.state)[:-1])
        assert (terminated, truncated, info["status"], info["foot"]) == (False, False, "reached", "lf")
        assert_same(ahead, (obs, reward, terminated, truncated, info))
    mdp.close()
    # Under noise the lookahead is the planner's noise-free model and leaves the episode's noise alone.
    with gym.make(FOOTSTEP, obstacle="step4cm", noise="default") as a, gym.make(FOOTSTEP, obstacle="step4cm", noise="default") as b:
        a.reset(seed=3)
        b.reset(seed=3)
        a.unwrapped.lookahead(9)
        assert_same(a.step(9), b.step(9))


def test_footstep_action_grid_sets_the_action_space_and_max_steps_truncates():
    with gym.make(FOOTSTEP, obstacle="flat", stride_dx=(0.01, 0.03), stride_dy=(0.0,), max_steps=2) as env:
        assert env.action_space == gym.spaces.Discrete(2)
        env.reset()
        actions = env.unwrapped.mdp.actions(env.unwrapped.state)
        assert [a.offset for a in actions] == [(0.01, 0.0), (0.03, 0.0)]
        _, _, terminated, truncated, info = env.step(1)
        assert (terminated, truncated, info["status"]) == (False, False, "reached")
        assert info["target"].tolist() == list(actions[1].target)
        _, _, terminated, truncated, info = env.step(0)
        assert (terminated, truncated, info["steps"]) == (False, True, 2)
        with pytest.raises(RuntimeError, match="reset"):
            env.step(0)
        env.reset()
        with pytest.raises(ValueError, match="action"):
            env.step(2)


# Three moves `quadclimb move` makes (tests/test_controller.py, tests/test_cli_lowlevel.py):
# flat ground, the front foot up onto the 4 cm step past its face, and a noisy one on the 2.6 cm step.
MOVES = [
    {"obstacle": "flat", "foot": "rr", "goal": (0.03, 0.0)},
    {"obstacle": "step4cm", "foot": "lf", "goal": (0.06, 0.0), "body_x": -0.005},
    {"obstacle": "step2_6cm", "foot": "rf", "goal": (0.05, 0.0), "noise_seed": 5},
]


@pytest.mark.parametrize("move", MOVES, ids=[m["obstacle"] for m in MOVES])
def test_potential_field_policy_through_foot_move_equals_quadclimb_move(move):
    # What `quadclimb move --obstacle ... --foot ... --goal ... [--body-x] [--noise-seed]` runs.
    reference, _ = run_single_move(move["obstacle"], move["foot"], move["goal"], move.get("body_x"), None, None, None,
                                   default_params_path(), move.get("noise_seed"), None)
    assert reference.reached
    with gym.make(FOOT_MOVE, **move) as env:
        policy = PotentialFieldPolicy(env)
        for _ in range(2):  # a second episode of the same env is the same move
            obs, info = env.reset()
            rewards, done = [], False
            while not done:
                obs, reward, terminated, truncated, info = env.step(policy(obs))
                rewards.append(reward)
                done = terminated or truncated
            outcome = env.unwrapped.move.outcome()
            assert (info["status"], terminated, truncated) == ("reached", True, False)
            assert outcome.status == reference.status and outcome.control_steps == reference.control_steps == len(rewards)
            assert outcome.duration == reference.duration == info["duration_s"]
            assert np.array_equal(outcome.targets, reference.targets)  # servo targets bit for bit
            assert np.array_equal(outcome.base_positions, reference.base_positions)
            assert info["move_reward"] == reference.reward.total and info["move_reward_parts"] == reference.reward.parts
            assert sum(rewards) == pytest.approx(reference.reward.total, abs=1e-12)
            assert all(r == pytest.approx(-1 / 60, abs=1e-12) for r in rewards[:-1])


def test_foot_move_reward_split_and_failure_kinds():
    # A goal 25 cm away cannot be reached: the move ends in a failure kind, the penalty in the last step.
    limits = MoveLimits(max_duration=0.5)
    with gym.make(FOOT_MOVE, obstacle="flat", foot="lf", goal=(0.25, 0.0), limits=limits) as env:
        policy = PotentialFieldPolicy(env)
        obs, _ = env.reset()
        total, parts, done = 0.0, {}, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(policy(obs))
            total += reward
            for k, v in info["reward_parts"].items():
                parts[k] = parts.get(k, 0.0) + v
            done = terminated or truncated
        assert info["status"] in FAILURE_KINDS and truncated == (info["status"] == "time_limit") != terminated
        assert info["reward_parts"]["failure"] == info["move_reward_parts"]["failure"] < 0
        assert total == pytest.approx(info["move_reward"], abs=1e-12)
        assert parts == pytest.approx(info["move_reward_parts"], abs=1e-12)
        with pytest.raises(RuntimeError, match="ended"):
            env.step(np.zeros(12))


def test_foot_move_seeding_twice_gives_identical_episodes():
    with gym.make(FOOT_MOVE, obstacle="step2_6cm", foot="rf", goal=(0.05, 0.0), noise_seed=3) as env:
        env.action_space.seed(0)
        actions = [env.action_space.sample() * 0.2 for _ in range(40)]
        first = episode(env, actions, seed=11)
        assert len(first) > 10
        assert_same(first, episode(env, actions, seed=11))


def test_both_run_in_async_vector_envs():
    for env_id, kwargs, steps in ((FOOT_MOVE, {"obstacle": "flat"}, 5), (FOOTSTEP, {"obstacle": "flat"}, 2)):
        envs = gym.make_vec(env_id, num_envs=2, vectorization_mode="async", vector_kwargs={"context": "spawn"}, **kwargs)
        try:
            obs, _ = envs.reset(seed=[0, 0])
            assert obs.shape == (2, *envs.single_observation_space.shape) and np.array_equal(obs[0], obs[1])
            for _ in range(steps):
                action = np.stack([envs.single_action_space.sample()] * 2) if env_id == FOOT_MOVE else np.array([7, 7])
                obs, reward, terminated, truncated, _ = envs.step(action)
                assert np.array_equal(obs[0], obs[1]) and reward[0] == reward[1]
        finally:
            envs.close()
