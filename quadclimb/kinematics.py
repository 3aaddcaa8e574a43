"""Pure-numpy kinematics of the quadruped over the 18-d state Ω (paper sections II-III).

Ω = (x, y, z, roll ψ1, pitch ψ2, yaw ψ3, q1..q12), joints leg by leg (hip yaw, hip pitch, knee),
feet LF=0, RF=1, LR=2, RR=3 (DESIGN.md). The body orientation is R = Rz(ψ3) Ry(ψ2) Rx(ψ1) and a
body-frame point p is at `base + R @ p` in the world (eq. 1). Units: m, rad, kg.

Everything is computed generically from the chain arrays of `RobotModel.legs` (joint origins,
rotations, axes, foot offset), so a regenerated URDF keeps working; only the analytic leg IK
assumes the chain shape of `scripts/make_urdf.py` and checks it once per robot. Per-robot
constants live in a `Kinematics` object built once (`get_kinematics`, cached); the per-call work
is a handful of batched (4, ...) array operations, because at these sizes numpy's per-call
overhead, not arithmetic, sets the cost.

No PyBullet here (numpy, plus scipy's raw LAPACK Cholesky solve for the 9x9 system of eq. 5):
`tests/test_kinematics.py` checks this module against PyBullet's link states.
"""

from __future__ import annotations

import math
import timeit
import xml.etree.ElementTree as ET
from collections.abc import Sequence

import numpy as np
from scipy.linalg.lapack import dposv as _dposv

from quadclimb.robot import N_STATE, RobotModel, load_robot, rpy_matrix

N_LEGS = 4
_EYE3 = np.eye(3)


