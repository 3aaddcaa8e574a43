"""quadclimb.kinematics against PyBullet, finite differences and hand-made geometry."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pybullet as pb
import pytest

from quadclimb import kinematics as kin
from quadclimb.robot import load_robot, nominal_stance, rpy_matrix

ROBOT = load_robot()


def random_omega(rng: np.random.Generator, robot=ROBOT) -> np.ndarray:
    """Random base position, roll/pitch/yaw in ±0.5 rad, joints uniform within their limits."""
    return np.concatenate(
        [rng.uniform(-0.5, 0.5, 3), rng.uniform(-0.5, 0.5, 3), rng.uniform(robot.lower, robot.upper)]
    )


class Bullet:
    """One DIRECT client with the robot loaded free-floating (the test's own client)."""

    def __init__(self, urdf: Path, robot) -> None:
        self.robot = robot
        self.cid = pb.connect(pb.DIRECT)
        self.body = pb.loadURDF(str(urdf), useFixedBase=False, physicsClientId=self.cid)
        n = pb.getNumJoints(self.body, physicsClientId=self.cid)
        info = [pb.getJointInfo(self.body, j, physicsClientId=self.cid) for j in range(n)]
        self.joint_index = {i[1].decode(): i[0] for i in info}
        self.link_index = {i[12].decode(): i[0] for i in info}

    def set_state(self, omega: np.ndarray) -> None:
        # PyBullet places the base's inertial frame: body origin + R @ body COM.
        R = rpy_matrix(*omega[3:6])
        pos = omega[:3] + R @ self.robot.body.com
        quat = pb.getQuaternionFromEuler(omega[3:6].tolist())
        pb.resetBasePositionAndOrientation(self.body, pos.tolist(), quat, physicsClientId=self.cid)
        for name, q in zip(self.robot.joint_names, omega[6:]):
            pb.resetJointState(self.body, self.joint_index[name], float(q), physicsClientId=self.cid)

    def link_state(self, name: str):
        return pb.getLinkState(
            self.body, self.link_index[name], computeForwardKinematics=True, physicsClientId=self.cid
        )

    def feet(self) -> np.ndarray:
        # Index 4: the link frame's world position (the foot centre); index 0 would be its COM.
        return np.array([self.link_state(leg.foot_link.name)[4] for leg in self.robot.legs])

    def link_coms(self) -> tuple[np.ndarray, np.ndarray]:
        base = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.cid)[0]
        coms = [base] + [self.link_state(n)[0] for n in self.robot.link_names]
        masses = [pb.getDynamicsInfo(self.body, -1, physicsClientId=self.cid)[0]] + [
            pb.getDynamicsInfo(self.body, self.link_index[n], physicsClientId=self.cid)[0]
            for n in self.robot.link_names
        ]
        return np.array(coms), np.array(masses)

    def close(self) -> None:
        pb.disconnect(self.cid)


@pytest.fixture(scope="module")
def bullet():
    b = Bullet(ROBOT.urdf_path, ROBOT)
    yield b
    b.close()


