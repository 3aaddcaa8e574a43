"""Tests of quadclimb.sim: standing, determinism, state transfer, friction, contacts, servos."""

from __future__ import annotations

import json
import math

import numpy as np
import pybullet
import pytest

from quadclimb import kinematics
from quadclimb.config import terrain_config_from_dict
from quadclimb.robot import load_robot
from quadclimb.scenarios import apply_world_noise, draw_world_noise, load_noise_level
from quadclimb.sim import Camera, CompactState, SimSettings, World

STEP4 = {
    "name": "step4cm",
    "start": {"x": 0.0},
    "goal": {"x": 0.30},
    "boxes": [{"name": "step", "center": [0.25, 0.0, 0.02], "size": [0.30, 0.80, 0.04]}],
}
FLAT = {"name": "flat", "start": {"x": 0.0}, "goal": {"x": 0.30}, "boxes": []}


@pytest.fixture(scope="module")
def step_cfg():
    return terrain_config_from_dict(STEP4)


@pytest.fixture(scope="module")
def step_world(step_cfg):
    with World(step_cfg) as w:
        yield w


def perturbed_targets(q0: np.ndarray, n: int, seed: int) -> np.ndarray:
    """(n, 12) a smooth wiggle plus noise around q0: enough to shift weight and slide feet."""
    rng = np.random.default_rng(seed)
    t = np.arange(n)[:, None]
    return q0 + 0.06 * np.sin(0.1 * t + np.arange(12)) + rng.normal(0.0, 0.01, (n, 12))


def run(world: World, targets: np.ndarray) -> np.ndarray:
    out = np.empty((len(targets), 18))
    for k, q in enumerate(targets):
        world.set_targets(q)
        world.control_step()
        out[k] = world.omega()
    return out


def test_stands_three_seconds_on_flat_ground():
    with World(terrain_config_from_dict(FLAT)) as w:
        assert w.time == 0.0
        w.step(int(round(3.0 / w.settings.timestep)))
        assert w.time == pytest.approx(3.0)
        om = w.omega()
        assert abs(math.degrees(om[3])) < 1.0 and abs(math.degrees(om[4])) < 1.0
        assert om[:2] == pytest.approx([0.0, 0.0], abs=2e-3)
        c = w.contacts()
        assert c.feet.all(), c
        assert c.non_foot_links == ()
        assert c.foot_obstacles == ((0,), (0,), (0,), (0,))
        # The four feet carry the robot's weight.
        assert c.foot_forces.sum() == pytest.approx(w.robot.total_mass * 9.81, rel=0.05)


def test_standing_feet_counts_resting_feet_and_not_raised_ones():
    with World(terrain_config_from_dict(FLAT)) as w:
        assert w.standing_feet().all()
        # Lift the LF foot 2 cm in the air (the other three carry the robot): it is not standing.
        r = w.robot.foot_radius
        feet = np.array([[0.075, 0.128, r + 0.02], [0.075, -0.128, r], [-0.075, 0.128, r], [-0.075, -0.128, r]])
        w.place_stance((-0.02, 0.0, 0.075), (0.0, 0.0, 0.0), feet)
        assert w.standing_feet().tolist() == [False, True, True, True]
        # `gap` is the height above the surface below which a foot counts as standing.
        resting = w.foot_positions()
        assert w.standing_feet(gap=resting[0, 2] - r - 0.001).tolist() == [False, True, True, True]
        assert w.standing_feet(gap=resting[0, 2] - r + 0.001)[0]


def test_reset_to_start_uses_start_pose_and_terrain():
    cfg = terrain_config_from_dict({**STEP4, "start": {"x": -0.05, "y": 0.03, "yaw_deg": 20.0}})
    with World(cfg) as w:
        om = w.omega()
        assert om[:2] == pytest.approx([-0.05, 0.03], abs=3e-3)
        assert om[5] == pytest.approx(math.radians(20.0), abs=5e-3)
        # Foot centres one foot radius above the ground, the body at its nominal height.
        assert w.foot_positions()[:, 2] == pytest.approx(np.full(4, w.robot.foot_radius), abs=1e-3)
        assert om[2] == pytest.approx(0.075, abs=2e-3)
        # Targets are the nominal stance joints, the time restarts after settling.
        assert np.allclose(w.targets, om[6:], atol=0.02)
        assert w.time == 0.0


