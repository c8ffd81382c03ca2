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


def _polygon_box_from_com(polygon: np.ndarray, com: np.ndarray) -> np.ndarray:
    """[x_min, x_max, y_min, y_max] of a support polygon, seen from the CoM (m)."""
    rel = polygon[:, :2] - com[:2]
    return np.array([rel[:, 0].min(), rel[:, 0].max(), rel[:, 1].min(), rel[:, 1].max()])


def test_feet_that_moved_are_where_the_estimate_puts_them() -> None:
    """A push that slides and turns the stance foot (450 N for 0.1 s forward-left at the pelvis: 8 cm, 12°) while
    the other is in the air: for 0.1 s after the other lands, the support polygon seen from the estimated CoM is
    the true one seen from the true CoM, within 3 mm (with the feet anchored where they stood at reset it was 41 mm
    off). Later the feet turn together on the floor (25° while both bear load), which no anchor sees."""
    from poise.config import build_scenario
    from poise.pipeline import BalancePipeline
    from poise.geometry import convex_hull
    from poise.sim.simulator import Simulator

    scenario = build_scenario({"robot": "coman", "controller": "open-loop", "duration_s": 2.5,
                               "push": {"peak_n": 450.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis",
                                        "direction_deg": 45.0}}, "test")
    sim = Simulator(scenario)
    pipeline = BalancePipeline(sim.robot, "open-loop")
    feet = sim.sim_robot.feet
    readings = sim.reset()
    worst, lifted, landed_s = 0.0, False, None
    while not sim.done:
        targets = pipeline.step(readings)
        state, data = targets.report.state, sim.data  # the estimate of this instant, and its truth
        lifted |= not bool((state.foot_loads_n > 10.0).all())
        if landed_s is None and lifted and (state.foot_loads_n > 30.0).all():
            landed_s = state.time_s
        if landed_s is not None and state.time_s <= landed_s + 0.1 and (state.foot_loads_n > 30.0).all():
            corners = np.concatenate([data.site_xpos[f.sole_site][:2] + f.sole_corners[:, :2]
                                      @ data.site_xmat[f.sole_site].reshape(3, 3)[:2, :2].T for f in feet])
            error = _polygon_box_from_com(state.support_polygon_m, state.com_m) - _polygon_box_from_com(
                convex_hull(corners), data.subtree_com[sim.sim_robot.pelvis])
            worst = max(worst, float(np.abs(error).max()))
        readings = sim.step(targets)
    assert landed_s is not None, "the push must lift a foot that lands again, or the test tests nothing"
    assert worst < 3e-3


def test_the_rest_com_stays_over_the_middle_of_feet_that_moved() -> None:
    """200 N for 0.1 s sideways at the pelvis lifts a foot, which lands displaced: integrated-ni then stands with
    the feet loaded evenly (within 5 N), because the frame, and with it the CoM it returns to, moves midway between
    the feet. Re-anchored in a frame fixed at reset, it held the CoM where it stood then, off the middle of the
    feet: 163 and 139 N."""
    outcome = run("integrated-ni", duration_s=3.0, push={"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0,
                                                         "body": "pelvis", "direction_deg": 90.0})
    loads = outcome.result.log["foot_loads_n"]
    assert not outcome.result.fell
    assert loads.min() < 10.0, "a foot must lift, or the test tests nothing"
    assert abs(loads[-1, 0] - loads[-1, 1]) < 5.0
