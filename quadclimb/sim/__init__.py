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
same compact state run bit-identically whatever their own histories (tested). Resetting a body
does not drop its cached contacts in PyBullet 3.2.7: a contact point with a friction anchor
survives, with the friction it was made with, while it stays inside its friction cone. So
`set_compact_state`, `place_posture` and everything built on it (`reset_to_start`,
`place_stance`) first restore a contact-free state saved at build time (6 us). Without that, a
start stance settled after a received state had run came out up to 1.3 mm off, and a robot given
noisy friction after it had settled stood on contacts of the old friction (session 15). The
sending world's own continuation, which keeps its warm-started contact impulses, is
not part of this promise: over 300 wiggling control steps it drifted 7 mm / mrad apart (measured).

Noise: the World adds none. Servo target noise is the caller's job (`lowlevel` draws it from its
own `numpy.random.Generator` before `set_targets`), so everything here is deterministic given the
calls made. Friction and body mass can be changed for a scenario with `set_friction` and
`set_body_mass`; those are dynamics parameters, not state, so `restore` does not undo them (but a
restored snapshot's anchored contacts keep the friction of when it was saved).

Units: SI (m, kg, s, rad, N m) throughout; PyBullet quaternions are (x, y, z, w).
"""

from quadclimb.sim.render import Camera
from quadclimb.sim.settings import STANDING_GAP, SimSettings
from quadclimb.sim.state import CompactState, Contacts, Snapshot
from quadclimb.sim.world import World, quaternions_from_rpy, rpy_from_quaternion

__all__ = ["Camera", "CompactState", "Contacts", "STANDING_GAP", "SimSettings", "Snapshot", "World",
           "quaternions_from_rpy", "rpy_from_quaternion"]
