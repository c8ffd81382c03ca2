"""Tests of poise.robot.estimator against simulator ground truth."""

from __future__ import annotations

import numpy as np
import pytest

from sim_helpers import run

from poise.robot.registry import load_robot
from poise.robot.estimator import Estimator
from poise.robot.model import RobotModel
from poise.robot.sensors import SensorReader

import mujoco


def errors(outcome, exclude=(1.0, 1.15)):  # type: ignore[no-untyped-def]
    """Largest estimate−truth differences outside the first 50 ms and the impact interval."""
    log = outcome.result.log
    t = log["time_s"]
    keep = (t > 0.05) & ((t < exclude[0]) | (t > exclude[1]))
    com = np.abs(log["com_est_m"] - log["com_true_m"])[keep].max()
    zmp = np.nanmax(np.abs(log["zmp_est_m"] - log["zmp_true_m"])[keep])
    vel = np.abs(log["com_velocity_est_m_s"] - log["com_velocity_true_m_s"])[keep].max()
    pitch = np.abs(log["torso_pitch_est_rad"] - log["torso_pitch_true_rad"])[keep].max()
    return com, zmp, vel, pitch


def test_quiet_stance() -> None:
    """Standing still: CoM within 3 mm and ZMP within 5 mm of the truth."""
    com, zmp, vel, pitch = errors(run(duration_s=2.0))
    assert com < 3e-3 and zmp < 5e-3
    assert vel < 0.01 and pitch < np.radians(0.1)


@pytest.mark.parametrize("push", [
    {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0},
    {"peak_n": 80.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis"},
    {"peak_n": 50.0, "duration_s": 0.1, "at_s": 1.0, "direction_deg": 90.0},
])
def test_through_a_moderate_push(push: dict) -> None:
    """Through a push that keeps the feet flat: CoM within 3 mm, ZMP within 5 mm (outside the impact)."""
    outcome = run(duration_s=3.0, push=push)
    assert not outcome.result.fell
    com, zmp, vel, pitch = errors(outcome)
    assert com < 3e-3 and zmp < 5e-3
    assert vel < 0.02 and pitch < np.radians(0.2)


def test_estimator_sees_the_push() -> None:
    """The estimated CoM really moves with a push (a frozen estimator would pass the error tests)."""
    log = run(duration_s=3.0, push={"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0}).result.log
    assert np.ptp(log["com_est_m"][:, 0]) > 0.01


def test_nan_reading_is_flagged_and_holds_the_last_state() -> None:
    """A NaN from the IMU is reported as a fault; the state is the last good one."""
    model = mujoco.MjModel.from_xml_path(str(load_robot("coman").model_file))
    robot = RobotModel(load_robot("coman"), model)
    data = robot.standing_data()
    reader = SensorReader(robot)
    estimator = Estimator(robot, 0.005)
    good = estimator.reset(reader.read(data))
    readings = reader.read(data)
    readings.imu_gyro_rad_s[1] = np.nan
    faulty = estimator.update(readings)
    assert faulty.fault == "imu_gyro_rad_s"
    np.testing.assert_array_equal(faulty.com_m, good.com_m)
    jumped = reader.read(data)
    jumped.joint_positions_rad[3] += 0.5
    assert "jumped" in estimator.update(jumped).fault
    assert estimator.update(reader.read(data)).fault is None  # recovers with good readings
