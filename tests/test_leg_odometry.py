"""Tests of the closed loop's state estimator (`execute.LegOdometry`) and its frame correction.

The odometry puts the body where the planted feet, through the encoders, say it is; a support
foot that slips moves the world under it unseen, so its frame wanders from the world's. The
frame correction moves the whole estimate, body and planted feet as one rigid body, toward
where the absolute readings put it. These tests build that situation by hand: the true robot
stands still while the odometry believes it is somewhere else.
"""

from __future__ import annotations

import numpy as np
import pytest

from quadclimb.highlevel.execute import LegOdometry
from quadclimb.kinematics import get_kinematics, stance_ik
from quadclimb.robot import load_robot, nominal_stance
from quadclimb.scenarios import load_noise_level

SUPPORT = [0, 1, 2]  # the right rear foot moves


@pytest.fixture(scope="module")
def kin():
    return get_kinematics(load_robot())


@pytest.fixture(scope="module")
def standing(kin) -> np.ndarray:
    """Ω of the robot standing in its nominal stance, turned a little."""
    stance = nominal_stance(kin.robot)
    omega = np.zeros(18)
    omega[:3] = [0.01, -0.02, stance.body_height]
    omega[5] = np.radians(5.0)
    omega[6:] = stance_ik(kin.robot, stance.feet_body)
    return omega


def odometry_off_by(kin, truth: np.ndarray, offset: np.ndarray, yaw_deg: float = 0.0, **kwargs) -> LegOdometry:
    """An odometry at `mild` whose frame is `offset` (m) and `yaw_deg` away from the truth's."""
    odometry = LegOdometry(load_noise_level("mild"), np.random.default_rng(7), kin, 0.0, **kwargs)
    believed = truth.copy()
    believed[:3] += offset
    believed[5] += np.radians(yaw_deg)
    odometry.replant(believed[None, :])
    odometry.start_move(SUPPORT)
    return odometry


def test_plain_odometry_keeps_its_frame_whatever_the_readings_say(kin, standing):
    odometry = odometry_off_by(kin, standing, np.array([0.012, -0.006, 0.0]))
    for _ in range(120):
        estimate = odometry(standing)
    odometry.start_move(SUPPORT)
    assert np.linalg.norm(estimate[:2] - standing[:2] - [0.012, -0.006]) < 1e-3
    assert odometry.last_shift is None


def test_the_frame_correction_brings_a_wandered_estimate_back_to_the_world(kin, standing):
    offset = np.array([0.012, -0.006, 0.003])
    odometry = odometry_off_by(kin, standing, offset, yaw_deg=1.5, frame_gain=0.03)
    for _ in range(150):
        estimate = odometry(standing)
    # Within what 30-odd readings of 2 mm / 0.5 deg average to: well under the 12 mm it was off.
    assert np.linalg.norm(estimate[:3] - standing[:3]) < 1.5e-3
    assert abs(estimate[5] - standing[5]) < np.radians(0.3)
    # The feet moved with the body: the planted ones are where the truth has them.
    feet_error = kin.foot_positions(estimate)[SUPPORT] - kin.foot_positions(standing)[SUPPORT]
    assert np.abs(feet_error).max() < 3e-3


def test_a_rigid_correction_leaves_the_posture_the_controller_sees(kin, standing):
    """The planted feet move with the body: the odometry's anchors after a correction are its
    anchors before, moved by the same rigid shift the controller's held support feet get
    (`ClosedLoopRun.run_move`), and they are where the corrected estimate has its feet, so the
    controller's hold on the support feet has nothing to push against."""
    odometry = odometry_off_by(kin, standing, np.array([0.01, 0.0, 0.0]), yaw_deg=1.0, frame_gain=0.05)
    anchors_before = odometry.anchors.copy()
    estimate = odometry(standing)
    shift = odometry.last_shift
    assert shift is not None
    moved = shift(anchors_before)
    assert np.linalg.norm(moved - anchors_before, axis=1).min() > 1e-4  # it did move them
    assert np.allclose(moved, odometry.anchors)
    assert np.allclose(odometry.anchors[SUPPORT], kin.foot_positions(estimate)[SUPPORT], atol=5e-4)


def test_settings_refuse_a_gain_outside_0_1():
    from quadclimb.highlevel.execute import ExecuteSettings

    for gain in (-0.1, 1.5):
        with pytest.raises(ValueError, match="frame_gain"):
            ExecuteSettings(frame_gain=gain)
