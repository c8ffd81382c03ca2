"""Tests of poise.sim.falls: the shared fall classifier."""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from poise.sim.falls import FallClassifier, FallLimits
from poise.sim.truth import TruthProbe
from sim_helpers import coman_model, needs_g1, run


def test_hard_push_is_a_fall_with_a_reason() -> None:
    """A 300 N, 0.2 s push at the neck knocks the open loop over; the run ends early with the reason."""
    result = run(duration_s=5.0, push={"peak_n": 300.0, "duration_s": 0.2, "at_s": 0.5}).result
    assert result.fell
    assert result.fall_reason
    assert result.fall_time_s < 5.0 and result.log["time_s"][-1] == result.fall_time_s


def test_backward_push_falls_backward() -> None:
    """Pushed backward (180°) hard, COMAN falls backward: its CoM ends behind the heels."""
    result = run(duration_s=5.0, push={"peak_n": 300.0, "duration_s": 0.2, "at_s": 0.5, "direction_deg": 180.0}).result
    assert result.fell
    assert result.log["com_true_m"][-1, 0] < -0.07


def test_quiet_stance_is_not_a_fall() -> None:
    """Standing unpushed is never classified as a fall."""
    assert not run(duration_s=2.0).result.fell


def test_a_run_ending_mid_fall_goes_on_until_the_robot_falls() -> None:
    """The paper's push at 0.5 s, the run 1 s long: at 1 s the standing posture is tipping over its toes (soles
    tipped); the run goes on, and it falls at 1.56 s. Cut at its duration, it would read "stayed up"."""
    result = run(duration_s=1.0, push={"peak_n": 180.0, "duration_s": 0.1, "at_s": 0.5}).result
    assert result.fell and "torso tilted" in result.fall_reason
    assert 1.2 < result.fall_time_s < 1.0 + FallLimits().rest_wait_s


def test_a_run_at_rest_ends_at_its_duration() -> None:
    """Feet flat at the end (unpushed, or a push long recovered from): not one period more."""
    result = run(duration_s=2.0, push={"peak_n": 60.0, "duration_s": 0.1, "at_s": 0.5}).result
    assert not result.fell and len(result.log["time_s"]) == 400


def test_rest_is_flat_soles_on_the_floor_and_the_capture_point_over_them() -> None:
    """unrest: None standing; a sole off the floor or turned 2° from standing is named, a turn about the vertical
    alone is still flat; standing flat but moving 1 m/s forward (the capture point ξ = c + ċ/ω 21 cm ahead, past
    the toes) is not at rest, 0.05 m/s is."""
    robot = coman_model()
    data = robot.standing_data()
    probe = TruthProbe(robot)
    classifier = FallClassifier(robot, probe, data)
    soles = [(0, f.sole_geom) for f in robot.feet]
    still = probe.read(data, contact=(np.zeros(2), 0.0))
    assert classifier.unrest(data, still, soles) is None
    assert classifier.unrest(data, still, soles[1:]) == "left sole off the floor"
    for axis, expected in (("x", "tipped 2.0 deg"), ("y", "tipped 2.0 deg"), ("z", None)):
        turned = robot.standing_data()
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, np.eye(3)["xyz".index(axis)], np.radians(2.0))
        mujoco.mju_mulQuat(turned.qpos[3:7], turn, data.qpos[3:7].copy())
        mujoco.mj_kinematics(robot.model, turned)
        reason = classifier.unrest(turned, still, soles)
        assert (reason is None) if expected is None else (expected in reason), (axis, reason)
    for speed_m_s, at_rest in ((1.0, False), (0.05, True)):
        moving = replace(still, com_velocity_m_s=np.array([speed_m_s, 0.0, 0.0]))
        reason = classifier.unrest(data, moving, soles)
        assert (reason is None) == at_rest and (at_rest or "capture point" in reason), (speed_m_s, reason)


@needs_g1
def test_a_knife_edge_is_not_standing() -> None:
    """The Unitree G1, 360 N for 0.1 s to the left at the pelvis: the standing posture comes to rest on its left
    sole's outer edge, tipped 12°, past a 4 s run's end, and falls 4.7 s after the push."""
    result = run(robot="g1", duration_s=4.0,
                 push={"peak_n": 360.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 90.0}).result
    assert result.fell and result.fall_time_s > 5.0 and "torso tilted" in result.fall_reason
    soles = result.log["foot_loads_n"][np.searchsorted(result.log["time_s"], 3.9)]
    assert soles.min() < 1.0  # at the run's nominal end, one foot bears nothing
