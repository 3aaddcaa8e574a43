"""Simulator and servo-model settings (SI units), shared by every World."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

GROUND_HALF_EXTENT = 5.0  # m: half the side of the square ground box, far beyond any course
GROUND_THICKNESS = 0.1  # m: the ground box's thickness (its top is z = 0)
STANDING_GAP = 0.002  # m: a foot this close above the terrain is standing on it (World.standing_feet)


@dataclass(frozen=True)
class SimSettings:
    """Simulator and servo-model settings (SI units). Immutable; make a new one to change a value.

    Attributes:
        timestep: s, one `stepSimulation`. 240 Hz is stable for this robot; contacts do not
            improve at 480 or 1000 Hz (DESIGN.md).
        steps_per_control: sim steps per control step; the controller runs at
            1 / (timestep * steps_per_control) = 60 Hz by default.
        servo_force: N m, the most torque a servo applies (3.0 kg-cm hobby servo). Lower it and
            crouched postures and high steps start to sag.
        servo_max_velocity: rad/s, the fastest a servo turns.
        position_gain: PyBullet POSITION_CONTROL `positionGain`: the fraction of the position
            error the motor tries to close in one time step (time constant timestep /
            position_gain = 14 ms at 240 Hz, so it depends on the timestep). Measured on the
            standing robot, 1 s settle: 0.1 (PyBullet's default) leaves 13.8 mrad of standing
            error and lags a 3 mrad-per-control-step target ramp by 7.9 mrad; 0.3 leaves 3.3 mrad
            and lags 1.4 mrad, reaches the velocity limit on a 0.3 rad step without overshoot;
            0.5 lags only 0.5 mrad but its joint-torque jitter doubles (std 5% of the cap) and
            peaks reach 96% of the cap on three legs; 1.0 jitters worse. With friction anchors on
            (below), single-foot moves with the hand-set controller reached their goal in 14/26
            training tasks at 0.3, 17 at 0.45, 23 at 0.6 and 17 at 0.8, most failures being
            support feet slipping while the servos lagged: 0.6 is the default.
        velocity_gain: PyBullet `velocityGain`, the damping toward zero joint velocity; 1.0
            (PyBullet's default) gives a pure proportional servo. Below 1 the joints chatter
            (0.5 raised joint-velocity noise at rest 1.6x, 0 tenfold).
        foot_friction: lateral friction coefficient of the four feet.
        link_friction: lateral friction of every other robot link (plastic and aluminium, lower
            than the rubber feet). It only matters once a non-foot link touches the terrain,
            which already fails a move.
        settle_time: s simulated after `reset_to_start` / `place_stance` so the robot rests.
        gravity: m/s^2, along -z.
        solver_iterations: PyBullet `numSolverIterations` (its default, 50, stated explicitly).
        contact_tolerance: m. PyBullet also reports contact points at a small positive
            distance (a foot lifting off still shows one 0.1 mm up; none at 1 mm, measured); a
            point counts as touching only at signed distance <= this.
    """

    timestep: float = 1.0 / 240.0
    steps_per_control: int = 4
    servo_force: float = 0.294
    servo_max_velocity: float = 5.0
    position_gain: float = 0.6
    velocity_gain: float = 1.0
    foot_friction: float = 1.0
    link_friction: float = 0.4
    settle_time: float = 1.0
    gravity: float = 9.81
    solver_iterations: int = 50
    contact_tolerance: float = 1e-3

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ValueError(f"SimSettings.{f.name}: expected a finite number, got {v!r}")
        positive = ("timestep", "servo_force", "servo_max_velocity", "position_gain", "foot_friction",
                    "link_friction", "contact_tolerance")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"SimSettings.{name}: expected > 0, got {getattr(self, name)!r}")
        for name in ("velocity_gain", "settle_time", "gravity"):
            if getattr(self, name) < 0:
                raise ValueError(f"SimSettings.{name}: expected >= 0, got {getattr(self, name)!r}")
        for name in ("steps_per_control", "solver_iterations"):
            v = getattr(self, name)
            if int(v) != v or v < 1:
                raise ValueError(f"SimSettings.{name}: expected a positive integer, got {v!r}")

    @property
    def control_dt(self) -> float:
        """s per control step."""
        return self.timestep * self.steps_per_control

    @property
    def settle_steps(self) -> int:
        return int(round(self.settle_time / self.timestep))