def central_difference(f, omega: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """∂f/∂Ω by central differences, result shape f(Ω).shape + (18,)."""
    cols = []
    for k in range(omega.size):
        d = np.zeros_like(omega)
        d[k] = h
        cols.append((np.asarray(f(omega + d)) - np.asarray(f(omega - d))) / (2 * h))
    return np.stack(cols, axis=-1)


# ------------------------------------------------------------------------------------------------
# Forward kinematics and CG against PyBullet
def test_foot_positions_match_pybullet(bullet):
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(200):
        omega = random_omega(rng)
        bullet.set_state(omega)
        ours = kin.foot_positions(ROBOT, omega)
        feet_j, _ = kin.fk_and_jacobians(ROBOT, omega)
        np.testing.assert_allclose(ours, feet_j, atol=1e-15)
        worst = max(worst, np.abs(ours - bullet.feet()).max())
    assert worst < 1e-6, worst


def test_link_coms_and_cg_match_pybullet(bullet):
    rng = np.random.default_rng(2)
    for _ in range(50):
        omega = random_omega(rng)
        bullet.set_state(omega)
        coms, masses = bullet.link_coms()
        np.testing.assert_allclose(kin.get_kinematics(ROBOT).link_masses(), masses, atol=1e-12)
        np.testing.assert_allclose(kin.link_com_positions(ROBOT, omega), coms, atol=1e-6)
        cg_pb = masses @ coms / masses.sum()
        np.testing.assert_allclose(kin.center_of_gravity(ROBOT, omega), cg_pb, atol=1e-6)
        np.testing.assert_allclose(kin.cg_and_jacobian(ROBOT, omega)[0], cg_pb, atol=1e-6)


def test_fk_is_generic_in_the_urdf_arrays(tmp_path):
    """A URDF with tilted joint frames, an oblique knee axis and a turned foot joint: FK must still
    match PyBullet (it reads the chain arrays), while the analytic IK refuses the chain shape."""
    text = ROBOT.urdf_path.read_text()

    def edit(text: str, joint: str, old: str, new: str) -> str:
        at = text.index(f'<joint name="{joint}"')  # the joint's own <origin>/<axis> come first
        assert old in text[at : at + 400]
        return text[:at] + text[at:].replace(old, new, 1)

    text = edit(text, "lf_knee", 'rpy="0 0 0"', 'rpy="0.2 -0.3 0.4"')
    text = edit(text, "lf_knee", '<axis xyz="0 1 0"/>', '<axis xyz="0.3 1 -0.2"/>')
    text = edit(text, "rr_hip_pitch", 'rpy="0 0 0"', 'rpy="-0.1 0.25 0"')
    urdf = tmp_path / "tilted.urdf"
    urdf.write_text(text)
    robot = load_robot(urdf)
    k = kin.Kinematics(robot)
    assert k.ik_unsupported is not None
    with pytest.raises(ValueError, match="make_urdf"):
        kin.leg_ik(k, 0, robot.legs[0].origins[0] + [0.0, 0.1, -0.05])
    b = Bullet(urdf, robot)
    try:
        rng = np.random.default_rng(3)
        for _ in range(30):
            omega = random_omega(rng, robot)
            b.set_state(omega)
            np.testing.assert_allclose(k.foot_positions(omega), b.feet(), atol=1e-6)
            coms, masses = b.link_coms()
            np.testing.assert_allclose(k.link_com_positions(omega), coms, atol=1e-6)
    finally:
        b.close()


# ------------------------------------------------------------------------------------------------
# Jacobians against finite differences
def test_foot_jacobians_match_finite_differences():
    rng = np.random.default_rng(4)
    for _ in range(10):
        omega = random_omega(rng)
        _, jac = kin.fk_and_jacobians(ROBOT, omega)
        fd = central_difference(lambda o: kin.foot_positions(ROBOT, o), omega)
        np.testing.assert_allclose(jac, fd, atol=1e-6)
        # Structure the controller relies on: identity translation part, and leg i moved only by
        # its own three joints.
        np.testing.assert_array_equal(jac[:, :, :3], np.broadcast_to(np.eye(3), (4, 3, 3)))
        for i in range(4):
            others = np.delete(jac[i, :, 6:], np.s_[3 * i : 3 * i + 3], axis=1)
            assert np.all(others == 0.0)


def test_cg_jacobian_matches_finite_differences():
    rng = np.random.default_rng(5)
    for _ in range(10):
        omega = random_omega(rng)
        cg, jcg = kin.cg_and_jacobian(ROBOT, omega)
        np.testing.assert_allclose(cg, kin.center_of_gravity(ROBOT, omega), atol=1e-15)
        fd = central_difference(lambda o: kin.center_of_gravity(ROBOT, o), omega)
        np.testing.assert_allclose(jcg, fd, atol=1e-6)
        feet, jac, cg2, jcg2 = kin.fk_cg_and_jacobians(ROBOT, omega)
        np.testing.assert_array_equal(jcg2, jcg)


def test_rpy_derivatives_match_rotation_matrix():
    rng = np.random.default_rng(6)
    for _ in range(5):
        rpy = rng.uniform(-1.5, 1.5, 3)
        Rd = kin.rpy_with_derivatives(*rpy)
        np.testing.assert_allclose(Rd[0], rpy_matrix(*rpy), atol=1e-15)
        h = 1e-6
        for j in range(3):
            d = np.zeros(3)
            d[j] = h
            fd = (rpy_matrix(*(rpy + d)) - rpy_matrix(*(rpy - d))) / (2 * h)
            np.testing.assert_allclose(Rd[1 + j], fd, atol=1e-8)


# ------------------------------------------------------------------------------------------------
# Nullspace projection (eq. 4-5)
def stance_omega() -> np.ndarray:
    st = nominal_stance(ROBOT)
    q = kin.stance_ik(ROBOT, st.feet_body)
    return np.concatenate([[0.0, 0.0, st.body_height, 0.05, -0.04, 0.1], q])


def test_projected_step_keeps_support_feet_still_to_second_order():
    rng = np.random.default_rng(7)
    omega = stance_omega() + np.concatenate([np.zeros(6), rng.uniform(-0.05, 0.05, 12)])
    moving, support = 0, (1, 2, 3)
    feet, jac = kin.fk_and_jacobians(ROBOT, omega)
    phi = kin.support_jacobian(jac, support)
    assert phi.shape == (18, 9)
    np.testing.assert_array_equal(phi[:, 3:6], jac[2].T)
    # A direction that pulls the moving foot forward plus random state noise.
    g = jac[moving].T @ np.array([1.0, 0.0, 0.5]) + 0.2 * rng.normal(size=18)
    gs = kin.project_nullspace(phi, g)
    assert np.abs(phi.T @ gs).max() < 1e-12
    np.testing.assert_allclose(kin.nullspace_projector(phi) @ g, gs, atol=1e-12)
    # Eq. 4: g* is the closest point to g in the nullspace, so g - g* lies in range(Φ).
    coef, *_ = np.linalg.lstsq(phi, g - gs, rcond=None)
    np.testing.assert_allclose(phi @ coef, g - gs, atol=1e-12)
    direction = gs / np.linalg.norm(gs)
    ratios = []
    for eps in (1e-2, 1e-3):
        new = kin.foot_positions(ROBOT, omega + eps * direction)
        support_move = np.linalg.norm(new[list(support)] - feet[list(support)], axis=1).max()
        moving_move = np.linalg.norm(new[moving] - feet[moving])
        ratios.append(support_move / eps**2)
        assert support_move < 0.01 * moving_move, (eps, support_move, moving_move)
        assert moving_move > 0.02 * eps  # the projection kept a real motion of the moving foot
    assert max(ratios) < 0.1  # m per unit step² (0.008 here), bounded: the error is second order
    # Second order: going 10x smaller shrinks the drift ~100x (ratio nearly constant).
    assert 0.5 < ratios[1] / ratios[0] < 2.0, ratios
    # Without the projection the support feet move to first order.
    raw = kin.foot_positions(ROBOT, omega + 1e-3 * g / np.linalg.norm(g))
    assert np.linalg.norm(raw[list(support)] - feet[list(support)], axis=1).max() > 1e-5


def test_project_nullspace_handles_rank_deficient_phi():
    rng = np.random.default_rng(8)
    phi = rng.normal(size=(18, 9))
    phi[:, 8] = phi[:, 7] - phi[:, 2]
    g = rng.normal(size=18)
    gs = kin.project_nullspace(phi, g)
    assert np.abs(phi.T @ gs).max() < 1e-9
    P_ref = np.eye(18) - phi @ np.linalg.pinv(phi)
    np.testing.assert_allclose(gs, P_ref @ g, atol=1e-9)
    np.testing.assert_allclose(kin.nullspace_projector(phi), P_ref, atol=1e-9)


# ------------------------------------------------------------------------------------------------
# Support margin ξ (appendix)
TRI = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])


