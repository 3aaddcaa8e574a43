"""The World: one PyBullet client holding the ground, the terrain boxes and the robot
(see the package docstring of `quadclimb.sim` for the servo model, friction and determinism)."""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence

import numpy as np

from quadclimb.config import TerrainConfig
from quadclimb.kinematics import stance_ik
from quadclimb.robot import N_JOINTS, RobotModel, load_robot, nominal_stance, rpy_matrix
from quadclimb.sim.bullet import pybullet
from quadclimb.sim.render import Camera, default_camera, render_image
from quadclimb.sim.settings import (
    GROUND_HALF_EXTENT,
    GROUND_THICKNESS,
    STANDING_GAP,
    SimSettings,
)
from quadclimb.sim.state import CompactState, Contacts, Snapshot
from quadclimb.terrain import Terrain

_BUILD_HEIGHT = 0.5  # m: the robot is loaded this high, clear of everything, until first placed

_GROUND_RGBA = (0.62, 0.64, 0.60, 1.0)
_BOX_RGBA = (0.80, 0.62, 0.38, 1.0)


def _disconnect(client: int) -> None:
    try:
        pybullet.disconnect(physicsClientId=client)
    except pybullet.error:  # already gone (e.g. interpreter shutdown order)
        pass


def quaternions_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """(N, 4) xyzw unit quaternions of (N, 3) roll, pitch, yaw rad (R = Rz Ry Rx), as PyBullet
    converts them: the base orientation rows of a trajectory file."""
    rpy = np.asarray(rpy, dtype=float).reshape(-1, 3)
    return np.array([pybullet.getQuaternionFromEuler(row.tolist()) for row in rpy]).reshape(-1, 4)