def _skew(v: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) cross-product matrices, skew(a) @ b = a x b."""
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def rpy_with_derivatives(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(4, 3, 3): R = Rz(yaw) Ry(pitch) Rx(roll) and its partial derivatives w.r.t. roll, pitch
    and yaw (Euler-angle derivatives, as the state Ω uses Euler angles, not angular velocity).

    Closed form in scalar math: one `np.array` call is far cheaper than composing 3x3 products.
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    spsr, spcr, cpsr, cpcr = sp * sr, sp * cr, cp * sr, cp * cr
    # A flat list is half the cost of a nested one for np.array.
    return np.array(
        [
            cy * cp, cy * spsr - sy * cr, cy * spcr + sy * sr,
            sy * cp, sy * spsr + cy * cr, sy * spcr - cy * sr,
            -sp, cpsr, cpcr,
            # d/droll
            0.0, cy * spcr + sy * sr, -cy * spsr + sy * cr,
            0.0, sy * spcr - cy * sr, -sy * spsr - cy * cr,
            0.0, cpcr, -cpsr,
            # d/dpitch
            -cy * sp, cy * cpsr, cy * cpcr,
            -sy * sp, sy * cpsr, sy * cpcr,
            -cp, -spsr, -spcr,
            # d/dyaw
            -sy * cp, -sy * spsr - cy * cr, -sy * spcr + cy * sr,
            cy * cp, cy * spsr - sy * cr, cy * spcr + sy * sr,
            0.0, 0.0, 0.0,
        ]
    ).reshape(4, 3, 3)  # fmt: skip


def _foot_joint_rotations(robot: RobotModel) -> np.ndarray:
    """(4, 3, 3) rotation of each fixed tibia->foot joint, read from the URDF.

    `LegChain` stores only the foot offset; the rotation matters for the foot link's COM (zero in
    the shipped URDF, so this is about not silently assuming it)."""
    out = np.tile(_EYE3, (N_LEGS, 1, 1))
    try:
        root = ET.parse(robot.urdf_path).getroot()
    except (OSError, ET.ParseError):
        return out
    joints = {j.get("name"): j for j in root.findall("joint")}
    for i, leg in enumerate(robot.legs):
        joint = joints.get(f"{leg.name}_foot_fixed")
        origin = joint.find("origin") if joint is not None else None
        if origin is not None and origin.get("rpy"):
            out[i] = rpy_matrix(*(float(v) for v in origin.get("rpy").split()))
    return out


class _ChainWork:
    """The chain core's work arrays (joint-major, so each joint's slice is contiguous) and fixed
    views of them, made once per `Kinematics`."""

    def __init__(self, T2: np.ndarray) -> None:
        self.coef = np.empty(36)  # (1, sin q, cos q) per joint
        self.coef_rows = self.coef.reshape(3, N_LEGS, 1, 3)
        self.M_rows = np.empty((3, N_LEGS, 1, 9))
        self.M = self.M_rows.reshape(3, N_LEGS, 3, 3)
        self.A = np.empty((3, N_LEGS, 3, 3))
        self.T = np.empty((3, N_LEGS, 3, 2))
        self.T[2] = T2
        self.M0, self.M1, self.M2 = self.M
        self.A0, self.A1, self.A2 = self.A
        self.T0, self.T1 = self.T[0], self.T[1]
        self.AK = np.empty((3, N_LEGS, 3, 3))
        # dq[xyz, foot/moment, leg, joint], written through its (joint, leg, xyz, column) view.
        self.dq = np.empty((3, 24))
        self.dq_joint_major = self.dq.reshape(3, 2, N_LEGS, 3).transpose(3, 2, 0, 1)

    def __reduce__(self) -> tuple:
        # Pickling or deep-copying would turn the views into independent arrays: build afresh.
        return (_ChainWork, (self.T[2].copy(),))


class Kinematics:
    """Per-robot constants of the four leg chains, batched over legs as (4, 3 joints, ...).

    Chain of leg i (all arrays from `robot.legs[i]`): joint k's frame sits at `origins[k]` with
    rotation `rotations[k]` in its parent's frame and turns about `axes[k]` (own frame); the foot
    centre is `foot_offset` in the tibia frame. Build with `get_kinematics(robot)`.

    The chain core writes its intermediates into work arrays kept on the object (it runs every
    control step, and at these sizes each numpy call, allocation or view costs about as much as
    its arithmetic), so one Kinematics must not be used from two threads at once.
    """

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        legs = robot.legs
        if len(legs) != N_LEGS:
            raise ValueError(f"expected {N_LEGS} legs, got {len(legs)}")
        self.origins = np.stack([leg.origins for leg in legs])  # (4, 3 joints, 3)
        self.rotations = np.stack([leg.rotations for leg in legs])  # (4, 3, 3, 3)
        self.axes = np.stack([leg.axes for leg in legs])  # (4, 3, 3)
        self.foot_offset = np.stack([leg.foot_offset for leg in legs])  # (4, 3)
        self.foot_rotation = _foot_joint_rotations(robot)  # (4, 3, 3)
        self.K = _skew(self.axes)  # (4, 3, 3, 3): d/dq Rot(a, q) = K Rot
        self.K2 = self.K @ self.K
        basis = np.stack(
            [self.rotations @ (_EYE3 + self.K2), self.rotations @ self.K, -self.rotations @ self.K2], 2
        )  # (4, 3 joints, 3 terms, 3, 3)
        # The chain core works joint-major, (3 joints, 4 legs, ...), so that each joint's arrays
        # are contiguous slices: products and sums on them then need no strided iteration.
        self._rot_basis = np.ascontiguousarray(basis.reshape(N_LEGS, 3, 3, 9).swapaxes(0, 1))
        self._K_joint_major = np.ascontiguousarray(self.K.swapaxes(0, 1))
        # sin(0 q + π/2) = 1, sin q, sin(q + π/2) = cos q: q gathered joint-major, three times
        # over (`_coef_index`), then scaled and shifted elementwise with no broadcasting.
        joint, leg = np.meshgrid(np.arange(3), np.arange(N_LEGS), indexing="ij")
        self._coef_index = np.repeat((3 * leg + joint).reshape(12), 3)
        self._coef_scale = np.tile([0.0, 1.0, 1.0], 12)
        self._coef_phase = np.tile([0.5 * np.pi, 0.0, 0.5 * np.pi], 12)
        self.lower = np.asarray(robot.lower, dtype=float)
        self.upper = np.asarray(robot.upper, dtype=float)

        # Masses and COMs: link k of a leg is the child of joint k (coxa, femur, tibia), then the
        # foot rigidly attached to the tibia.
        m = np.array([[lk.mass for lk in leg.links] for leg in legs])  # (4, 3)
        c = np.stack([np.stack([lk.com for lk in leg.links]) for leg in legs])  # (4, 3, 3)
        m_foot = np.array([leg.foot_link.mass for leg in legs])
        c_foot = np.stack([leg.foot_link.com for leg in legs])
        self.link_mass = m
        self.link_com = c
        self.foot_mass = m_foot
        self.foot_com_tibia = self.foot_offset + np.einsum("lij,lj->li", self.foot_rotation, c_foot)
        self.body_mass = float(robot.body.mass)
        self.body_com = np.asarray(robot.body.com, dtype=float)
        self.total_mass = self.body_mass + float(m.sum() + m_foot.sum())
        # Mass downstream of (and including) link k: m_ge[:, k].
        m_ge = np.stack([m[:, 2] + m_foot, m[:, 1] + m[:, 2] + m_foot, m.sum(1) + m_foot], 1)[:, ::-1]
        self.mass_downstream = m_ge  # (4, 3) kg

        # Backward recursion over the chain, foot point and mass moment side by side as two
        # columns: T_k = C_k + M_{k+1} T_{k+1} with T_2 constant in the tibia frame. Column 0 is
        # the foot centre, column 1 the first mass moment sum_{links >= k} m * com (kg m), both in
        # frame k. The derivatives of either w.r.t. q_k are A_k K_k T_k.
        self.T2 = np.stack(
            [self.foot_offset, m[:, 2, None] * c[:, 2] + m_foot[:, None] * self.foot_com_tibia], -1
        )  # (4, 3, 2)
        o = self.origins
        self.C1 = np.stack([o[:, 2], m[:, 1, None] * c[:, 1] + m_ge[:, 2, None] * o[:, 2]], -1)
        self.C0 = np.stack([o[:, 1], m[:, 0, None] * c[:, 0] + m_ge[:, 1, None] * o[:, 1]], -1)
        self.Ctop = np.stack([o[:, 0], m_ge[:, 0, None] * o[:, 0]], -1)
        self._body_moment = self.body_mass * self.body_com  # kg m, body frame
        # The Jacobians start as the base-position identity, zeros elsewhere, and the rest is put
        # at flat indices of the (4, 3, 18): the Euler-angle columns 3..5 from (4 legs, 3 angles
        # a, xyz) and leg i's joint block (rows xyz, columns 6+3i..8+3i) from (xyz, 3i + joint).
        self._jac_base = np.zeros((N_LEGS, 3, N_STATE))
        self._jac_base[:, :, :3] = _EYE3
        self._jcg_base = np.zeros((3, N_STATE))
        self._jcg_base[:, :3] = _EYE3
        leg, angle, xyz = np.ix_(np.arange(N_LEGS), np.arange(3), np.arange(3))
        self._angle_cols = (leg * 3 * N_STATE + xyz * N_STATE + 3 + angle).reshape(N_LEGS, 9)
        self._cg_angle_cols = self._angle_cols[0].reshape(3, 3)  # the CG's: (angle a, xyz)
        xyz, joint = np.arange(3)[:, None], np.arange(12)[None, :]
        self._leg_block = (joint // 3) * 3 * N_STATE + xyz * N_STATE + 6 + joint
        self._work = _ChainWork(self.T2)
        self._ik = self._check_ik_shape()

    # ----------------------------------------------------------------------------------------
    # Chain core
    def _joint_frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint-major (3 joints, 4 legs, 3, 3): M, each joint's rotation relative to its parent,
        rotations[k] @ Rot(a_k, q_k); A, each joint's (child link's) frame orientation in the
        body frame. Both are the work arrays: valid until the next call."""
        w = self._work
        # Rodrigues, premultiplied by the fixed joint rotation: M = B0 + sin q B1 + cos q B2 with
        # B0 = R (I + K²), B1 = R K, B2 = -R K², as one small matmul over (1, sin q, cos q).
        coef = w.coef
        np.asarray(q, dtype=float).take(self._coef_index, out=coef)
        coef *= self._coef_scale
        coef += self._coef_phase
        np.sin(coef, out=coef)
        np.matmul(w.coef_rows, self._rot_basis, out=w.M_rows)
        w.A0[...] = w.M0
        np.matmul(w.M0, w.M1, out=w.A1)
        np.matmul(w.A1, w.M2, out=w.A2)
        return w.M, w.A

    def _tails(self) -> tuple[np.ndarray, np.ndarray]:
        """After `_joint_frames`: T (3 joints, 4 legs, 3, 2), foot centre and downstream mass
        moment in each joint frame (the work array); top (4, 3, 2), the same in the body frame."""
        w = self._work
        # T_k = C_k + M_{k+1} T_{k+1}: the product written in place, C_k added to it (addition
        # commutes exactly). T_2 is constant, set once.
        np.matmul(w.M2, self.T2, out=w.T1)
        w.T1 += self.C1
        np.matmul(w.M1, w.T1, out=w.T0)
        w.T0 += self.C0
        top = w.M0 @ w.T0
        top += self.Ctop
        return w.T, top

    def body_feet(self, q: np.ndarray) -> np.ndarray:
        """(4, 3) foot centres in the body frame for joints q (12,) rad."""
        self._joint_frames(q)
        return self._tails()[1][..., 0]

    # ----------------------------------------------------------------------------------------
    # Forward kinematics over Ω
    def foot_positions(self, omega: np.ndarray) -> np.ndarray:
        """(4, 3) world foot centres (eq. 1)."""
        omega = np.asarray(omega, dtype=float)
        R = rpy_matrix(*omega[3:6].tolist())
        return omega[:3] + self.body_feet(omega[6:]) @ R.T

    def fk_and_jacobians(self, omega: np.ndarray, with_cg: bool = False) -> tuple[np.ndarray, ...]:
        """World feet (4, 3) and jac (4, 3, 18), jac[i] = ∂u^i/∂Ω.

        With `with_cg`, also returns the CG (3,) and its Jacobian (3, 18) from the same pass."""
        omega = np.asarray(omega, dtype=float)
        Rd = rpy_with_derivatives(*omega[3:6].tolist())
        A = self._joint_frames(omega[6:])[1]
        T, top = self._tails()
        # ∂/∂q_k of a point fixed in frame k (coordinates T_k) is A_k K_k T_k, since
        # d/dq Rot(a, q) = Rot K and Rot commutes with K. Written transposed into the layout
        # (xyz, foot/moment, leg, joint), so that the rotation into the world frame is one
        # (3, 3) @ (3, 24) product: dqw[:, :12] holds the feet's joint columns, dqw[:, 12:] the
        # CG's. Each element of a matrix-matrix product is one fused multiply-add chain over the
        # inner index, whatever the batching or memory layout, so this equals R @ dq batched per
        # joint bit for bit (matrix-vector products are not like that and keep their shapes).
        w = self._work
        np.matmul(A, self._K_joint_major, out=w.AK)
        np.matmul(w.AK, T, out=w.dq_joint_major)
        dqw = Rd[0] @ w.dq
        # One product for R and its three derivatives applied to the body-frame feet: columns
        # 3a + xyz of feet_rd are (∂^a R) p_i for a = 0 (R itself), roll, pitch, yaw.
        feet_rd = top[..., 0] @ Rd.reshape(12, 3).T  # (4 legs, 12)
        feet = feet_rd[:, :3] + omega[:3]
        jac = self._jac_base.copy()
        jac.put(self._angle_cols, feet_rd[:, 3:])
        jac.put(self._leg_block, dqw[:, :12])
        if not with_cg:
            return feet, jac
        cg_b = (self._body_moment + np.add.reduce(top[..., 1], 0)) / self.total_mass  # .sum(0), unwrapped
        cg_rd = Rd @ cg_b  # (4, 3): R cg_b and its derivatives, one matrix-vector product each
        cg = cg_rd[0] + omega[:3]
        jcg = self._jcg_base.copy()
        jcg.put(self._cg_angle_cols, cg_rd[1:])
        np.divide(dqw[:, 12:], self.total_mass, out=jcg[:, 6:])
        return feet, jac, cg, jcg

    def link_com_positions(self, omega: np.ndarray) -> np.ndarray:
        """(17, 3) world COMs: body, then per leg coxa, femur, tibia, foot (URDF link order)."""
        omega = np.asarray(omega, dtype=float)
        R = rpy_matrix(*omega[3:6].tolist())
        A = self._joint_frames(omega[6:])[1].swapaxes(0, 1)  # leg-major (4, 3 joints, 3, 3)
        p = np.empty((N_LEGS, 4, 3))  # per link: frame origin in the body frame
        p[:, 0] = self.origins[:, 0]
        for k in (1, 2):  # joint k's origin, placed by its parent frame A_{k-1}
            p[:, k] = p[:, k - 1] + (A[:, k - 1] @ self.origins[:, k, :, None])[..., 0]
        com = np.empty((N_LEGS, 4, 3))
        com[:, :3] = p[:, :3] + (A @ self.link_com[..., None])[..., 0]
        com[:, 3] = p[:, 2] + (A[:, 2] @ self.foot_com_tibia[..., None])[..., 0]
        body = np.vstack([self.body_com, com.reshape(16, 3)])
        return omega[:3] + body @ R.T

    def link_masses(self) -> np.ndarray:
        """(17,) kg, in the order of `link_com_positions`."""
        legs = np.concatenate([self.link_mass, self.foot_mass[:, None]], 1).ravel()
        return np.concatenate([[self.body_mass], legs])

    def center_of_gravity(self, omega: np.ndarray) -> np.ndarray:
        """(3,) world CG (m)."""
        omega = np.asarray(omega, dtype=float)
        R = rpy_matrix(*omega[3:6].tolist())
        self._joint_frames(omega[6:])
        top = self._tails()[1]
        cg_b = (self.body_mass * self.body_com + top[..., 1].sum(0)) / self.total_mass
        return omega[:3] + R @ cg_b

    def cg_and_jacobian(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """CG (3,) and ∂CG/∂Ω (3, 18)."""
        _, _, cg, jcg = self.fk_and_jacobians(omega, with_cg=True)
        return cg, jcg

    # ----------------------------------------------------------------------------------------
    # Inverse kinematics
    def _check_ik_shape(self) -> dict | None:
        """Check the chain has make_urdf.py's shape; return the IK constants, or None (and keep
        the reason in `ik_unsupported`) if it does not. FK keeps working either way."""
        self.ik_unsupported: str | None = None
        tol = 1e-9
        o, Rm, a, f = self.origins, self.rotations, self.axes, self.foot_offset
        problems = []
        # Hip yaw axis vertical in the body frame, joint frame turned about z only.
        if not np.allclose(np.abs(a[:, 0]), [0, 0, 1], atol=tol):
            problems.append("hip-yaw axis is not the joint frame's z axis")
        if not np.allclose(Rm[:, 0, :, 2], [0, 0, 1], atol=tol):
            problems.append("hip-yaw joint frame is not a rotation about the body z axis")
        for k, name in ((1, "hip pitch"), (2, "knee")):
            if not np.allclose(Rm[:, k], _EYE3, atol=tol):
                problems.append(f"{name} joint has a non-zero rpy")
            if not np.allclose(np.abs(a[:, k]), [0, 1, 0], atol=tol):
                problems.append(f"{name} axis is not the joint frame's y axis")
        for name, vec in (("coxa", o[:, 1]), ("femur", o[:, 2]), ("tibia", f)):
            if not (np.allclose(vec[:, 1:], 0.0, atol=tol) and np.all(vec[:, 0] > 0)):
                problems.append(f"{name} does not lie along its frame's +x axis")
        if problems:
            self.ik_unsupported = "; ".join(problems)
            return None
        return {
            "s_yaw": a[:, 0, 2],  # +1: positive q turns about +z
            "s_pitch": a[:, 1, 1],
            "s_knee": a[:, 2, 1],
            "L0": o[:, 1, 0],
            "L1": o[:, 2, 0],
            "L2": f[:, 0],
        }

    def leg_ik_batch(
        self, legs: Sequence[int] | np.ndarray, feet_body: np.ndarray, check_limits: bool = True
    ) -> np.ndarray:
        """Analytic IK of several legs: feet_body (n, 3) body-frame foot centres -> (n, 3) joints.

        Branch: the tibia bent downward relative to the femur (knee angle > 0 in make_urdf.py's
        convention), and the leg's vertical plane pointing outward from the hip-yaw axis unless
        only the folded-back plane (foot inboard of the yaw axis) keeps the hip yaw in limits.
        Raises ValueError for a target out of the planar 2-link annulus, on the hip-yaw axis, or
        (with `check_limits`) needing a joint beyond its URDF limit.
        """
        if self._ik is None:
            raise ValueError(f"leg IK needs the chain of scripts/make_urdf.py: {self.ik_unsupported}")
        legs = np.asarray(legs, dtype=int).reshape(-1)
        p = np.asarray(feet_body, dtype=float).reshape(-1, 3)
        c = {k: v[legs] for k, v in self._ik.items()}
        # Into the hip-yaw joint's frame (before its rotation): the leg then lies in the vertical
        # plane at angle φ about z, so the hip yaw is a pure azimuth.
        d = np.einsum("nji,nj->ni", self.rotations[legs, 0], p - self.origins[legs, 0])
        horiz = np.hypot(d[:, 0], d[:, 1])
        if np.any(horiz < 1e-9):
            raise ValueError(f"foot target on the hip-yaw axis of leg(s) {legs[horiz < 1e-9].tolist()}")
        # Azimuth branch: the leg pointing outward (in-plane reach +horiz) unless that yaw is out
        # of limits and the folded-back one (azimuth ± π, reach -horiz) is within them; with a
        # yaw range under 2π at most one of the two lies inside.
        phi = np.arctan2(d[:, 1], d[:, 0])
        lo = self.lower.reshape(4, 3)[legs] - 1e-9
        hi = self.upper.reshape(4, 3)[legs] + 1e-9
        q = np.empty((len(legs), 3))
        q[:, 0] = c["s_yaw"] * phi
        flipped = c["s_yaw"] * (phi - np.copysign(np.pi, phi))
        outside = (q[:, 0] < lo[:, 0]) | (q[:, 0] > hi[:, 0])
        use_flip = outside & (flipped >= lo[:, 0]) & (flipped <= hi[:, 0])
        q[:, 0] = np.where(use_flip, flipped, q[:, 0])
        horiz = np.where(use_flip, -horiz, horiz)
        r = horiz - c["L0"]  # horizontal reach from the hip-pitch axis
        h = d[:, 2]
        L1, L2 = c["L1"], c["L2"]
        cos_b = (r * r + h * h - L1 * L1 - L2 * L2) / (2.0 * L1 * L2)
        bad = np.abs(cos_b) > 1.0 + 1e-12
        if np.any(bad):
            raise ValueError(
                f"foot target out of reach of leg(s) {legs[bad].tolist()}: distance from the hip-pitch "
                f"axis {np.hypot(r, h)[bad].round(5).tolist()} m, reachable "
                f"[{np.abs(L1 - L2)[bad].round(5).tolist()}, {(L1 + L2)[bad].round(5).tolist()}] m"
            )
        beta = np.arccos(np.clip(cos_b, -1.0, 1.0))  # tibia bend below the femur line, >= 0
        # Femur elevation above horizontal; the tibia's is alpha - beta.
        alpha = np.arctan2(h, r) + np.arctan2(L2 * np.sin(beta), L1 + L2 * np.cos(beta))
        # A rotation by q about s*y turns x up by -s*q, so elevation = -s q.
        q[:, 1] = -c["s_pitch"] * alpha
        q[:, 2] = c["s_knee"] * beta
        if check_limits:
            out = (q < lo) | (q > hi)
            if np.any(out):
                n, k = np.argwhere(out)[0]
                name = self.robot.joint_names[3 * legs[n] + k]
                raise ValueError(
                    f"foot target {p[n].round(5).tolist()} needs {name} = {q[n, k]:.4f} rad, "
                    f"outside [{lo[n, k] + 1e-9:.4f}, {hi[n, k] - 1e-9:.4f}]"
                )
        return q


_CACHE: dict[int, tuple[RobotModel, Kinematics]] = {}


def get_kinematics(robot: RobotModel | Kinematics) -> Kinematics:
    """The cached `Kinematics` of a robot (RobotModel holds arrays, so it is keyed by identity;
    the cache keeps the model alive so the id is never reused)."""
    if isinstance(robot, Kinematics):
        return robot
    hit = _CACHE.get(id(robot))
    if hit is None or hit[0] is not robot:
        hit = (robot, Kinematics(robot))
        _CACHE[id(robot)] = hit
    return hit[1]


# --------------------------------------------------------------------------------------------
# Module-level API (docs/architecture.md). `robot` may be a RobotModel or a Kinematics.
def foot_positions(robot: RobotModel | Kinematics, omega: np.ndarray) -> np.ndarray:
    """(4, 3) m, world foot centres u^i for state Ω (18,) (eq. 1)."""
    return get_kinematics(robot).foot_positions(omega)


def fk_and_jacobians(robot: RobotModel | Kinematics, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World foot centres (4, 3) m and jac (4, 3, 18) with jac[i] = ∂u^i/∂Ω (analytic).

    Columns 0-2 (base position) are the identity, 3-5 the Euler-angle derivatives ∂R/∂ψ_j @ p,
    and only leg i's three joint columns 6+3i..8+3i are non-zero among the joint columns."""
    return get_kinematics(robot).fk_and_jacobians(omega)


def link_com_positions(robot: RobotModel | Kinematics, omega: np.ndarray) -> np.ndarray:
    """(17, 3) m world COMs: body, then per leg (LF, RF, LR, RR) coxa, femur, tibia, foot."""
    return get_kinematics(robot).link_com_positions(omega)


def center_of_gravity(robot: RobotModel | Kinematics, omega: np.ndarray) -> np.ndarray:
    """(3,) m, the robot's world centre of gravity."""
    return get_kinematics(robot).center_of_gravity(omega)


def cg_and_jacobian(robot: RobotModel | Kinematics, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """CG (3,) m and its analytic Jacobian ∂CG/∂Ω (3, 18)."""
    return get_kinematics(robot).cg_and_jacobian(omega)


def fk_cg_and_jacobians(
    robot: RobotModel | Kinematics, omega: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """feet (4, 3), jac (4, 3, 18), cg (3,), jcg (3, 18) in one pass (what the controller needs)."""
    return get_kinematics(robot).fk_and_jacobians(omega, with_cg=True)


def leg_ik(
    robot: RobotModel | Kinematics, leg_index: int, foot_body: np.ndarray, check_limits: bool = True
) -> np.ndarray:
    """(3,) rad (hip yaw, hip pitch, knee) placing leg `leg_index`'s foot centre at `foot_body`
    (3,) m in the body frame. Knee-down branch (knee angle > 0). ValueError if unreachable, or
    (with `check_limits`) if a joint would leave its URDF limits."""
    return get_kinematics(robot).leg_ik_batch([leg_index], foot_body, check_limits)[0]


def stance_ik(robot: RobotModel | Kinematics, feet_body: np.ndarray, check_limits: bool = True) -> np.ndarray:
    """(12,) rad joints placing the four foot centres at feet_body (4, 3) m, body frame."""
    return get_kinematics(robot).leg_ik_batch(np.arange(N_LEGS), feet_body, check_limits).reshape(12)


def body_frame_feet(robot: RobotModel | Kinematics, omega: np.ndarray, feet_world: np.ndarray) -> np.ndarray:
    """World points (n, 3) -> body frame of the base pose in Ω (joints unused): R^T (p - base)."""
    omega = np.asarray(omega, dtype=float)
    R = rpy_matrix(*omega[3:6].tolist())
    return (np.asarray(feet_world, dtype=float) - omega[:3]) @ R


body_feet = body_frame_feet


# --------------------------------------------------------------------------------------------
# Support margin ξ(Ω) (appendix)
def _edge_distances(feet_xy: np.ndarray, cg_xy: np.ndarray):
    """Signed distances of the CG to the three edge lines, positive on the triangle's side.

    Returns (sigma, edges [(ex, ey, wx, wy, length, cross)], distances)."""
    a, b, c = np.asarray(feet_xy, dtype=float).reshape(3, 2).tolist()
    cx, cy = np.asarray(cg_xy, dtype=float).reshape(2).tolist()
    return _edges(a, b, c, cx, cy)


def _edges(a: Sequence[float], b: Sequence[float], c: Sequence[float], cx: float, cy: float):
    """`_edge_distances` for the vertices a, b, c ((x, y, ...) sequences) and the CG (cx, cy) as
    Python floats: for three edges plain floats are several times cheaper than numpy calls."""
    ax, ay, bx, by, qx, qy = a[0], a[1], b[0], b[1], c[0], c[1]
    # Orientation of the vertex order: +1 counter-clockwise. A degenerate (collinear) triangle
    # takes +1; its edges then point both ways along one line, so the minimum is -|distance|.
    area2 = (bx - ax) * (qy - ay) - (by - ay) * (qx - ax)
    sigma = -1.0 if area2 < 0.0 else 1.0
    edges, dist = [], []
    for px, py, nx, ny in ((ax, ay, bx, by), (bx, by, qx, qy), (qx, qy, ax, ay)):  # edge k: vertex k to k+1
        ex, ey, wx, wy = nx - px, ny - py, cx - px, cy - py
        length = math.hypot(ex, ey)
        if length < 1e-12:
            raise ValueError(f"support triangle has coincident feet: {[[ax, ay], [bx, by], [qx, qy]]}")
        cross = ex * wy - ey * wx
        edges.append((ex, ey, wx, wy, length, cross))
        dist.append(sigma * cross / length)
    return sigma, edges, dist


def support_margin(feet_xy: np.ndarray, cg_xy: np.ndarray) -> float:
    """ξ (m): minimum signed distance from the CG's xy projection to the three edge lines of the
    support triangle, > 0 inside, < 0 outside (appendix). Either vertex order."""
    return min(_edge_distances(feet_xy, cg_xy)[2])


def support_margin_grad(feet_xy: np.ndarray, cg_xy: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """ξ and its analytic gradient w.r.t. the three feet (3, 2) and the CG (2,): the gradient of
    the active (minimum) edge's distance; ξ is only piecewise smooth where two edges tie."""
    xi, dfeet, dcg = _margin_grad(*_edge_distances(feet_xy, cg_xy))
    return xi, dfeet.reshape(3, 2), dcg


def support_margin_grad_of_points(
    a: Sequence[float], b: Sequence[float], c: Sequence[float], cx: float, cy: float
) -> tuple[float, np.ndarray, np.ndarray]:
    """`support_margin_grad` for the three feet a, b, c given as (x, y[, z]) floats and the CG's
    (cx, cy), with the feet gradient flat (6,) (the controller's form: no array round trip)."""
    return _margin_grad(*_edges(a, b, c, cx, cy))


def _margin_grad(sigma: float, edges: list, dist: list) -> tuple[float, np.ndarray, np.ndarray]:
    """(ξ, ∂ξ/∂feet (6,) as (x, y) per foot, ∂ξ/∂cg (2,)) from `_edges`."""
    # The first minimum, compared as min(range(3), key=dist.__getitem__) does.
    k = 1 if dist[1] < dist[0] else 0
    if dist[2] < dist[k]:
        k = 2
    ex, ey, wx, wy, length, cross = edges[k]
    # d = σ (e x w) / |e| with e = b - a, w = c - a: ∂d/∂c is the inward unit normal n,
    # ∂d/∂b = ∂d/∂e, ∂d/∂a = -∂d/∂e - n.
    nx, ny = -sigma * ey / length, sigma * ex / length
    l3 = length**3
    dex = sigma * (wy / length - cross * ex / l3)
    dey = sigma * (-wx / length - cross * ey / l3)
    dfeet = [0.0] * 6
    j = 2 * ((k + 1) % 3)
    dfeet[j], dfeet[j + 1] = dex, dey
    dfeet[2 * k], dfeet[2 * k + 1] = -dex - nx, -dey - ny
    return dist[k], np.array(dfeet), np.array([nx, ny])


def support_margin_of_state(
    robot: RobotModel | Kinematics, omega: np.ndarray, support: Sequence[int]
) -> tuple[float, np.ndarray]:
    """ξ(Ω) for the support feet `support` (3 indices) and ∂ξ/∂Ω (18,), chained through the
    foot and CG Jacobians (the CG potential U^c needs this gradient over Ω)."""
    feet, jac, cg, jcg = get_kinematics(robot).fk_and_jacobians(omega, with_cg=True)
    s = np.asarray(support, dtype=int)
    xi, dfeet, dcg = support_margin_grad(feet[s, :2], cg[:2])
    grad = dfeet.reshape(6) @ jac[s, :2].reshape(6, N_STATE) + dcg @ jcg[:2]
    return xi, grad


# --------------------------------------------------------------------------------------------
# Nullspace projection (eq. 4-5)
def support_jacobian(jac: np.ndarray, support: Sequence[int]) -> np.ndarray:
    """Φ (18, 3k): columns are ∇_Ω of the components of the k held feet (section III: k = 3,
    u^{s1}, u^{s2}, u^{s3}; the controller also holds all four during its centering phase)."""
    return np.asarray(jac)[list(support)].reshape(-1, N_STATE).T


def _solve_normal(phi: np.ndarray, rhs: np.ndarray) -> np.ndarray | None:
    """(ΦᵀΦ)⁻¹ rhs by one LAPACK Cholesky solve (dposv), or None if ΦᵀΦ is not positive definite.

    The raw LAPACK wrapper costs ~1 µs against ~4.5 µs for np.linalg.solve on a 9x9 system and
    much more for scipy.linalg.cho_factor/cho_solve; the per-call overhead dominates here.
    `rhs` is overwritten (callers pass a temporary)."""
    normal = phi.T @ phi
    # ΦᵀΦ is exactly symmetric, so its transpose (a Fortran-ordered view, which the wrapper can
    # use in place) holds the same matrix; overwriting both operands spares the wrapper's copies.
    _, x, info = _dposv(normal.T, rhs, overwrite_a=True, overwrite_b=True)
    return x if info == 0 else None


def project_nullspace(phi: np.ndarray, g: np.ndarray) -> np.ndarray:
    """g* = (I - Φ (ΦᵀΦ)⁻¹ Φᵀ) g (eq. 5): the closest direction to g (18,) that keeps the support
    feet still to first order, Φᵀ g* = 0. Solves the 9x9 normal equations (no inverse); for a
    rank-deficient Φ (two support legs singular at once) falls back to least squares, which
    gives the same orthogonal projection onto the nullspace of Φᵀ."""
    y = _solve_normal(phi, phi.T @ g)
    if y is None:
        y = np.linalg.lstsq(phi, g, rcond=None)[0]
    return g - phi @ y


def nullspace_projector(phi: np.ndarray) -> np.ndarray:
    """P (18, 18) = I - Φ (ΦᵀΦ)⁻¹ Φᵀ, to reuse one Φ for several directions (g* = P g)."""
    X = _solve_normal(phi, np.array(phi.T, order="F"))  # a copy: the solve overwrites it
    if X is None:
        X = np.linalg.pinv(phi)
    return np.eye(N_STATE) - phi @ X


# --------------------------------------------------------------------------------------------
def bench_kinematics(n: int = 2000, robot: RobotModel | None = None, seed: int = 0) -> dict[str, float]:
    """Median wall time (µs per call) of the hot-path functions at a random in-limit state."""
    robot = load_robot() if robot is None else robot
    kin = get_kinematics(robot)
    rng = np.random.default_rng(seed)
    omega = np.concatenate(
        [rng.uniform(-0.1, 0.1, 3), rng.uniform(-0.3, 0.3, 3), rng.uniform(robot.lower, robot.upper)]
    )
    _, jac = fk_and_jacobians(robot, omega)
    phi = support_jacobian(jac, (1, 2, 3))
    g = rng.normal(size=N_STATE)
    cases = {
        "fk_and_jacobians": lambda: fk_and_jacobians(robot, omega),
        "fk_cg_and_jacobians": lambda: kin.fk_and_jacobians(omega, with_cg=True),
        "project_nullspace": lambda: project_nullspace(phi, g),
        "support_margin_of_state": lambda: support_margin_of_state(robot, omega, (1, 2, 3)),
    }
    out = {}
    reps = max(1, n // 20)
    for name, fn in cases.items():
        times = timeit.repeat(fn, number=20, repeat=reps)
        out[name] = float(np.median(times) / 20 * 1e6)
    return out