@pytest.mark.parametrize(
    "cg, expected",
    [
        ((0.2, 0.3), 0.2),  # inside: nearest edge is x = 0
        ((0.4, 0.1), 0.1),  # inside: nearest edge is y = 0
        ((0.45, 0.45), 0.1 / math.sqrt(2)),  # inside: nearest is the hypotenuse
        ((0.5, 0.0), 0.0),  # on an edge
        ((0.5, 0.5), 0.0),  # on the hypotenuse
        ((0.5, -0.3), -0.3),  # outside below
        ((1.0, 1.0), -1.0 / math.sqrt(2)),  # outside beyond the hypotenuse
        ((-0.2, -0.1), -0.2),  # outside a corner: min over the edge lines
    ],
)
def test_support_margin_values_and_signs(cg, expected):
    for order in ([0, 1, 2], [0, 2, 1], [2, 1, 0], [1, 2, 0]):  # both orientations
        assert kin.support_margin(TRI[order], np.array(cg)) == pytest.approx(expected, abs=1e-12)


def test_support_margin_equilateral_centroid_is_inradius():
    side = 0.2
    tri = np.array([[0.0, 0.0], [side, 0.0], [side / 2, side * math.sqrt(3) / 2]]) + [0.3, -0.1]
    centroid = tri.mean(0)
    assert kin.support_margin(tri, centroid) == pytest.approx(side / (2 * math.sqrt(3)), abs=1e-12)
    assert kin.support_margin(tri[::-1], centroid) == pytest.approx(side / (2 * math.sqrt(3)), abs=1e-12)


