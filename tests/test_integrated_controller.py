"""Tests of the integrated controllers (the paper's I and NI) on COMAN."""

from __future__ import annotations

import numpy as np

from sim_helpers import PAPER_PUSH, run

NECK_PUSH = {**PAPER_PUSH, "at_s": 1.5}


def test_both_stay_up_under_the_paper_push() -> None:
    """I and NI survive 180 N for 0.1 s at the neck, which topples the open loop."""
    assert run("open-loop", duration_s=5.0, push=NECK_PUSH).result.fell
    for name in ("integrated", "integrated-ni"):
        assert not run(name, duration_s=5.0, push=NECK_PUSH).result.fell, name


def test_compensation_lets_the_trunk_turn_more() -> None:
    """The paper's ordering, measured: NI's CoM controller fights the trunk's rotation, so NI pitches less than I."""
    ni = run("integrated-ni", duration_s=5.0, push=NECK_PUSH).metrics
    integrated = run("integrated", duration_s=5.0, push=NECK_PUSH).metrics
    assert ni["torso_pitch_max_deg"] < integrated["torso_pitch_max_deg"]


def test_returns_to_the_initial_posture() -> None:
    """After the push the CoM returns to within 5 mm of where it stood, the trunk upright."""
    outcome = run("integrated", duration_s=5.0, push=NECK_PUSH)
    assert abs(outcome.metrics["com_final_offset_m"]) < 0.005
    log = outcome.result.log
    assert abs(np.degrees(log["torso_pitch_true_rad"][-1])) < 1.0


def test_sideways_push_uses_roll_and_y() -> None:
    """A push to the left at the neck: the trunk rolls, the CoM moves along y, and it stays up."""
    outcome = run("integrated", duration_s=5.0, push={**NECK_PUSH, "peak_n": 120.0, "direction_deg": 90.0})
    assert not outcome.result.fell
    assert outcome.metrics["torso_roll_max_deg"] > 0.3
    assert outcome.metrics["torso_roll_max_deg"] > 3 * outcome.metrics["torso_pitch_max_deg"]  # mostly a roll
    com = outcome.result.log["com_true_m"]
    deviation = np.abs(com[:, :2] - com[0, :2]).max(axis=0)
    assert deviation[1] > 0.01 and deviation[1] > 5 * deviation[0]  # the CoM moved along y, not x


def test_sensor_faults_do_not_reach_the_actuators() -> None:
    """NaNs from the IMU, then a 0.5 rad encoder spike: the reference is held, the faults logged, the robot stands."""
    for fault in ({"reading": "imu_gyro_rad_s", "kind": "nan", "at_s": 1.0, "duration_s": 0.05},
                  {"reading": "joint_positions_rad", "kind": "spike", "magnitude": 0.5, "at_s": 1.0, "duration_s": 0.02}):
        outcome = run("integrated", duration_s=2.5, sensor_fault=fault)
        log = outcome.result.log
        assert not outcome.result.fell
        faulty = log["sensor_fault"] > 0
        assert 3 <= faulty.sum() <= 11 and outcome.result.fault_samples == faulty.sum()
        assert np.isfinite(log["joint_targets_rad"]).all()
        # The held reference: the pelvis reference does not move while the readings are bad.
        held = log["pelvis_ref_m"][faulty]
        assert np.ptp(held, axis=0).max() < 1e-12
        assert np.abs(log["com_true_m"][-1, :2] - log["com_true_m"][0, :2]).max() < 0.005


def test_robust_strength_reaches_every_epsac_loop() -> None:
    """robust_strength 0 runs the nominal G in all four loops and 1 the rule in all four; by default
    the ZMP loops run the nominal G and the attitude loops the rule (their documented defaults)."""
    from poise.control.registry import make_controller
    from poise.robot.registry import load_robot
    from poise.robot.info import robot_info
    from poise.robot.model import RobotModel
    from poise.robot.estimator import Estimator
    from poise.robot.sensors import SensorReader

    robot = RobotModel(load_robot("coman"), load_robot("coman").compile())
    info = robot_info(robot, 0.005)
    state = Estimator(robot, 0.005).reset(SensorReader(robot).read(robot.standing_data()))
    for strength, nominal in ((0.0, [True] * 4), (1.0, [False] * 4), (None, [True, True, False, False])):
        controller = make_controller("integrated", strength)
        controller.reset(state, info)
        loops = [axis.mpc for axis in controller.zmp.axes + controller.attitude.axes]
        assert [bool(np.allclose(mpc.G_used, mpc.G)) for mpc in loops] == nominal
