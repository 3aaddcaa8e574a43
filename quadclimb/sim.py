"""The simulated robot and terrain: one PyBullet client per `World`, built once, reset cheaply.

A `World` owns exactly one DIRECT-mode PyBullet client. Its integer id is `world.client` and is
passed as `physicsClientId=` on every call; there is no module-level simulator state, so any
number of worlds can live in one process (one per policy-search scenario, say).

What is built (once, in `World.__init__`):
- the ground, a large thin box whose top is the plane z = 0 (obstacle 0, as in `terrain.py`);
- the terrain boxes in file order (obstacles 1..K), each yawed by `yaw_deg` about world z;
- the robot from `robot.urdf_path` with `URDF_USE_INERTIA_FROM_FILE` and no self-collision.
Joint and link indices are looked up by name, so the state order is `robot.joint_names` whatever
order PyBullet numbers them in.

Servo model (DESIGN.md "The robot"): each of the 12 revolute joints is a PyBullet POSITION_CONTROL
motor. Per time step its commanded joint velocity is
    v_cmd = position_gain * (target - q) / timestep + velocity_gain * (0 - qdot) + qdot,
clamped to +-servo_max_velocity, and the solver may spend at most servo_force * timestep of
impulse to reach it. A servo without enough torque therefore simply does not reach its target.
`setJointMotorControlArray` has no `maxVelocity` in PyBullet 3.2.7, but the velocity clamp is a
property of the motor object that persists until changed: it is set once per joint with
`setJointMotorControl2` at build time and the hot path then uses the array call (1.9 us against
11.5 us for 12 `setJointMotorControl2` calls, measured). `tests/test_sim.py` checks the clamp
still holds after array calls and after a restore.

Friction: PyBullet gives every link and created body a lateral friction of 0.5 unless told
otherwise; here every robot link, the ground and every box get an explicit value (feet
`foot_friction`, other robot links `link_friction`, terrain the config's `friction`). Bullet
combines two surfaces' coefficients by multiplying them, so foot 1.0 on terrain 0.8 slides at 0.8.
Rolling and spinning friction are PyBullet's 0: a point foot pivots freely.

Determinism: `snapshot`/`restore` use PyBullet's in-memory saveState/restoreState, which restore
contact caches too, so a restored run is bit-identical to the first. Motor targets are not part of
the saved state (DESIGN.md): `restore` re-issues the snapshot's targets. `compact_state` is the
plain-array form for handing a state to another World (another process). Two worlds given the
same compact state run bit-identically whatever their own histories (tested). PyBullet 3.2.7
already drops a body's cached contacts when it is reset; `set_compact_state` also restores a
contact-free state saved at build time first (6 us), so that does not rest on an implementation
detail. The sending world's own continuation, which keeps its warm-started contact impulses, is
not part of this promise: over 300 wiggling control steps it drifted 7 mm / mrad apart (measured).

Noise: the World adds none. Servo target noise is the caller's job (`lowlevel` draws it from its
own `numpy.random.Generator` before `set_targets`), so everything here is deterministic given the
calls made. Friction and body mass can be changed for a scenario with `set_friction` and
`set_body_mass`; those are dynamics parameters, not state, so `restore` does not undo them.

Units: SI (m, kg, s, rad, N m) throughout; PyBullet quaternions are (x, y, z, w).
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pybullet

from quadclimb.config import TerrainConfig
from quadclimb.kinematics import stance_ik
from quadclimb.robot import N_JOINTS, RobotModel, load_robot, nominal_stance, rpy_matrix
from quadclimb.terrain import Terrain

GROUND_HALF_EXTENT = 5.0  # m: half the side of the square ground box, far beyond any course
GROUND_THICKNESS = 0.1  # m: the ground box's thickness (its top is z = 0)
STANDING_GAP = 0.002  # m: a foot this close above the terrain is standing on it (World.standing_feet)
_BUILD_HEIGHT = 0.5  # m: the robot is loaded this high, clear of everything, until first placed

_GROUND_RGBA = (0.62, 0.64, 0.60, 1.0)
_BOX_RGBA = (0.80, 0.62, 0.38, 1.0)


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


@dataclass(frozen=True)
class Contacts:
    """Robot-terrain contacts after the last sim step (points within `contact_tolerance`).

    Attributes:
        feet: (4,) bool, foot i touches the ground or a box.
        non_foot_links: sorted names of the robot links other than feet touching terrain.
        foot_obstacles: per foot, the sorted obstacle indices it touches (0 ground, 1..K boxes
            in file order, as in `terrain.Terrain`).
        foot_forces: (4,) N, summed normal force on each foot.
    """

    feet: np.ndarray
    non_foot_links: tuple[str, ...]
    foot_obstacles: tuple[tuple[int, ...], ...]
    foot_forces: np.ndarray

    @property
    def n_feet(self) -> int:
        return int(self.feet.sum())


@dataclass(frozen=True)
class Snapshot:
    """An in-memory saved state of one World (valid only in the client that made it)."""

    state_id: int
    client: int
    targets: np.ndarray  # (12,) rad, motor targets at the time (not part of PyBullet's state)
    steps: int  # sim steps elapsed since the last reset
    time: float  # s, the same as steps * timestep


_COMPACT_SHAPES = {
    "base_pos": (3,),
    "base_quat": (4,),
    "base_lin_vel": (3,),
    "base_ang_vel": (3,),
    "q": (N_JOINTS,),
    "qdot": (N_JOINTS,),
    "targets": (N_JOINTS,),
}


@dataclass(frozen=True, eq=False)
class CompactState:
    """The whole dynamic state of the robot as plain arrays, for another World or process.

    Attributes (read-only float64 arrays): base_pos (3,) m world COM of the body; base_quat (4,)
    xyzw; base_lin_vel (3,) m/s and base_ang_vel (3,) rad/s in the world frame; q, qdot (12,)
    rad, rad/s in `robot.joint_names` order; targets (12,) rad motor targets; time s since the
    last reset.
    """

    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    targets: np.ndarray
    time: float

    def __post_init__(self) -> None:
        for name, shape in _COMPACT_SHAPES.items():
            a = np.array(getattr(self, name), dtype=float)
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise ValueError(f"CompactState.{name}: expected {shape} finite numbers, got {a.shape}")
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "time", float(self.time))

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and floats (JSON/YAML-ready; Python floats round-trip bit-exactly)."""
        d: dict[str, Any] = {name: getattr(self, name).tolist() for name in _COMPACT_SHAPES}
        d["time"] = self.time
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CompactState:
        expected = set(_COMPACT_SHAPES) | {"time"}
        if set(d) != expected:
            raise ValueError(f"CompactState: expected keys {sorted(expected)}, got {sorted(d)}")
        return cls(**{k: d[k] for k in expected})

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, CompactState):
            return NotImplemented
        return self.time == other.time and all(
            np.array_equal(getattr(self, n), getattr(other, n)) for n in _COMPACT_SHAPES
        )