def test_support_margin_degenerate_inputs():
    collinear = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    assert kin.support_margin(collinear, np.array([0.5, 0.3])) == pytest.approx(-0.3)
    assert kin.support_margin(collinear, np.array([0.5, -0.3])) == pytest.approx(-0.3)
    with pytest.raises(ValueError, match="coincident"):
        kin.support_margin(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 1.0]]), np.zeros(2))


def test_support_margin_gradient_matches_finite_differences():
    rng = np.random.default_rng(9)
    h = 1e-7
    for trial in range(40):
        feet = rng.uniform(-0.15, 0.15, (3, 2))
        cg = rng.uniform(-0.2, 0.2, 2)
        xi, dfeet, dcg = kin.support_margin_grad(feet, cg)
        assert xi == pytest.approx(kin.support_margin(feet, cg), abs=1e-15)
        x = np.concatenate([feet.ravel(), cg])
        fd = np.empty(8)
        for k in range(8):
            e = np.zeros(8)
            e[k] = h
            f = lambda v: kin.support_margin(v[:6].reshape(3, 2), v[6:])  # noqa: E731
            fd[k] = (f(x + e) - f(x - e)) / (2 * h)
        np.testing.assert_allclose(np.concatenate([dfeet.ravel(), dcg]), fd, atol=1e-6)
        # ξ moves with the CG along the active edge's unit normal.
        assert np.linalg.norm(dcg) == pytest.approx(1.0)


def test_support_margin_of_state_gradient_matches_finite_differences():
    rng = np.random.default_rng(10)
    base = stance_omega()
    for support in ((1, 2, 3), (0, 3, 2), (0, 1, 2)):
        omega = base + np.concatenate([rng.uniform(-0.01, 0.01, 6), rng.uniform(-0.1, 0.1, 12)])
        xi, grad = kin.support_margin_of_state(ROBOT, omega, support)
        feet = kin.foot_positions(ROBOT, omega)[list(support), :2]
        assert xi == pytest.approx(kin.support_margin(feet, kin.center_of_gravity(ROBOT, omega)[:2]))

        def f(o):
            return kin.support_margin(
                kin.foot_positions(ROBOT, o)[list(support), :2], kin.center_of_gravity(ROBOT, o)[:2]
            )

        np.testing.assert_allclose(grad, central_difference(f, omega), atol=1e-6)