def rpy_from_quaternion(quat: np.ndarray) -> np.ndarray:
    """(3,) roll, pitch, yaw rad of an xyzw quaternion (4,), as `World.omega` reads them."""
    return np.array(pybullet.getEulerFromQuaternion([float(v) for v in np.asarray(quat).reshape(4)]))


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
        # As built from the URDF: every mass scale is relative to these, so scales never compound.
        self._built_link_dynamics = [self._dynamics(link) for link in (-1, *self._link_ids)]
        self._friction = {"foot": None, "links": None, "terrain": None}
        self.set_friction(foot=s.foot_friction, links=s.link_friction, terrain=cfg.friction)

        self._forces = [float(s.servo_force)] * N_JOINTS
        self._kp = [float(s.position_gain)] * N_JOINTS
        self._kd = [float(s.velocity_gain)] * N_JOINTS
        self._targets = np.zeros(N_JOINTS)
        self._scratch = np.zeros(N_JOINTS)
        self._lower, self._upper = self.robot.lower, self.robot.upper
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
        targets too: with targets = measured joints the body sags as it settles.

        Placed from no contact history, as `set_compact_state` is: the planner's root and every
        closed-loop replan are placed in a World that has just simulated other moves, and its old
        contacts had settled the start stance up to 1.3 mm off (measured after a received state
        had run)."""
        omega = np.asarray(omega, dtype=float).reshape(18)
        body_pos, q = omega[:3], omega[6:]
        targets = q if targets is None else np.asarray(targets, dtype=float).reshape(N_JOINTS)
        if joint_offsets is not None:  # PEGASUS: a scenario's perturbation of the initial joints
            offsets = np.asarray(joint_offsets, dtype=float).reshape(N_JOINTS)
            q = np.clip(q + offsets, self.robot.lower, self.robot.upper)
            targets = np.clip(targets + offsets, self.robot.lower, self.robot.upper)
        quat = pybullet.getQuaternionFromEuler([float(v) for v in omega[3:6]])
        self._forget_contacts()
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
        return np.array([*pos, *rpy, *[st[0] for st in js]])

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
        new = np.maximum(q, self._lower, out=self._scratch)
        np.minimum(new, self._upper, out=new)
        values = new.tolist()
        if not math.isfinite(sum(values)):  # ±inf were clipped, so only NaN gets here
            raise ValueError(f"servo targets must not be NaN, got {q}")
        # Swap the buffers rather than copy: _targets now holds the new targets.
        self._targets, self._scratch = new, self._targets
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
        # Called every control step: plain Python lists while classifying, one array each at
        # the end (numpy scalar item access in the loop costs more than the loop).
        feet = [False, False, False, False]
        forces = [0.0, 0.0, 0.0, 0.0]
        obstacles: list[set[int]] = [set(), set(), set(), set()]
        non_foot: set[str] = set()
        tol = self.settings.contact_tolerance
        obstacle_of_body, leg_of_foot = self._obstacle_of_body, self._leg_of_foot
        for pt in pybullet.getContactPoints(bodyA=self.robot_id, physicsClientId=self.client):
            # pt: (flag, bodyA, bodyB, linkA, linkB, posA, posB, normalB->A, distance, normalForce, ...)
            obstacle = obstacle_of_body.get(pt[2])
            if obstacle is None or pt[8] > tol:
                continue
            leg = leg_of_foot.get(pt[3])
            if leg is None:
                non_foot.add(self._link_name_of[pt[3]])
            else:
                feet[leg] = True
                forces[leg] += pt[9]
                obstacles[leg].add(obstacle)
        return Contacts(
            feet=np.array(feet),
            non_foot_links=tuple(sorted(non_foot)),
            foot_obstacles=tuple(tuple(sorted(o)) for o in obstacles),
            foot_forces=np.array(forces),
        )

    def non_foot_links_within(self, distance: float) -> tuple[str, ...]:
        """Names of the robot's non-foot links closer than `distance` (m) to any terrain body
        now (one getClosestPoints call per body): the planner's clearance test
        (`MoveLimits.clearance`), which a link that merely touches also fails."""
        near: set[str] = set()
        leg_of_foot, name_of = self._leg_of_foot, self._link_name_of
        for body in self.terrain_bodies:
            for pt in pybullet.getClosestPoints(self.robot_id, body, distance, physicsClientId=self.client):
                # pt: (flag, bodyA, bodyB, linkA, linkB, posA, posB, normal, distance, ...)
                if pt[3] not in leg_of_foot and pt[8] < distance:
                    near.add(name_of[pt[3]])
        return tuple(sorted(near))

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
    def friction(self) -> dict[str, float | None]:
        """Current lateral friction coefficients: {'foot', 'links', 'terrain'} ('foot' is None
        while `set_foot_frictions` has given the feet different values: see `foot_frictions`)."""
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

    @property
    def foot_frictions(self) -> np.ndarray:
        """(4,) lateral friction coefficients of the feet LF, RF, LR, RR, as PyBullet holds them."""
        c, rid = self.client, self.robot_id
        return np.array([pybullet.getDynamicsInfo(rid, fid, physicsClientId=c)[1] for fid in self._foot_ids])

    def set_foot_frictions(self, coefficients: Sequence[float]) -> None:
        """Give each foot (LF, RF, LR, RR) its own lateral friction coefficient. Bullet multiplies
        the two surfaces' coefficients of a contact pair, so a foot's coefficient sets every pair
        that foot makes with the terrain, and no other pair. `friction['foot']` then reads that
        value when all four are equal and None when they differ. Not part of a snapshot."""
        values = [float(v) for v in coefficients]
        if len(values) != len(self._foot_ids) or not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"foot frictions must be 4 positive finite numbers, got {coefficients!r}")
        for fid, value in zip(self._foot_ids, values):
            pybullet.changeDynamics(self.robot_id, fid, lateralFriction=value, physicsClientId=self.client)
        self._friction["foot"] = values[0] if len(set(values)) == 1 else None

    @property
    def link_masses(self) -> np.ndarray:
        """(17,) kg, the current masses of the body and then every leg link (`robot.link_names`
        order: per leg coxa, femur, tibia, foot), as PyBullet holds them."""
        return np.array([self._dynamics(link)[0] for link in (-1, *self._link_ids)])

    def set_link_mass_scales(self, scales: Sequence[float]) -> None:
        """Make each link's mass and inertia (body, then `robot.link_names` order; 17 numbers) its
        URDF value times its scale: a heavier or lighter link with the same mass distribution.
        Scales are relative to the URDF, so setting them twice does not compound. The kinematic
        model's CG keeps the URDF masses: this is model error on purpose. Not part of a snapshot."""
        values = [float(v) for v in scales]
        links = (-1, *self._link_ids)
        if len(values) != len(links) or not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"link mass scales must be {len(links)} positive finite numbers, got {scales!r}")
        for link, (mass, inertia), scale in zip(links, self._built_link_dynamics, values):
            pybullet.changeDynamics(
                self.robot_id,
                link,
                mass=mass * scale,
                localInertiaDiagonal=(inertia * scale).tolist(),
                physicsClientId=self.client,
            )

    @property
    def servo_forces(self) -> np.ndarray:
        """(12,) N m, each servo's torque cap as sent with every target (a copy)."""
        return np.array(self._forces)

    def set_servo_forces(self, forces_nm: Sequence[float]) -> None:
        """Give each servo (`robot.joint_names` order) its own torque cap in N m, in place of
        `settings.servo_force` (a weaker servo, a sagging battery), and re-send the current
        targets so the cap holds from the next sim step. Kept by `restore` and the resets, which
        re-send targets with it. Not part of a snapshot."""
        values = [float(v) for v in forces_nm]
        if len(values) != N_JOINTS or not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"servo forces must be {N_JOINTS} positive finite numbers of N m, got {forces_nm!r}")
        self._forces = values
        self.set_targets(self._targets)

    # ----------------------------------------------------------------------------------------
    # Rendering (TinyRenderer: CPU, headless)
    def default_camera(self) -> Camera:
        """`render.default_camera` aimed at this World's robot."""
        base = pybullet.getBasePositionAndOrientation(self.robot_id, physicsClientId=self.client)[0]
        return default_camera(base, self.cfg.goal_x, nominal_stance(self.robot).body_height)

    def render(self, width: int = 480, height: int = 360, camera: Camera | None = None) -> np.ndarray:
        """(height, width, 3) uint8 RGB image (`render.render_image`), by default from
        `default_camera`."""
        return render_image(self.client, camera if camera is not None else self.default_camera(), width, height)