@dataclass(frozen=True)
class Camera:
    """A look-at camera (PyBullet's yaw/pitch convention).

    `target` (3,) m, the point looked at; `distance` m from it; `yaw_deg` the heading of the view
    direction: -90 looks along +x (from behind the robot), 0 along +y, 180 along -y (from the
    robot's left); `pitch_deg` negative looks down; `fov_deg` the vertical field of view.
    """

    target: tuple[float, float, float]
    distance: float = 0.6
    yaw_deg: float = 45.0
    pitch_deg: float = -30.0
    fov_deg: float = 45.0


def _disconnect(client: int) -> None:
    try:
        pybullet.disconnect(physicsClientId=client)
    except pybullet.error:  # already gone (e.g. interpreter shutdown order)
        pass


class World:
    """One PyBullet DIRECT client holding the ground, the terrain boxes and the robot.

    Built once; `reset_to_start`, `place_stance`, `restore` and `set_compact_state` reset it. The
    constructor leaves the robot standing, settled, at the terrain's start pose.

    Args:
        terrain_cfg: the validated terrain (boxes, start pose, friction).
        robot: the robot description; `load_robot()` (the shipped URDF) if None.
        settings: simulator and servo settings.
    """

    def __init__(
        self,
        terrain_cfg: TerrainConfig,
        robot: RobotModel | None = None,
        settings: SimSettings = SimSettings(),
    ) -> None:
        self.cfg = terrain_cfg
        self.robot = robot if robot is not None else load_robot()
        self.settings = settings
        self.terrain = Terrain.from_config(terrain_cfg)
        self.client: int = pybullet.connect(pybullet.DIRECT)
        # Disconnect when the World is garbage-collected even if close() is never called; the
        # finalizer must not hold a reference to self.
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        try:
            self._build()
        except BaseException:
            self.close()
            raise
        self.reset_to_start()

    # ----------------------------------------------------------------------------------------
    # Building
    def _build(self) -> None:
        s, c = self.settings, self.client
        pybullet.setGravity(0.0, 0.0, -s.gravity, physicsClientId=c)
        pybullet.setTimeStep(s.timestep, physicsClientId=c)
        # Sorted overlapping pairs make the solver order independent of creation history.
        pybullet.setPhysicsEngineParameter(
            numSolverIterations=int(s.solver_iterations), deterministicOverlappingPairs=1, physicsClientId=c
        )
        cfg = self.cfg
        # Ground: a box rather than GEOM_PLANE so that TinyRenderer draws it; centred on the course.
        centre_x = 0.5 * (cfg.start_x + cfg.goal_x)
        ground = self._make_box(
            (centre_x, cfg.start_y, -0.5 * GROUND_THICKNESS),
            (2 * GROUND_HALF_EXTENT, 2 * GROUND_HALF_EXTENT, GROUND_THICKNESS),
            0.0,
            _GROUND_RGBA,
        )
        self.terrain_bodies: tuple[int, ...] = (ground,) + tuple(
            self._make_box(b.center, b.size, b.yaw_rad, _BOX_RGBA) for b in cfg.boxes
        )
        self._obstacle_of_body = {bid: k for k, bid in enumerate(self.terrain_bodies)}

        self.robot_id: int = pybullet.loadURDF(
            str(self.robot.urdf_path),
            basePosition=(cfg.start_x, cfg.start_y, _BUILD_HEIGHT),
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
            physicsClientId=c,
        )
        self._map_indices()
        # A resting robot must never fall asleep: a sleeping body would behave differently from
        # an awake copy given the same state.
        pybullet.changeDynamics(
            self.robot_id, -1, activationState=pybullet.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c
        )
        # Friction anchors hold a resting contact where it first touched. Without them Bullet's
        # sphere-on-box contacts creep: a robot standing still on three legs slid its feet
        # ~5 mm/s (measured), which is solver drift, not physics.
        for fid in self._foot_ids:
            pybullet.changeDynamics(self.robot_id, fid, frictionAnchor=1, physicsClientId=c)
        for bid in self.terrain_bodies:
            pybullet.changeDynamics(bid, -1, frictionAnchor=1, physicsClientId=c)
        self._base_mass, self._base_inertia = self._dynamics(-1)
        self._friction = {"foot": None, "links": None, "terrain": None}
        self.set_friction(foot=s.foot_friction, links=s.link_friction, terrain=cfg.friction)

        self._forces = [float(s.servo_force)] * N_JOINTS
        self._kp = [float(s.position_gain)] * N_JOINTS
        self._kd = [float(s.velocity_gain)] * N_JOINTS
        self._targets = np.zeros(N_JOINTS)
        self._scratch = np.zeros(N_JOINTS)
        q0 = [st[0] for st in pybullet.getJointStates(self.robot_id, self._joint_ids, physicsClientId=c)]
        # setJointMotorControl2 is the only call that sets the motor's velocity clamp; the clamp
        # persists, so set_targets can use the cheaper array call afterwards (module docstring).
        for k, j in enumerate(self._joint_ids):
            pybullet.setJointMotorControl2(
                self.robot_id,
                j,
                pybullet.POSITION_CONTROL,
                targetPosition=q0[k],
                force=s.servo_force,
                maxVelocity=s.servo_max_velocity,
                positionGain=s.position_gain,
                velocityGain=s.velocity_gain,
                physicsClientId=c,
            )
        self._steps = 0
        # A state with no contact history (nothing has been stepped yet): set_compact_state
        # restores it first so a received state runs the same in every world.
        self._clean_state = pybullet.saveState(physicsClientId=c)

    def _make_box(self, center, size, yaw_rad: float, rgba) -> int:
        c = self.client
        half = [0.5 * float(v) for v in size]
        col = pybullet.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = pybullet.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=rgba, physicsClientId=c)
        return pybullet.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=col,
            baseVisualShapeIndex=vis,
            basePosition=[float(v) for v in center],
            baseOrientation=pybullet.getQuaternionFromEuler((0.0, 0.0, yaw_rad)),
            physicsClientId=c,
        )

    def _map_indices(self) -> None:
        """Joint and link indices by URDF name (PyBullet's link j is joint j's child)."""
        c, rid = self.client, self.robot_id
        joint_index, link_index, joint_type = {}, {}, {}
        for j in range(pybullet.getNumJoints(rid, physicsClientId=c)):
            info = pybullet.getJointInfo(rid, j, physicsClientId=c)
            joint_index[info[1].decode()] = j
            joint_type[info[1].decode()] = info[2]
            link_index[info[12].decode()] = j
        missing = [n for n in self.robot.joint_names if n not in joint_index]
        if missing:
            raise ValueError(f"{self.robot.urdf_path}: joints {missing} not in the loaded URDF")
        not_revolute = [n for n in self.robot.joint_names if joint_type[n] != pybullet.JOINT_REVOLUTE]
        if not_revolute:
            raise ValueError(f"{self.robot.urdf_path}: joints {not_revolute} are not revolute")
        self._joint_ids = [joint_index[n] for n in self.robot.joint_names]
        self._foot_ids = [link_index[leg.foot_link.name] for leg in self.robot.legs]
        # Body (PyBullet's base, -1) then the URDF link order: per leg coxa, femur, tibia, foot.
        self._link_ids = [link_index[n] for n in self.robot.link_names]
        self._link_name_of = {-1: self.robot.body.name, **{link_index[n]: n for n in self.robot.link_names}}
        self._leg_of_foot = {fid: i for i, fid in enumerate(self._foot_ids)}
        self._foot_set = frozenset(self._foot_ids)

    def _dynamics(self, link: int) -> tuple[float, np.ndarray]:
        info = pybullet.getDynamicsInfo(self.robot_id, link, physicsClientId=self.client)
        return float(info[0]), np.array(info[2], dtype=float)

    # ----------------------------------------------------------------------------------------
    # Lifetime
    def close(self) -> None:
        """Disconnect the client (idempotent). The World is unusable afterwards."""
        self._finalizer()

    @property
    def closed(self) -> bool:
        return not self._finalizer.alive

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ----------------------------------------------------------------------------------------
    # Placing the robot
    def reset_to_start(self) -> None:
        """Nominal stance at the terrain's start pose (x, y, yaw), each foot centre one foot radius
        above the terrain height under it, the body its nominal height above the terrain under its
        centre, zero velocities, targets = those joints; then `settle_time` simulated. Time = 0."""
        cfg = self.cfg
        stance = nominal_stance(self.robot)
        yaw = math.radians(cfg.start_yaw_deg)
        R = rpy_matrix(0.0, 0.0, yaw)
        body_xy = np.array([cfg.start_x, cfg.start_y])
        feet = stance.feet_body @ R.T
        feet[:, :2] += body_xy
        feet[:, 2] = self.terrain.height(feet[:, :2]) + self.robot.foot_radius
        body_z = float(self.terrain.height(body_xy[None])[0]) + stance.body_height
        self.place_stance((cfg.start_x, cfg.start_y, body_z), (0.0, 0.0, yaw), feet)

    def place_stance(
        self,
        body_pos: Sequence[float],
        body_rpy: Sequence[float],
        feet_world: np.ndarray,
        joint_offsets: np.ndarray | None = None,
    ) -> None:
        """Put the body at `body_pos` (3,) m with orientation `body_rpy` (3,) rad and the foot
        centres at `feet_world` (4, 3) m (joints by `kinematics.stance_ik` in the body frame),
        zero velocities, targets = those joints, then settle for `settle_time`. Time = 0.

        Raises ValueError (from stance_ik) if a foot is out of reach or beyond a joint limit.
        """
        body_pos = np.asarray(body_pos, dtype=float).reshape(3)
        body_rpy = np.asarray(body_rpy, dtype=float).reshape(3)
        feet_body = (np.asarray(feet_world, dtype=float).reshape(4, 3) - body_pos) @ rpy_matrix(*body_rpy)
        q = stance_ik(self.robot, feet_body)
        self.place_posture(np.concatenate([body_pos, body_rpy, q]), joint_offsets)

    def place_posture(
        self, omega: np.ndarray, joint_offsets: np.ndarray | None = None, targets: np.ndarray | None = None
    ) -> None:
        """Put the robot in posture Ω (18,) (base position m, roll/pitch/yaw rad, 12 joints rad),
        zero velocities, servo targets = `targets` (default: those joints), both plus
        `joint_offsets`, then settle for `settle_time`. Time = 0.

        A loaded servo sits below its target, so a posture taken from a running robot needs its
        targets too: with targets = measured joints the body sags as it settles."""
        omega = np.asarray(omega, dtype=float).reshape(18)
        body_pos, q = omega[:3], omega[6:]
        targets = q if targets is None else np.asarray(targets, dtype=float).reshape(N_JOINTS)
        if joint_offsets is not None:  # PEGASUS: a scenario's perturbation of the initial joints
            offsets = np.asarray(joint_offsets, dtype=float).reshape(N_JOINTS)
            q = np.clip(q + offsets, self.robot.lower, self.robot.upper)
            targets = np.clip(targets + offsets, self.robot.lower, self.robot.upper)
        quat = pybullet.getQuaternionFromEuler([float(v) for v in omega[3:6]])
        self._set_dynamic_state(body_pos, quat, np.zeros(3), np.zeros(3), q, np.zeros(N_JOINTS))
        self.set_targets(targets)
        self._steps = 0
        self.step(self.settings.settle_steps)
        self._steps = 0

    def _set_dynamic_state(self, pos, quat, lin_vel, ang_vel, q, qdot) -> None:
        c, rid = self.client, self.robot_id
        pybullet.resetBasePositionAndOrientation(rid, [float(v) for v in pos], [float(v) for v in quat],
                                                 physicsClientId=c)
        pybullet.resetBaseVelocity(rid, [float(v) for v in lin_vel], [float(v) for v in ang_vel],
                                   physicsClientId=c)
        pybullet.resetJointStatesMultiDof(
            rid,
            self._joint_ids,
            targetValues=[[float(v)] for v in q],
            targetVelocities=[[float(v)] for v in qdot],
            physicsClientId=c,
        )

    # ----------------------------------------------------------------------------------------
    # State
    @property
    def time(self) -> float:
        """s of simulated time since the last reset (settling excluded)."""
        return self._steps * self.settings.timestep

    @property
    def steps(self) -> int:
        """Sim steps since the last reset (settling excluded)."""
        return self._steps

    def omega(self) -> np.ndarray:
        """(18,) Ω: base position (m), roll, pitch, yaw (rad, R = Rz Ry Rx), 12 joints (rad)."""
        c, rid = self.client, self.robot_id
        pos, quat = pybullet.getBasePositionAndOrientation(rid, physicsClientId=c)
        rpy = pybullet.getEulerFromQuaternion(quat)
        js = pybullet.getJointStates(rid, self._joint_ids, physicsClientId=c)
        return np.array([*pos, *rpy, *(st[0] for st in js)])

    def state36(self) -> np.ndarray:
        """(36,) (Ω, dΩ/dt): Ω as in `omega`, then base velocity (m/s, world), Euler-angle rates
        (rad/s, converted from PyBullet's world angular velocity) and joint velocities (rad/s)."""
        c, rid = self.client, self.robot_id
        pos, quat = pybullet.getBasePositionAndOrientation(rid, physicsClientId=c)
        roll, pitch, yaw = pybullet.getEulerFromQuaternion(quat)
        lin, ang = pybullet.getBaseVelocity(rid, physicsClientId=c)
        js = pybullet.getJointStates(rid, self._joint_ids, physicsClientId=c)
        # ω = E(ψ) ψ̇ for R = Rz(yaw) Ry(pitch) Rx(roll); inverted in closed form.
        cy, sy = math.cos(yaw), math.sin(yaw)
        w_xy = ang[0] * cy + ang[1] * sy
        roll_rate = w_xy / math.cos(pitch)
        pitch_rate = -ang[0] * sy + ang[1] * cy
        yaw_rate = ang[2] + w_xy * math.tan(pitch)
        return np.array(
            [*pos, roll, pitch, yaw, *(st[0] for st in js), *lin, roll_rate, pitch_rate, yaw_rate,
             *(st[1] for st in js)]
        )

    def foot_positions(self) -> np.ndarray:
        """(4, 3) m world foot centres (PyBullet's foot link frames), LF, RF, LR, RR."""
        states = pybullet.getLinkStates(
            self.robot_id, self._foot_ids, computeForwardKinematics=1, physicsClientId=self.client
        )
        return np.array([st[4] for st in states])

    def link_com_positions(self) -> np.ndarray:
        """(17, 3) m world centres of mass: body, then per leg coxa, femur, tibia, foot
        (`robot.link_names` order, the same as `kinematics.link_com_positions`)."""
        c, rid = self.client, self.robot_id
        base = pybullet.getBasePositionAndOrientation(rid, physicsClientId=c)[0]
        states = pybullet.getLinkStates(rid, self._link_ids, computeForwardKinematics=1, physicsClientId=c)
        return np.array([base, *(st[0] for st in states)])

    def base_velocity(self) -> np.ndarray:
        """(3,) m/s, the body's linear velocity in the world frame."""
        return np.array(pybullet.getBaseVelocity(self.robot_id, physicsClientId=self.client)[0])

    def applied_torques(self) -> np.ndarray:
        """(12,) N m, the torque each servo applied in the last sim step."""
        js = pybullet.getJointStates(self.robot_id, self._joint_ids, physicsClientId=self.client)
        return np.array([st[3] for st in js])

    # ----------------------------------------------------------------------------------------
    # Servos and stepping
    @property
    def targets(self) -> np.ndarray:
        """(12,) rad, the current motor targets (a copy)."""
        return self._targets.copy()

    def set_targets(self, q: np.ndarray) -> None:
        """Clip `q` (12,) rad to the URDF joint limits, store it and send it to the servos.

        ±inf clip to the limits; NaN raises ValueError and leaves the targets unchanged."""
        # Called every control step: maximum/minimum into a preallocated array and one Python
        # sum for the NaN check cost 1.2 us against 4.3 us for np.clip + np.isfinite (measured).
        q = np.asarray(q, dtype=float)
        if q.shape != (N_JOINTS,):
            q = q.reshape(N_JOINTS)
        new = np.maximum(q, self.robot.lower, out=self._scratch)
        np.minimum(new, self.robot.upper, out=new)
        values = new.tolist()
        if not math.isfinite(sum(values)):  # ±inf were clipped, so only NaN gets here
            raise ValueError(f"servo targets must not be NaN, got {q}")
        self._targets[:] = new
        pybullet.setJointMotorControlArray(
            self.robot_id,
            self._joint_ids,
            pybullet.POSITION_CONTROL,
            targetPositions=values,
            forces=self._forces,
            positionGains=self._kp,
            velocityGains=self._kd,
            physicsClientId=self.client,
        )

    def step(self, n: int = 1) -> None:
        """Run `n` sim steps (`settings.timestep` each)."""
        c = self.client
        for _ in range(int(n)):
            pybullet.stepSimulation(physicsClientId=c)
        self._steps += int(n)

    def control_step(self) -> None:
        """Run one control step: `settings.steps_per_control` sim steps."""
        self.step(self.settings.steps_per_control)

    # ----------------------------------------------------------------------------------------
    # Contacts
    def contacts(self) -> Contacts:
        """Robot-terrain contacts from the last sim step: one getContactPoints call, classified
        by link. Points farther apart than `settings.contact_tolerance` are not contacts."""
        feet = np.zeros(4, dtype=bool)
        forces = np.zeros(4)
        obstacles: list[set[int]] = [set(), set(), set(), set()]
        non_foot: set[str] = set()
        tol = self.settings.contact_tolerance
        for pt in pybullet.getContactPoints(bodyA=self.robot_id, physicsClientId=self.client):
            # pt: (flag, bodyA, bodyB, linkA, linkB, posA, posB, normalB->A, distance, normalForce, ...)
            obstacle = self._obstacle_of_body.get(pt[2])
            if obstacle is None or pt[8] > tol:
                continue
            leg = self._leg_of_foot.get(pt[3])
            if leg is None:
                non_foot.add(self._link_name_of[pt[3]])
            else:
                feet[leg] = True
                forces[leg] += pt[9]
                obstacles[leg].add(obstacle)
        return Contacts(
            feet=feet,
            non_foot_links=tuple(sorted(non_foot)),
            foot_obstacles=tuple(tuple(sorted(o)) for o in obstacles),
            foot_forces=forces,
        )

    def standing_feet(self, gap: float = STANDING_GAP) -> np.ndarray:
        """(4,) bool: which feet the robot stands on — touching the terrain now, or resting
        within `gap` m of the surface under their centre. PyBullet's contact points of one
        step flicker for a lightly loaded foot: robots standing still on four feet reported a
        foot out of contact after most footsteps, and a climb of the 4 cm step walked 50 cm
        past the goal before one instant showed all four (measured)."""
        feet = self.foot_positions()
        ground = self.terrain.height(feet[:, :2]) + self.robot.foot_radius
        return self.contacts().feet | (feet[:, 2] - ground < gap)

    # ----------------------------------------------------------------------------------------
    # Snapshots (this client) and compact states (any World)
    def snapshot(self) -> Snapshot:
        """Save the full simulator state in memory (~1 ms). Free it with `remove_snapshot`."""
        sid = pybullet.saveState(physicsClientId=self.client)
        return Snapshot(state_id=sid, client=self.client, targets=self._targets.copy(), steps=self._steps,
                        time=self.time)

    def _forget_contacts(self) -> None:
        """Drop every contact manifold: restore the contact-free build state and run one
        collision pass there (robot in the air). restoreState brings back the manifolds a state
        saved but leaves other pairs' manifolds alone, so without this a World's own past —
        friction anchors, warm-start impulses — could leak into a restored or received state
        (measured: a World handed its own current state ran differently from every other)."""
        pybullet.restoreState(stateId=self._clean_state, physicsClientId=self.client)
        pybullet.performCollisionDetection(physicsClientId=self.client)

    def restore(self, snap: Snapshot) -> None:
        """Return to a snapshot of this World (~6 us) and re-issue its motor targets."""
        if snap.client != self.client:
            raise ValueError(f"snapshot belongs to client {snap.client}, this World is client {self.client}")
        self._forget_contacts()
        pybullet.restoreState(stateId=snap.state_id, physicsClientId=self.client)
        self._steps = snap.steps
        self.set_targets(snap.targets)

    def remove_snapshot(self, snap: Snapshot) -> None:
        """Free a snapshot's memory; it cannot be restored afterwards."""
        if snap.client != self.client:
            raise ValueError(f"snapshot belongs to client {snap.client}, this World is client {self.client}")
        pybullet.removeState(snap.state_id, physicsClientId=self.client)

    def compact_state(self) -> CompactState:
        """The robot's dynamic state and motor targets as plain arrays (a few hundred bytes)."""
        c, rid = self.client, self.robot_id
        pos, quat = pybullet.getBasePositionAndOrientation(rid, physicsClientId=c)
        lin, ang = pybullet.getBaseVelocity(rid, physicsClientId=c)
        js = pybullet.getJointStates(rid, self._joint_ids, physicsClientId=c)
        return CompactState(
            base_pos=np.array(pos),
            base_quat=np.array(quat),
            base_lin_vel=np.array(lin),
            base_ang_vel=np.array(ang),
            q=np.array([st[0] for st in js]),
            qdot=np.array([st[1] for st in js]),
            targets=self._targets.copy(),
            time=self.time,
        )

    def set_compact_state(self, cs: CompactState) -> None:
        """Put `cs` into this World: first the contact-free build state (so this World's own
        contact history cannot matter), then the robot's pose, velocities and motor targets.
        Two Worlds with the same terrain, robot and settings then run bit-identically."""
        self._forget_contacts()
        self._set_dynamic_state(cs.base_pos, cs.base_quat, cs.base_lin_vel, cs.base_ang_vel, cs.q, cs.qdot)
        self.set_targets(cs.targets)
        self._steps = int(round(cs.time / self.settings.timestep))

    # ----------------------------------------------------------------------------------------
    # Scenario parameters (PEGASUS noise is drawn by the caller, applied here)
    @property
    def friction(self) -> dict[str, float]:
        """Current lateral friction coefficients: {'foot', 'links', 'terrain'}."""
        return dict(self._friction)

    def set_friction(
        self, foot: float | None = None, terrain: float | None = None, links: float | None = None
    ) -> None:
        """Set lateral friction of the feet, of the ground and every box, and/or of the other robot
        links (None leaves one unchanged). Not part of a snapshot."""
        c, rid = self.client, self.robot_id
        for name, value in (("foot", foot), ("terrain", terrain), ("links", links)):
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} friction must be a positive finite number, got {value!r}")
        if foot is not None:
            for fid in self._foot_ids:
                pybullet.changeDynamics(rid, fid, lateralFriction=float(foot), physicsClientId=c)
            self._friction["foot"] = float(foot)
        if links is not None:
            for lid in [-1, *self._link_ids]:
                if lid not in self._foot_set:
                    pybullet.changeDynamics(rid, lid, lateralFriction=float(links), physicsClientId=c)
            self._friction["links"] = float(links)
        if terrain is not None:
            for bid in self.terrain_bodies:
                pybullet.changeDynamics(bid, -1, lateralFriction=float(terrain), physicsClientId=c)
            self._friction["terrain"] = float(terrain)

    @property
    def body_mass(self) -> float:
        """kg, the body link's current mass in the simulator."""
        return self._dynamics(-1)[0]

    def set_body_mass(self, mass_kg: float) -> None:
        """Set the body link's mass, scaling its inertia by the same factor (the URDF's mass
        distribution, heavier or lighter). The kinematic model's CG keeps the URDF masses: this
        is model error on purpose. Not part of a snapshot."""
        if not (math.isfinite(mass_kg) and mass_kg > 0):
            raise ValueError(f"body mass must be a positive finite number of kg, got {mass_kg!r}")
        scale = float(mass_kg) / self._base_mass
        pybullet.changeDynamics(
            self.robot_id,
            -1,
            mass=float(mass_kg),
            localInertiaDiagonal=(self._base_inertia * scale).tolist(),
            physicsClientId=self.client,
        )

    # ----------------------------------------------------------------------------------------
    # Rendering (TinyRenderer: CPU, headless)
    def default_camera(self) -> Camera:
        """A 3/4 view from behind-left of the robot (camera 55 deg off the travel direction,
        looking down 28 deg), aimed a little ahead of the body so the robot and the near face
        of the obstacle are both in frame. The aim follows the body (its height too, rather than
        the terrain's under the aim point, which would jump at a box edge), so the frames of a
        climb stay framed.

        Why not from the front: a step's face looks toward -x, so from the front it is hidden
        and the step's top hides the front feet (compared in renders of every shipped terrain).
        """
        base = pybullet.getBasePositionAndOrientation(self.robot_id, physicsClientId=self.client)[0]
        ahead = min(0.06, max(0.0, 0.5 * (self.cfg.goal_x - base[0])))  # m; more pushes the robot out of frame
        # 3 cm above the ground under a body at its nominal standing height.
        aim_z = base[2] - nominal_stance(self.robot).body_height + 0.03
        return Camera(target=(base[0] + ahead, base[1], aim_z), distance=0.6, yaw_deg=-145.0, pitch_deg=-28.0)

    def top_camera(self) -> Camera:
        """Straight down onto the robot and the terrain ahead."""
        cam = self.default_camera()
        return Camera(target=(cam.target[0], cam.target[1], 0.0), distance=0.8, yaw_deg=0.0, pitch_deg=-89.9)

    def render(self, width: int = 480, height: int = 360, camera: Camera | None = None) -> np.ndarray:
        """(height, width, 3) uint8 RGB image with PyBullet's TinyRenderer."""
        cam = camera if camera is not None else self.default_camera()
        c = self.client
        view = pybullet.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=[float(v) for v in cam.target],
            distance=float(cam.distance),
            yaw=float(cam.yaw_deg),
            pitch=float(cam.pitch_deg),
            roll=0.0,
            upAxisIndex=2,
            physicsClientId=c,
        )
        proj = pybullet.computeProjectionMatrixFOV(
            fov=float(cam.fov_deg), aspect=width / height, nearVal=0.01, farVal=10.0, physicsClientId=c
        )
        _, _, rgba, _, _ = pybullet.getCameraImage(
            int(width),
            int(height),
            viewMatrix=view,
            projectionMatrix=proj,
            renderer=pybullet.ER_TINY_RENDERER,
            lightDirection=[0.4, -0.6, 1.0],
            shadow=1,
            physicsClientId=c,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(int(height), int(width), 4)[..., :3].copy()

    def render_top(self, width: int = 480, height: int = 360) -> np.ndarray:
        """(height, width, 3) uint8 top view (see `top_camera`)."""
        return self.render(width, height, self.top_camera())
