"""Tests of poise.robot.ik, checked by MuJoCo's forward kinematics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from poise.robot.ik import LegIK
from poise.robot.registry import load_robot
from poise.robot.model import RobotModel
from poise.rotations import rotation_from_pitch_roll, torso_angles
from poise.types import BodyReference


@pytest.fixture(scope="module")
def robot() -> RobotModel:
    """COMAN's controller model."""
    return RobotModel(load_robot("coman"), mujoco.MjModel.from_xml_path(str(load_robot("coman").model_file)))


def forward(robot: RobotModel, ik: LegIK, reference: BodyReference, joints: np.ndarray) -> mujoco.MjData:
    """An independent forward-kinematics pass of the IK's answer."""
    data = mujoco.MjData(robot.model)
    data.qpos[:] = robot.stand_qpos
    q0 = robot.root_qpos
    data.qpos[q0 : q0 + 3] = reference.pelvis_position_m
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, ik.pelvis_rotation(reference).ravel())
    data.qpos[q0 + 3 : q0 + 7] = quat
    data.qpos[robot.joint_qpos] = joints
    mujoco.mj_kinematics(robot.model, data)
    return data


@pytest.mark.parametrize(("offset", "pitch", "roll"), [
    ((0.03, 0.0, 0.0), 0.0, 0.0),
    ((-0.03, 0.02, -0.02), 0.2, 0.05),
    ((0.0, -0.04, -0.04), -0.15, -0.08),
    ((0.05, 0.0, -0.06), 0.3, 0.0),
])
def test_reachable_references(robot: RobotModel, offset: tuple, pitch: float, roll: float) -> None:
    """Feet stay within 0.5 mm and 0.1°, the pelvis and torso are where asked."""
    ik = LegIK(robot)
    standing = robot.standing_data()
    reference = BodyReference(standing.xpos[robot.pelvis] + np.array(offset), pitch, roll)
    result = ik.solve(reference)
    assert result.reachable
    data = forward(robot, ik, reference, result.joint_positions_rad)
    for foot in robot.feet:
        assert np.linalg.norm(data.site_xpos[foot.sole_site] - standing.site_xpos[foot.sole_site]) < 5e-4
        rotation = data.site_xmat[foot.sole_site].reshape(3, 3)
        angle = np.arccos(np.clip((np.trace(rotation.T @ standing.site_xmat[foot.sole_site].reshape(3, 3)) - 1) / 2, -1, 1))
        assert np.degrees(angle) < 0.1
    assert torso_angles(data.xmat[robot.torso].reshape(3, 3)) == pytest.approx((pitch, roll), abs=1e-9)
    lo, hi = robot.joint_range[:, 0], robot.joint_range[:, 1]
    assert np.all(result.joint_positions_rad >= lo - 1e-12) and np.all(result.joint_positions_rad <= hi + 1e-12)


def test_unreachable_reference_is_a_flagged_best_effort(robot: RobotModel) -> None:
    """A pelvis 10 cm higher than straight legs allow: not reachable, finite, within limits, then recovers."""
    ik = LegIK(robot)
    standing = robot.standing_data()
    pelvis = standing.xpos[robot.pelvis]
    result = ik.solve(BodyReference(pelvis + np.array([0.0, 0.0, 0.10])))
    assert not result.reachable
    assert 0.0 < result.position_error_m < 0.1  # best effort: the legs stretched towards it
    lo, hi = robot.joint_range[:, 0], robot.joint_range[:, 1]
    assert np.all(result.joint_positions_rad >= lo - 1e-12) and np.all(result.joint_positions_rad <= hi + 1e-12)
    again = ik.solve(BodyReference(pelvis.copy()))  # a reachable reference afterwards converges again
    assert again.reachable
    np.testing.assert_allclose(again.joint_positions_rad, robot.stand_ctrl, atol=1e-6)


def test_tilt_rotation_matches_the_angle_definitions() -> None:
    """rotation_from_pitch_roll is a rotation whose (pitch, roll) are the inputs."""
    rotation = rotation_from_pitch_roll(0.3, -0.2)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert np.linalg.det(rotation) == pytest.approx(1.0)
    assert torso_angles(rotation) == pytest.approx((0.3, -0.2))


def test_an_unreachable_reference_moves_the_legs_that_keep_the_soles_still_at_the_pose_returned(
        robot: RobotModel) -> None:
    """Pelvis 5 cm above a crouch it was solved from, torso pitched 0.3 rad: out of reach, the warm start
    comes closer than the standing posture and is returned; its joint rates are the ones that keep the
    soles still at *that* pose (before the fix they were solved with the cold attempt's Jacobians, and the
    soles moved at 4.4 cm/s)."""
    ik = LegIK(robot)
    standing = robot.standing_data()
    pelvis = standing.xpos[robot.pelvis].copy()
    ik.solve(BodyReference(pelvis + np.array([0.0, 0.0, -0.05]), 0.3, 0.0))
    solution = ik.solve(BodyReference(pelvis + np.array([0.0, 0.0, 0.05]), 0.3, 0.0,
                                      pelvis_velocity_m_s=np.array([0.2, 0.0, 0.0])))
    assert not solution.reachable
    data = mujoco.MjData(robot.model)
    data.qpos[:] = solution.qpos
    mujoco.mj_forward(robot.model, data)
    jac_p, jac_r = np.zeros((3, robot.model.nv)), np.zeros((3, robot.model.nv))
    for foot in robot.feet:
        mujoco.mj_jacSite(robot.model, data, jac_p, jac_r, foot.sole_site)
        assert np.abs(jac_p @ solution.qvel).max() < 1e-4  # m/s (the damped solve near a stretched knee: 4e-6)
        assert np.abs(jac_r @ solution.qvel).max() < 1e-4  # rad/s