def test_place_stance_foot_on_box_and_yawed_box():
    cfg = terrain_config_from_dict(
        {
            "name": "pad",
            "start": {"x": 0.0},
            "goal": {"x": 0.3},
            "boxes": [
                {"name": "pad", "center": [0.20, 0.15, 0.01], "size": [0.10, 0.10, 0.02]},
                {"name": "angled", "center": [0.6, -0.4, 0.02], "size": [0.1, 0.3, 0.04], "yaw_deg": 30.0},
            ],
        }
    )
    with World(cfg) as w:
        # The second box is yawed 30 deg about z.
        _, quat = pybullet.getBasePositionAndOrientation(w.terrain_bodies[2], physicsClientId=w.client)
        assert pybullet.getEulerFromQuaternion(quat) == pytest.approx((0.0, 0.0, math.radians(30.0)), abs=1e-9)
        r = w.robot.foot_radius
        feet = np.array([[0.20, 0.132, 0.02 + r], [0.20, -0.132, r], [0.05, 0.132, r], [0.05, -0.132, r]])
        w.place_stance((0.125, 0.0, 0.08), (0.0, 0.0, 0.0), feet)
        c = w.contacts()
        assert c.feet.all() and c.non_foot_links == ()
        assert c.foot_obstacles == ((1,), (0,), (0,), (0,))
        assert np.abs(w.foot_positions() - feet).max() < 3e-3


def test_body_on_ground_is_a_non_foot_contact():
    with World(terrain_config_from_dict(FLAT)) as w:
        r = w.robot.foot_radius
        # Body bottom 0.5 mm above the ground, feet 3 mm up: it drops onto its belly.
        h = 0.5 * w.robot.body_size[2] + 0.0005
        z = r + 0.003
        feet = np.array([[0.075, 0.132, z], [0.075, -0.132, z], [-0.075, 0.132, z], [-0.075, -0.132, z]])
        w.place_stance((0.0, 0.0, h), (0.0, 0.0, 0.0), feet)
        c = w.contacts()
        assert c.non_foot_links == ("body",)
        assert not c.feet.any()


def test_non_foot_links_within_a_distance_of_the_terrain():
    # Standing at the start on flat ground the tibias pass 8-15 mm above it (measured); the
    # clearance test sees them within 2 cm and nothing within 1 mm, and a touching body is near.
    with World(terrain_config_from_dict(FLAT)) as w:
        w.reset_to_start()
        assert w.non_foot_links_within(0.02) == ("lf_tibia", "lr_tibia", "rf_tibia", "rr_tibia")
        assert w.non_foot_links_within(0.001) == ()
        assert not w.contacts().non_foot_links
        r = w.robot.foot_radius
        feet = np.array([[0.075, 0.132, r + 0.003], [0.075, -0.132, r + 0.003], [-0.075, 0.132, r + 0.003], [-0.075, -0.132, r + 0.003]])
        w.place_stance((0.0, 0.0, 0.5 * w.robot.body_size[2] + 0.0005), (0.0, 0.0, 0.0), feet)
        assert "body" in w.non_foot_links_within(0.001)


def test_snapshot_restore_is_bit_identical(step_world):
    w = step_world
    w.reset_to_start()
    targets = perturbed_targets(w.targets, 200, seed=1)
    snap = w.snapshot()
    try:
        first = run(w, targets)
        assert not np.array_equal(w.targets, snap.targets)
        assert w.time == pytest.approx(200 * w.settings.control_dt)
        w.restore(snap)
        assert w.time == snap.time == 0.0
        assert np.array_equal(w.targets, snap.targets)
        second = run(w, targets)
        assert np.array_equal(first, second)
        # The robot really moved: a test of a standing statue would prove nothing.
        assert np.abs(first[:, 6:] - first[0, 6:]).max() > 0.05

        # restore re-issues the snapshot's motor targets: set others, restore, then step without
        # new targets -> the same run as straight from the snapshot.
        w.restore(snap)
        w.step(50)
        ref = w.omega()
        w.set_targets(targets[-1] + 0.2)
        w.restore(snap)
        w.step(50)
        assert np.array_equal(w.omega(), ref)
    finally:
        w.remove_snapshot(snap)


def test_compact_state_to_another_world_runs_identically(step_cfg, step_world):
    a = step_world
    a.reset_to_start()
    run(a, perturbed_targets(a.targets, 30, seed=2))  # some motion, so velocities are non-zero
    cs = a.compact_state()
    assert np.abs(cs.qdot).max() > 0
    text = json.dumps(cs.to_dict())
    received = CompactState.from_dict(json.loads(text))
    assert received == cs
    assert len(text) < 1500  # a few hundred numbers' worth, not a saved world

    targets = perturbed_targets(cs.targets, 200, seed=3)
    with World(step_cfg) as b:
        run(b, perturbed_targets(b.targets, 40, seed=4))  # a different contact history
        b.set_compact_state(received)
        assert b.time == pytest.approx(cs.time)
        assert np.array_equal(b.targets, cs.targets)
        assert np.array_equal(b.compact_state().q, cs.q)
        assert np.array_equal(b.compact_state().base_pos, cs.base_pos)
        traj_b = run(b, targets)
    a.set_compact_state(cs)
    traj_a = run(a, targets)
    assert np.array_equal(traj_a, traj_b)


