"""Tests of poise.control.stand_cost on synthetic rollouts: zero standing still, each term where it should grow."""

from __future__ import annotations

import math

import numpy as np
import pytest

import poise
from poise.control.stand_cost import StandCost
from poise.types import Trajectories

STEPS = 10


@pytest.fixture(scope="module")
def info() -> poise.RobotInfo:
    sim = poise.Simulator(poise.Scenario(duration_s=0.1))
    return sim.info


def still(info: poise.RobotInfo, candidates: int = 2) -> tuple[Trajectories, np.ndarray]:
    """Rollouts of the robot standing still at its standing posture, and their (standing) knots."""
    shape = (candidates, STEPS)
    up = np.array([math.sin(info.standing_torso_pitch_rad), -math.sin(info.standing_torso_roll_rad), 1.0])
    sole = np.array([[0.0, 0.0726, 0.0], [0.0, -0.0726, 0.0]])
    joints = info.standing_joint_positions_rad
    trajectories = Trajectories(
        step_s=0.005, com_m=np.zeros((*shape, 3)), com_velocity_m_s=np.zeros((*shape, 3)),
        torso_z_axis=np.broadcast_to(up / np.linalg.norm(up), (*shape, 3)).copy(),
        pelvis_position_m=np.broadcast_to(info.standing_pelvis_m, (*shape, 3)).copy(),
        sole_positions_m=np.broadcast_to(sole, (*shape, 2, 3)).copy(), sole_lift_m=np.zeros((*shape, 2)),
        joint_positions_rad=np.broadcast_to(joints, (*shape, joints.size)).copy(),
        joint_velocities_rad_s=np.zeros((*shape, joints.size)))
    return trajectories, np.broadcast_to(joints, (candidates, 4, joints.size)).copy()


def start(info: poise.RobotInfo) -> poise.RobotState:
    """An estimate with the soles where :func:`still` holds them."""
    zero3 = np.zeros(3)
    return poise.RobotState(0.0, zero3, zero3, np.zeros(2), info.support_polygon_m, 0.0, 0.0, 0.0, 0.0, zero3,
                            np.array([1.0, 0, 0, 0]), np.zeros(2), np.array([[0.0, 0.0726, 0.0], [0.0, -0.0726, 0.0]]),
                            info.standing_joint_positions_rad, np.zeros_like(info.standing_joint_positions_rad))


def test_standing_still_costs_nothing(info: poise.RobotInfo) -> None:
    trajectories, knots = still(info)
    terms = StandCost(info, np.zeros(2)).terms(trajectories, knots, start(info))
    assert all(np.allclose(value, 0.0, atol=1e-12) for value in terms.values()), terms


def test_each_term_grows_with_its_residual(info: poise.RobotInfo) -> None:
    """Candidate 1 is candidate 0 with one residual: its own term is the only one that grows, by (r/s)²."""
    cost = StandCost(info, np.zeros(2))
    for change, term, expected in (
        (lambda t: t.com_velocity_m_s[1, :, 0].__setitem__(slice(None), 0.02 * cost.omega), "capture_point", 1.0),
        (lambda t: t.pelvis_position_m[1, :, 2].__isub__(0.02), "pelvis_drop", 1.0),
        (lambda t: t.sole_positions_m[1, :, 0, 0].__iadd__(0.005), "feet_motion", 0.5),  # one foot of two
        (lambda t: t.sole_lift_m[1, :, :].__iadd__(0.005), "feet_motion", 1.0),
        (lambda t: t.joint_velocities_rad_s[1].__iadd__(2.0), "joint_speed", 1.0),
    ):
        trajectories, knots = still(info)
        change(trajectories)
        terms = cost.terms(trajectories, knots, start(info))
        assert terms[term][1] == pytest.approx(expected), term
        assert all(abs(value[1]) < 1e-9 for name, value in terms.items() if name != term), (term, terms)


def test_a_capture_point_off_the_feet_costs_far_more_than_on_them(info: poise.RobotInfo) -> None:
    """Two capture points 1 cm either side of a target at the toe: the one past it pays the outside term, 16 times
    the capture-point term both pay."""
    toe = info.support_polygon_m[:, 0].max()
    cost = StandCost(info, np.array([toe, 0.0]))
    trajectories, knots = still(info)
    trajectories.com_m[0, :, 0] = toe - 0.01  # on the foot
    trajectories.com_m[1, :, 0] = toe + 0.01  # 1 cm past the toe
    terms = cost.terms(trajectories, knots, start(info))
    np.testing.assert_allclose(terms["capture_point"], [0.25, 0.25])
    np.testing.assert_allclose(terms["outside_support"], [0.0, 4.0])


def test_tilt_is_measured_from_the_standing_torso(info: poise.RobotInfo) -> None:
    """3° of pitch costs 1."""
    cost = StandCost(info, np.zeros(2))
    trajectories, knots = still(info)
    pitch = info.standing_torso_pitch_rad + math.radians(3.0)
    trajectories.torso_z_axis[1] = [math.sin(pitch), 0.0, math.cos(pitch)]
    assert cost.terms(trajectories, knots, start(info))["tilt"][1] == pytest.approx(1.0, rel=1e-6)