# ------------------------------------------------------------------------------------------------
# Inverse kinematics
def test_leg_ik_round_trips_fk():
    rng = np.random.default_rng(11)
    k = kin.get_kinematics(ROBOT)
    lower, upper = ROBOT.lower.reshape(4, 3), ROBOT.upper.reshape(4, 3)
    for _ in range(100):
        q = rng.uniform(ROBOT.lower, ROBOT.upper).reshape(4, 3)
        q[:, 2] = rng.uniform(0.05, upper[:, 2])  # the knee-down branch the IK picks
        targets = k.body_feet(q.ravel())
        for leg in range(4):
            q_ik = kin.leg_ik(ROBOT, leg, targets[leg])
            np.testing.assert_allclose(q_ik, q[leg], atol=1e-9)
            assert np.all(q_ik >= lower[leg] - 1e-9) and np.all(q_ik <= upper[leg] + 1e-9)
        q_all = kin.stance_ik(ROBOT, targets)
        np.testing.assert_allclose(k.body_feet(q_all), targets, atol=1e-12)


def test_nominal_stance_ik_within_limits_and_reproduces_feet():
    st = nominal_stance(ROBOT)
    q = kin.stance_ik(ROBOT, st.feet_body)
    assert np.all(q >= ROBOT.lower) and np.all(q <= ROBOT.upper)
    assert np.all(q.reshape(4, 3)[:, 2] > 0)  # knee-down branch
    omega = np.concatenate([[0.1, -0.2, st.body_height, 0.0, 0.0, 0.3], q])
    world = kin.foot_positions(ROBOT, omega)
    np.testing.assert_allclose(kin.body_frame_feet(ROBOT, omega, world), st.feet_body, atol=1e-9)
    np.testing.assert_allclose(world[:, 2], ROBOT.foot_radius, atol=1e-9)  # on the ground


def test_leg_ik_rejects_unreachable_targets():
    hip = ROBOT.legs[0].origins[0]
    reach = ROBOT.coxa_length + ROBOT.femur_length + ROBOT.tibia_length
    with pytest.raises(ValueError, match="out of reach"):
        kin.leg_ik(ROBOT, 0, hip + [0.0, reach + 0.01, 0.0])
    with pytest.raises(ValueError, match="hip-yaw axis"):
        kin.leg_ik(ROBOT, 0, hip + [0.0, 0.0, -0.05])
    # Reachable geometrically, but the hip yaw would need ~pi/2 (limit 1 rad).
    behind = hip + [-(ROBOT.coxa_length + 0.08), 0.0, -0.05]
    with pytest.raises(ValueError, match="lf_hip_yaw"):
        kin.leg_ik(ROBOT, 0, behind)
    q = kin.leg_ik(ROBOT, 0, behind, check_limits=False)
    np.testing.assert_allclose(kin.get_kinematics(ROBOT).body_feet(np.tile(q, 4))[0], behind, atol=1e-12)


def test_ik_refuses_a_chain_of_another_shape():
    legs = list(ROBOT.legs)
    axes = legs[2].axes.copy()
    axes[1] = [1.0, 0.0, 0.0]  # hip pitch about x: not make_urdf.py's chain
    legs[2] = dataclasses.replace(legs[2], axes=axes)
    robot = dataclasses.replace(ROBOT, legs=tuple(legs))
    k = kin.Kinematics(robot)
    assert "hip pitch axis" in k.ik_unsupported
    with pytest.raises(ValueError, match="make_urdf"):
        kin.stance_ik(k, nominal_stance(ROBOT).feet_body)


def test_bench_kinematics_reports_medians():
    out = kin.bench_kinematics(n=40)
    assert {"fk_and_jacobians", "project_nullspace"} <= out.keys()
    # Microseconds per call: each of these numpy calls costs more than half a microsecond and
    # (even on a loaded machine) far less than 10 ms. Seconds or nanoseconds would fail.
    assert all(0.5 < v < 1e4 for v in out.values()), out