def test_compact_state_validates_shapes():
    d = CompactState(
        base_pos=np.zeros(3), base_quat=[0, 0, 0, 1], base_lin_vel=np.zeros(3), base_ang_vel=np.zeros(3),
        q=np.zeros(12), qdot=np.zeros(12), targets=np.zeros(12), time=0.0,
    ).to_dict()
    CompactState.from_dict(dict(d))  # the untouched dict is accepted
    d["q"] = [0.0] * 11
    # "q" alone would match any message naming base_quat, qdot or the list of keys.
    with pytest.raises(ValueError, match=r"CompactState\.q: expected \(12,\) finite numbers, got \(11,\)"):
        CompactState.from_dict(d)
    with pytest.raises(ValueError, match="expected keys"):
        CompactState.from_dict({"q": [0.0] * 12})


def test_friction_is_set_explicitly_from_config_and_settings():
    cfg = terrain_config_from_dict({**STEP4, "friction": 0.7})
    settings = SimSettings(foot_friction=0.9, link_friction=0.35)
    with World(cfg, settings=settings) as w:
        c = w.client

        def lateral(body: int, link: int) -> float:
            return pybullet.getDynamicsInfo(body, link, physicsClientId=c)[1]

        feet = set(w._foot_ids)
        n_links = pybullet.getNumJoints(w.robot_id, physicsClientId=c)
        for link in range(-1, n_links):
            assert lateral(w.robot_id, link) == pytest.approx(0.9 if link in feet else 0.35)
        assert len(w.terrain_bodies) == 2
        for body in w.terrain_bodies:
            assert lateral(body, -1) == pytest.approx(0.7)
        assert w.friction == pytest.approx({"foot": 0.9, "links": 0.35, "terrain": 0.7})

        snap = w.snapshot()
        w.set_friction(foot=1.2, terrain=0.5)
        w.restore(snap)  # a scenario parameter, not state: a restore keeps it
        w.remove_snapshot(snap)
        assert all(lateral(w.robot_id, f) == pytest.approx(1.2) for f in feet)
        assert all(lateral(b, -1) == pytest.approx(0.5) for b in w.terrain_bodies)
        assert lateral(w.robot_id, -1) == pytest.approx(0.35)
        with pytest.raises(ValueError):
            w.set_friction(foot=-1.0)


def test_kinematics_matches_pybullet_at_rest(step_world):
    w = step_world
    w.reset_to_start()
    om = w.omega()
    assert np.abs(kinematics.foot_positions(w.robot, om) - w.foot_positions()).max() < 1e-6
    assert np.abs(kinematics.link_com_positions(w.robot, om) - w.link_com_positions()).max() < 1e-6


def test_state36_rates_match_finite_differences():
    # Zero gravity, a spinning robot in the air: Euler rates must be the derivative of Ω's angles.
    with World(terrain_config_from_dict(FLAT), settings=SimSettings(gravity=0.0, settle_time=0.0)) as w:
        cs = w.compact_state()
        rot = pybullet.getQuaternionFromEuler((0.3, -0.4, 1.0))
        w.set_compact_state(
            CompactState(
                base_pos=[0.0, 0.0, 0.5], base_quat=rot, base_lin_vel=[0.1, -0.2, 0.3],
                base_ang_vel=[0.9, 0.6, 0.8], q=cs.q, qdot=np.zeros(12), targets=cs.targets, time=0.0,
            )
        )
        s0 = w.state36()
        assert np.array_equal(s0[:18], w.omega())
        assert np.array_equal(s0[18:21], w.base_velocity())
        w.step(1)
        s1 = w.state36()
        fd = (s1[:6] - s0[:6]) / w.settings.timestep
        mid = 0.5 * (s0[18:24] + s1[18:24])
        assert fd == pytest.approx(mid, abs=2e-3)
        assert np.abs(mid[3:]).min() > 0.3  # all three rates far from zero, so this tests something


