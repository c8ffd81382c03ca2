"""Tests of the integrated controllers (the paper's I and NI) on COMAN."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import poise
from poise.control.integrated import Integrated, IntegratedNoCompensation
from poise.models import hip_compensation
from poise.rotations import rotation_from_pitch_roll
from sim_helpers import PAPER_PUSH, run

NECK_PUSH = {**PAPER_PUSH, "at_s": 1.5}


def test_both_stay_up_under_the_paper_push() -> None:
    """I and NI survive 180 N for 0.1 s at the neck, which topples the open loop."""
    assert run("open-loop", duration_s=5.0, push=NECK_PUSH).result.fell
    for name in ("integrated", "integrated-ni"):
        assert not run(name, duration_s=5.0, push=NECK_PUSH).result.fell, name


def test_compensation_moves_the_hip_by_eq_16_with_its_velocity_and_no_acceleration() -> None:
    """I's pelvis reference is NI's plus Δr(R_ref) − Δr(R_measured) (eq. 16), its velocity NI's plus
    −U_B/(U_B + L_B)·ω_ref × R_ref·r_com, its acceleration NI's (not fed forward: see the module)."""
    sim = poise.Simulator(poise.Scenario(duration_s=1.0))
    pipeline = poise.BalancePipeline(sim.robot, "integrated")
    state = pipeline.step(sim.reset()).report.state
    tilted = replace(state, torso_pitch_rad=state.torso_pitch_rad + 0.1, torso_roll_rate_rad_s=0.3)
    info = pipeline.info
    references = {}
    for controller in (IntegratedNoCompensation(), Integrated()):
        controller.reset(state, info)
        references[controller.name] = (controller, controller.step(tilted))
    ni, i = references["integrated-ni"][1], references["integrated"][1]
    assert (i.torso_pitch_rad, i.torso_roll_rad) == (ni.torso_pitch_rad, ni.torso_roll_rad)
    standing_t = rotation_from_pitch_roll(info.standing_torso_pitch_rad, info.standing_torso_roll_rad).T
    reference = rotation_from_pitch_roll(i.torso_pitch_rad, i.torso_roll_rad) @ standing_t
    measured = rotation_from_pitch_roll(tilted.torso_pitch_rad, tilted.torso_roll_rad) @ standing_t
    masses = (info.upper_body_mass_kg, info.leg_mass_kg)
    r_com = info.upper_body_com_from_hip_m
    shift = hip_compensation(reference, r_com, *masses) - hip_compensation(measured, r_com, *masses)
    assert np.linalg.norm(shift) > 0.005  # 0.1 rad of trunk pitch the attitude loop takes back
    np.testing.assert_allclose(i.pelvis_position_m - ni.pelvis_position_m, shift, atol=1e-12)
    omega = np.array([i.torso_roll_rate_rad_s, i.torso_pitch_rate_rad_s, 0.0])
    velocity = -masses[0] / sum(masses) * np.cross(omega, reference @ r_com)
    np.testing.assert_allclose(i.pelvis_velocity_m_s - ni.pelvis_velocity_m_s, velocity, atol=1e-12)
    np.testing.assert_array_equal(i.pelvis_acceleration_m_s2, ni.pelvis_acceleration_m_s2)


def test_a_body_rocking_on_its_feet_as_one_piece_moves_no_hip() -> None:
    """COMAN rocked 3° forward on its toes as one piece (torso and soles tilted alike): the upper body has not
    turned about the hips, so I's compensation moves the hip by only what the attitude loops' next step turns
    the trunk (under 1 mm), where the turn read from the vertical would move it by 6 mm."""
    sim = poise.Simulator(poise.Scenario(duration_s=1.0))
    pipeline = poise.BalancePipeline(sim.robot, "integrated")
    state = pipeline.step(sim.reset()).report.state
    rock = np.radians(3.0)
    rocked = replace(state, torso_pitch_rad=state.torso_pitch_rad + rock,
                     support_tilt_rad=state.support_tilt_rad + np.array([rock, 0.0]))
    info = pipeline.info
    references = {}
    for controller in (IntegratedNoCompensation(), Integrated()):
        controller.reset(state, info)
        references[controller.name] = controller.step(rocked)
    moved = references["integrated"].pelvis_position_m - references["integrated-ni"].pelvis_position_m
    assert np.linalg.norm(moved) < 1e-3
    standing_t = rotation_from_pitch_roll(info.standing_torso_pitch_rad, info.standing_torso_roll_rad).T
    masses, r_com = (info.upper_body_mass_kg, info.leg_mass_kg), info.upper_body_com_from_hip_m
    from_vertical = hip_compensation(rotation_from_pitch_roll(rocked.torso_pitch_rad, rocked.torso_roll_rad)
                                     @ standing_t, r_com, *masses)
    assert np.linalg.norm(from_vertical) > 0.005


def test_returns_to_the_initial_posture() -> None:
    """After the push the CoM returns to within 5 mm of where it stood, the trunk upright 4.5 s after it (0.4°:
    it turned 17° with the push and returns with the first-order reference's time constant of about 1 s)."""
    outcome = run("integrated", duration_s=6.0, push=NECK_PUSH)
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
