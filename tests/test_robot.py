"""The robot description (urdf/quadclimb.urdf, quadclimb.robot) against the paper's section II.

Paper: "approximately 10cm tall, 28cm wide, and 12cm long, and weighs 500 grams"; three servos per
leg (hip forward/backward, hip up/down, knee); servos of 3.0 kg-cm = 0.294 N m. DESIGN.md adds a
hobby servo's ~5 rad/s and physically valid inertias. Geometry is checked twice: from the URDF with
our own numpy kinematics, and in the settled PyBullet World, so the two cannot drift apart.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet
import pytest

from quadclimb import kinematics as kin
from quadclimb.config import terrain_config_from_dict
from quadclimb.robot import JOINT_KINDS, LEG_NAMES, load_robot, nominal_stance
from quadclimb.sim import World

ROBOT = load_robot()
URDF = ET.parse(ROBOT.urdf_path).getroot()
LINKS = {link.get("name"): link for link in URDF.findall("link")}
JOINTS = {joint.get("name"): joint for joint in URDF.findall("joint")}

PAPER_MASS = 0.50  # kg
PAPER_WIDTH = 0.28  # m, foot span
PAPER_LENGTH = 0.12  # m, body
SERVO_TORQUE = 0.294  # N m (3.0 kg-cm)
SERVO_SPEED = 5.0  # rad/s (DESIGN.md)

FLAT = {"name": "flat", "start": {"x": 0.0}, "goal": {"x": 0.30}, "boxes": []}


@pytest.fixture(scope="module")
def flat_world():
    """The robot settled at its start pose on flat ground (World() settles it)."""
    with World(terrain_config_from_dict(FLAT)) as world:
        yield world


def nominal_omega() -> np.ndarray:
    """Ω of the nominal stance with the body at the origin, level, at its nominal height."""
    stance = nominal_stance(ROBOT)
    q = kin.stance_ik(ROBOT, stance.feet_body, check_limits=False)
    return np.concatenate([[0.0, 0.0, stance.body_height, 0.0, 0.0, 0.0], q])


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: rotation by `angle` rad about the unit `axis`."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k


def inertia_matrix(link: ET.Element) -> np.ndarray:
    i = {k: float(v) for k, v in link.find("inertial/inertia").attrib.items()}
    return np.array(
        [
            [i["ixx"], i["ixy"], i["ixz"]],
            [i["ixy"], i["iyy"], i["iyz"]],
            [i["ixz"], i["iyz"], i["izz"]],
        ]
    )


# ---------------------------------------------------------------------------------------------
# Masses and inertias


def test_total_mass_is_the_papers_500_g(flat_world: World) -> None:
    urdf_total = sum(float(link.find("inertial/mass").get("value")) for link in LINKS.values())
    assert urdf_total == pytest.approx(PAPER_MASS, rel=0.02)
    # The model and the simulator must both see every link's mass, not only the body.
    assert ROBOT.total_mass == pytest.approx(urdf_total, abs=1e-12)
    c, rid = flat_world.client, flat_world.robot_id
    sim_total = sum(
        pybullet.getDynamicsInfo(rid, j, physicsClientId=c)[0]
        for j in range(-1, pybullet.getNumJoints(rid, physicsClientId=c))
    )
    assert sim_total == pytest.approx(urdf_total, abs=1e-9)


@pytest.mark.parametrize("name", sorted(LINKS))
def test_every_link_has_a_physically_valid_inertia(name: str) -> None:
    link = LINKS[name]
    assert float(link.find("inertial/mass").get("value")) > 0.0
    inertia = inertia_matrix(link)
    principal = np.linalg.eigvalsh(inertia)
    assert principal.min() > 0.0, f"{name}: inertia not positive definite: {principal}"
    # Triangle inequality: I_a + I_b - I_c = 2 ∫ c² dm >= 0 holds for the principal moments
    # and for the diagonal in any orthonormal frame.
    for moments in (principal, np.diag(inertia)):
        a, b, c = moments
        tol = 1e-12 * moments.sum()
        assert a + b >= c - tol and b + c >= a - tol and a + c >= b - tol, f"{name}: {moments}"


# ---------------------------------------------------------------------------------------------
# Joints and feet


def test_three_revolute_joints_per_leg_with_servo_limits() -> None:
    revolute = [n for n, j in JOINTS.items() if j.get("type") == "revolute"]
    assert len(revolute) == 12
    assert all(j.get("type") in ("revolute", "fixed") for j in JOINTS.values())  # no free play
    assert ROBOT.joint_names == tuple(f"{leg}_{kind}" for leg in LEG_NAMES for kind in JOINT_KINDS)
    for leg in LEG_NAMES:
        assert sorted(n for n in revolute if n.startswith(f"{leg}_")) == sorted(
            f"{leg}_{kind}" for kind in JOINT_KINDS
        )
    for name in ROBOT.joint_names:
        limit = JOINTS[name].find("limit")
        assert limit is not None, f"{name} has no <limit>"
        assert float(limit.get("lower")) < 0.0 < float(limit.get("upper")), name
        assert float(limit.get("effort")) == pytest.approx(SERVO_TORQUE, abs=1e-12), name
        assert float(limit.get("velocity")) == pytest.approx(SERVO_SPEED, rel=0.1), name
    np.testing.assert_allclose(ROBOT.max_torque, SERVO_TORQUE)
    assert np.all(ROBOT.lower < ROBOT.upper)


def test_joint_axes_match_the_papers_leg() -> None:
    """Hip yaw turns the leg forward/backward about a vertical axis; hip pitch (up/down) and the
    knee turn about the same horizontal axis, so the lower segment stays in the leg's vertical
    plane. Axes in the body frame at q = 0."""
    for leg in ROBOT.legs:
        r0 = leg.rotations[0]
        yaw_axis = r0 @ leg.axes[0]
        pitch_axis = r0 @ leg.rotations[1] @ leg.axes[1]
        knee_axis = r0 @ leg.rotations[1] @ leg.rotations[2] @ leg.axes[2]
        np.testing.assert_allclose(np.abs(yaw_axis), [0.0, 0.0, 1.0], atol=1e-9)
        assert abs(pitch_axis[2]) < 1e-9 and abs(knee_axis[2]) < 1e-9
        np.testing.assert_allclose(np.abs(pitch_axis @ knee_axis), 1.0, atol=1e-9)


def test_feet_are_spheres_at_the_tibia_tips() -> None:
    for leg in ROBOT.legs:
        link = LINKS[leg.foot_link.name]
        shapes = link.findall("collision/geometry/*")
        assert [s.tag for s in shapes] == ["sphere"], f"{leg.name}: foot collision {shapes}"
        assert float(shapes[0].get("radius")) == pytest.approx(ROBOT.foot_radius)
        origin = link.find("collision/origin")
        offset = np.zeros(3) if origin is None else np.array([float(v) for v in origin.get("xyz").split()])
        np.testing.assert_allclose(offset, 0.0)  # sphere centred on the foot frame = foot centre
        np.testing.assert_allclose(np.linalg.norm(leg.foot_offset), ROBOT.tibia_length)
    assert 0.003 <= ROBOT.foot_radius <= 0.015  # a small rubber foot


# ---------------------------------------------------------------------------------------------
# Dimensions of the standing robot


def test_body_is_12_cm_long() -> None:
    assert ROBOT.body_size[0] == pytest.approx(PAPER_LENGTH, abs=0.005)


def test_nominal_stance_spans_about_28_cm(flat_world: World) -> None:
    feet = kin.foot_positions(ROBOT, nominal_omega())
    # Outer edge to outer edge of the feet, across the robot.
    span = feet[:, 1].max() - feet[:, 1].min() + 2.0 * ROBOT.foot_radius
    assert span == pytest.approx(PAPER_WIDTH, abs=0.015)  # designed 27.2 cm
    settled = flat_world.foot_positions()
    settled_span = settled[:, 1].max() - settled[:, 1].min() + 2.0 * ROBOT.foot_radius
    assert settled_span == pytest.approx(span, abs=1e-3)


def test_standing_height_is_about_10_cm(flat_world: World) -> None:
    stance = nominal_stance(ROBOT)
    half_thickness = 0.5 * ROBOT.body_size[2]
    # From the URDF: the feet rest on the ground (foot centres one radius up) ...
    feet = kin.foot_positions(ROBOT, nominal_omega())
    np.testing.assert_allclose(feet[:, 2], ROBOT.foot_radius, atol=1e-9)
    body_top = stance.body_height + half_thickness
    assert 0.08 <= body_top <= 0.11  # designed 8.75 cm; the knee servos stand ~9.4 cm high
    # ... and in the simulator, after settling under the torque cap.
    omega = flat_world.omega()
    assert abs(omega[3]) < 1e-3 and abs(omega[4]) < 1e-3
    settled_top = omega[2] + half_thickness
    assert settled_top == pytest.approx(body_top, abs=2e-3)
    assert 0.08 <= settled_top <= 0.11
    contacts = flat_world.contacts()
    assert contacts.feet.all() and contacts.non_foot_links == ()  # stands on its feet only


def test_nominal_stance_is_within_joint_limits_with_room_to_move() -> None:
    q = nominal_omega()[6:]
    assert np.all(q > ROBOT.lower) and np.all(q < ROBOT.upper)
    # The controller moves every joint both ways from here: keep well clear of the limits
    # (designed: at least 0.75 rad on every joint).
    margin = np.minimum(q - ROBOT.lower, ROBOT.upper - q)
    assert margin.min() > 0.25, dict(zip(ROBOT.joint_names, margin.round(3)))
    # Not a stretched (singular) leg: the hip-pitch-to-foot distance stays short of full reach.
    k = kin.get_kinematics(ROBOT)
    feet_body = k.body_feet(q)
    for i, leg in enumerate(ROBOT.legs):
        hip_pitch = leg.origins[0] + leg.rotations[0] @ rotation(leg.axes[0], q[3 * i]) @ leg.origins[1]
        reach = np.linalg.norm(feet_body[i] - hip_pitch)
        assert reach < 0.95 * (ROBOT.femur_length + ROBOT.tibia_length)


def test_stands_three_seconds_well_under_the_torque_cap(flat_world: World) -> None:
    flat_world.reset_to_start()
    start = flat_world.omega()
    feet0 = flat_world.foot_positions()
    n = int(round(3.0 / flat_world.settings.timestep))
    peak = np.zeros(12)
    total = 0.0
    for _ in range(n):
        flat_world.step(1)
        torque = np.abs(flat_world.applied_torques())
        peak = np.maximum(peak, torque)
        total += torque.mean()
    # Measured: peak 15.8% of the cap (hip pitch joints), mean 8.0% over joints and steps
    # (DESIGN.md's prototype: ~13%). A saturated servo would sit at 100%: the bound is half.
    assert peak.max() < 0.5 * SERVO_TORQUE, dict(zip(ROBOT.joint_names, (peak / SERVO_TORQUE).round(3)))
    assert total / n < 0.2 * SERVO_TORQUE
    end = flat_world.omega()
    assert abs(math.degrees(end[3])) < 1.0 and abs(math.degrees(end[4])) < 1.0
    assert abs(end[2] - start[2]) < 1e-3  # no sagging
    np.testing.assert_allclose(flat_world.foot_positions(), feet0, atol=1e-3)  # no creeping feet