def test_set_targets_clips_to_joint_limits(step_world):
    w = step_world
    robot = load_robot()
    w.reset_to_start()
    wild = np.where(np.arange(12) % 2 == 0, 10.0, -10.0)
    w.set_targets(wild)
    assert np.array_equal(w.targets, np.where(wild > 0, robot.upper, robot.lower))
    w.set_targets(np.full(12, np.inf))
    assert np.array_equal(w.targets, robot.upper)
    # Compare against the known values, never against an earlier `w.targets`: if `targets`
    # handed out its own array, that "earlier" value would be the same array as the later one.
    bad = np.zeros(12)
    bad[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        w.set_targets(bad)
    assert np.array_equal(w.targets, robot.upper)  # a refused command changes nothing
    t = w.targets
    t[0] = 123.0  # `targets` is a copy
    assert np.array_equal(w.targets, robot.upper)


def test_servo_velocity_and_torque_limits_hold(step_cfg):
    # A slow servo: the array calls of set_targets must keep the velocity clamp set at build.
    with World(step_cfg, settings=SimSettings(servo_max_velocity=1.0)) as w:
        snap = w.snapshot()
        for attempt in range(2):  # once fresh, once after a restore
            q = w.targets
            q[1] += 1.0  # lift the LF femur: one unloaded joint, a 1 rad step
            w.set_targets(q)
            start = w.omega()[7]
            w.step(48)  # 0.2 s
            moved = w.omega()[7] - start
            assert 0.15 < moved < 0.2 + 0.01, moved
            assert np.abs(w.applied_torques()).max() <= w.settings.servo_force + 1e-9
            w.restore(snap)
        w.remove_snapshot(snap)


def test_body_mass_scales_inertia(step_world):
    w = step_world
    m0 = w.body_mass
    inertia0 = np.array(pybullet.getDynamicsInfo(w.robot_id, -1, physicsClientId=w.client)[2])
    try:
        w.set_body_mass(1.5 * m0)
        assert w.body_mass == pytest.approx(1.5 * m0)
        inertia = np.array(pybullet.getDynamicsInfo(w.robot_id, -1, physicsClientId=w.client)[2])
        assert inertia == pytest.approx(1.5 * inertia0)
    finally:
        w.set_body_mass(m0)


def test_render_shows_the_robot(step_world):
    step_world.reset_to_start()
    img = step_world.render(160, 120)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    # The body is the only strongly blue surface in the scene.
    blue = (img[..., 2] > 120) & (img[..., 0] < 90)
    assert blue.sum() > 20
    top = step_world.render(120, 90, Camera(target=(0.0, 0.0, 0.0), distance=0.6, yaw_deg=0.0, pitch_deg=-89.9))
    assert top.shape == (90, 120, 3)


def test_close_is_idempotent_and_frees_the_client(step_cfg):
    w = World(step_cfg)
    c = w.client
    w.close()
    w.close()
    assert w.closed
    assert not pybullet.isConnected(physicsClientId=c)


def test_settings_are_validated():
    with pytest.raises(ValueError, match="timestep"):
        SimSettings(timestep=0.0)
    with pytest.raises(ValueError, match="steps_per_control"):
        SimSettings(steps_per_control=2.5)
    assert SimSettings().control_dt == pytest.approx(1 / 60)




def test_placed_postures_run_the_same_whatever_the_worlds_past(step_cfg, step_world):
    """`reset_to_start` and `place_posture` start from no contact history, as `set_compact_state`
    does: a World that has been handed states and run settles and runs a placed posture exactly
    as a new World does. The planner's root and every closed-loop replan are placed this way, in
    a World that has just simulated other moves. (Before, the start stance settled up to 1.3 mm
    and mrad off after a received state had run, and a planner's move from the root slipped where
    it was reached from a new World's root.)"""
    a = step_world
    a.reset_to_start()
    start, start_state = a.omega(), a.compact_state()
    a.set_compact_state(start_state)
    a.step(100)  # resting where it stood, from a received state: enough to leave a past
    a.reset_to_start()
    assert np.array_equal(a.omega(), start)
    a.set_compact_state(start_state)
    run(a, perturbed_targets(start_state.targets, 60, seed=5))
    moved, moved_targets = a.omega(), a.targets.copy()
    a.reset_to_start()
    assert np.array_equal(a.omega(), start)
    targets = perturbed_targets(moved_targets, 150, seed=6)
    with World(step_cfg) as fresh:
        assert np.array_equal(fresh.omega(), start)
        fresh.place_posture(moved, targets=moved_targets)
        traj_fresh = run(fresh, targets)
    a.set_compact_state(start_state)
    a.step(100)  # another past
    a.place_posture(moved, targets=moved_targets)
    assert np.array_equal(run(a, targets), traj_fresh)


def test_noisy_dynamics_take_effect_at_the_next_placement_whatever_the_worlds_past(step_cfg):
    """`quadclimb execute` builds the robot's World (which settles at nominal friction), applies a
    level's friction, masses and torque caps, then places the start stance. The stance must
    stand on contacts of the new friction: a World that walked about before it was placed runs
    exactly the same. (Before session 15 the standing feet kept anchored contacts made with the
    nominal friction until they were replaced, and every closed-loop run under noise began so.)"""
    noise = draw_world_noise(load_noise_level("mild"), 1, step_cfg)
    trajectories = []
    for past in (0, 60):
        with World(step_cfg) as world:
            start_targets = world.targets.copy()
            run(world, perturbed_targets(start_targets, past, seed=5))
            apply_world_noise(world, noise)
            world.reset_to_start()
            trajectories.append(run(world, perturbed_targets(world.targets, 120, seed=6)))
    assert np.array_equal(trajectories[0], trajectories[1])
