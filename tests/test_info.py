"""Tests of poise.robot.info: what the controllers know of the robot, κ = ∂c/∂p_pelvis in particular."""

from __future__ import annotations

import mujoco
import numpy as np

from poise.robot.ik import LegIK
from poise.types import BodyReference
from poise.robot.info import robot_info
from poise.robot.model import RobotModel
from sim_helpers import coman_model


def com_after(robot: RobotModel, pelvis_offset: np.ndarray) -> np.ndarray:
    """The whole-body CoM with the pelvis moved by ``pelvis_offset`` (feet and torso held), by IK and kinematics."""
    info = robot_info(robot, 0.005)
    ik = LegIK(robot)
    solution = ik.solve(BodyReference(info.standing_pelvis_m + pelvis_offset, info.standing_torso_pitch_rad,
                                      info.standing_torso_roll_rad))
    data = mujoco.MjData(robot.model)
    data.qpos[:] = solution.qpos
    mujoco.mj_kinematics(robot.model, data)
    mujoco.mj_comPos(robot.model, data)
    return data.subtree_com[robot.pelvis].copy()


def test_a_pelvis_step_over_kappa_moves_the_com_by_that_step() -> None:
    """Asking for a 2 cm CoM step forward and 1 cm to the left: the pelvis moves by the steps over κ, and the
    whole-body CoM lands within 2 % of the step (the legs' share is not quite linear over 2 cm); with the
    pelvis moved one for one it fell 25 % (5 mm) short."""
    robot = coman_model()
    info = robot_info(robot, 0.005)
    start = com_after(robot, np.zeros(3))
    step = np.array([0.02, 0.01])
    landed = com_after(robot, np.r_[step / info.com_per_pelvis, 0.0])
    np.testing.assert_allclose(landed[:2] - start[:2], step, rtol=0.02)
    one_for_one = com_after(robot, np.r_[step, 0.0])
    assert np.abs(one_for_one[:2] - start[:2] - step).max() > 4e-3


def test_kappa_sits_between_the_three_mass_model_and_one() -> None:
    """The legs follow the hips in part: (U_B + L_B)/m < κ < 1 on both axes (0.71 < 0.75 < 1 on COMAN)."""
    info = robot_info(coman_model(), 0.005)
    three_mass = (info.upper_body_mass_kg + info.leg_mass_kg) / info.mass_kg
    assert np.all(info.com_per_pelvis > three_mass) and np.all(info.com_per_pelvis < 1.0)
