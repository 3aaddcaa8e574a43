"""The one noise model: how the world a rollout or replay runs in differs from the nominal one.

PEGASUS (Ng & Jordan, 2000) turns a noisy simulator into a deterministic objective by fixing, in
advance, the random numbers of a set of scenarios. A `Scenario` is one such frozen draw; training
(policy search), evaluation and noisy open-loop replay all draw it with `draw_scenario` and put
it into a World with `apply_scenario`, so each factor is applied once and in one way:
- friction: the terrain's lateral friction times `friction_scale`. PyBullet multiplies the two
  surfaces' coefficients of a contact pair, so this scales every foot-terrain (and link-terrain)
  pair exactly once: the documented x U(0.8, 1.2) is the true range of the combined coefficient;
- body mass times `mass_scale` (inertia scaled with it);
- servo targets: Gaussian noise of std `servo_noise_std` on every target sent, drawn from
  `Scenario.rng()` by the caller of `set_targets` (the move loop, the replay);
- start posture: `joint_perturbation` added to the initial joint angles (rollouts only; a replay
  starts from the plan's recorded state).
The same seed gives the same scenario, whatever process draws it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadclimb.sim import World


@dataclass(frozen=True)
class NoiseModel:
    """How much the simulator is perturbed in each scenario (standard deviations or ranges)."""

    servo_noise_std: float = 0.002  # rad, Gaussian noise on every commanded servo target
    friction_range: tuple[float, float] = (0.8, 1.2)  # multiplier on every contact pair's friction
    joint_perturbation_std: float = 0.01  # rad, added to the initial stance's joint angles
    mass_range: tuple[float, float] = (0.95, 1.05)  # multiplier on the body link's mass


@dataclass(frozen=True)
class Scenario:
    """One frozen draw of the simulator's randomness. `seed` also seeds the per-step servo noise
    of the move itself (`rng()`, passed to `move_foot` as its Generator)."""

    seed: int
    servo_noise_std: float
    friction_scale: float
    joint_perturbation: tuple[float, ...]  # 12 rad
    mass_scale: float

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence([self.seed, 1]))


NOMINAL_JOINT_PERTURBATION = (0.0,) * 12


def nominal_scenario(seed: int = 0) -> Scenario:
    """No noise at all (the planner's world)."""
    return Scenario(seed, 0.0, 1.0, NOMINAL_JOINT_PERTURBATION, 1.0)


def draw_scenario(seed: int, noise: NoiseModel = NoiseModel()) -> Scenario:
    """The scenario of `seed`: friction, joint perturbation and mass drawn in that order from a
    Generator of `SeedSequence([seed, 0])`."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0]))
    return Scenario(
        seed=seed,
        servo_noise_std=noise.servo_noise_std,
        friction_scale=float(rng.uniform(*noise.friction_range)),
        joint_perturbation=tuple(float(v) for v in rng.normal(0.0, noise.joint_perturbation_std, 12)),
        mass_scale=float(rng.uniform(*noise.mass_range)),
    )


def make_scenarios(seed: int, count: int, noise: NoiseModel = NoiseModel()) -> list[Scenario]:
    """`count` scenarios from one seed. Scenario 0 is always noise-free, so a search also keeps
    the nominal simulator in view."""
    scenarios = []
    for k in range(count):
        scenario_seed = int(np.random.SeedSequence([seed, k]).generate_state(1)[0])
        scenarios.append(nominal_scenario(scenario_seed) if k == 0 else draw_scenario(scenario_seed, noise))
    return scenarios


def apply_scenario(world: World, scenario: Scenario) -> None:
    """Put the scenario's dynamics parameters into `world`: the terrain friction scaled once (the
    feet and other links keep their nominal coefficients) and the body mass. These are not part
    of a saved state, so call it before every rollout, after or before a restore alike."""
    world.set_friction(
        foot=world.settings.foot_friction,
        terrain=world.cfg.friction * scenario.friction_scale,
        links=world.settings.link_friction,
    )
    world.set_body_mass(world.robot.body.mass * scenario.mass_scale)
