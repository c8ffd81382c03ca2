"""Stiff joints (the paper's simulator): joint motors as constraints that track the IK's references.

Each test would fail on a defect measured while building them: motors that
chatter on the soles, a target applied late in one step of every period (the
measured ZMP then sat at the heel while the CoM moved gently), a torso
reference realigned to a world angle the IK does not realise (the trunk ran
away from standing), a measured-ZMP loop that runs away from standing.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from poise.config import Scenario
from poise.control.base import Stabilizer
from poise.types import BodyReference
import poise
from sim_helpers import PAPER_PUSH, run

G = 9.81


def test_stiff_open_loop_stands_still_on_a_steady_floor_force() -> None:
    outcome = run("open-loop", 2.0, actuation="stiff")
    log = outcome.result.log
    settled = log["time_s"] > 0.2
    weight = outcome.result.info.mass_kg * G
    assert not outcome.result.fell
    assert np.abs(log["contact_force_z_n"][settled] - weight).max() < 0.01 * weight  # no chatter on the soles
    assert np.abs(log["zmp_true_m"][settled]).max() < 0.002


def test_stiff_joints_track_their_references_through_the_paper_push() -> None:
    """The issue's spec: tracking error under 0.1° through the paper's push (the open loop holds its posture)."""
    log = run("open-loop", 1.6, actuation="stiff", push={**PAPER_PUSH, "body": "neck"}).result.log
    # the reference logged at a tick is the one for the period's end: the next tick's encoders
    error = np.abs(log["joint_targets_rad"][:-1] - log["joint_positions_rad"][1:])
    assert math.degrees(error.max()) < 0.1
    assert np.abs(log["joint_torques_nm"]).max() > 10.0  # the motors did carry the push


class PelvisShift(Stabilizer):
    """Moves the pelvis back 2 cm along a half cosine over 0.5 s, from 0.5 s."""

    name = "pelvis-shift"
    amplitude_m, duration_s, start_s = -0.02, 0.5, 0.5

    def _start(self, state, info) -> None:  # type: ignore[no-untyped-def]
        self.time_s, self.origin = 0.0, info.standing_pelvis_m.copy()

    def _step(self, state) -> BodyReference:  # type: ignore[no-untyped-def]
        self.time_s += self.info.ts
        t = min(max(self.time_s - self.start_s, 0.0), self.duration_s)
        w = math.pi / self.duration_s
        moving = 0.0 < t < self.duration_s
        position = self.origin + np.array([self.amplitude_m * (1.0 - math.cos(w * t)) / 2.0, 0.0, 0.0])
        velocity = np.array([self.amplitude_m * w * math.sin(w * t) / 2.0 if moving else 0.0, 0.0, 0.0])
        acceleration = np.array([self.amplitude_m * w * w * math.cos(w * t) / 2.0 if moving else 0.0, 0.0, 0.0])
        return BodyReference(position, pelvis_velocity_m_s=velocity, pelvis_acceleration_m_s2=acceleration)


def test_a_commanded_cart_motion_makes_the_zmp_the_floor_and_the_sensors_agree_on() -> None:
    scenario = Scenario(robot="coman", controller="open-loop", duration_s=1.3, actuation="stiff")
    log = poise.run(scenario, PelvisShift()).log
    moving = (log["time_s"] > 0.55) & (log["time_s"] < 1.0)
    true, estimated = log["zmp_true_m"][moving, 0], log["zmp_est_m"][moving, 0]
    assert np.isfinite(true).all()
    assert np.abs(true - estimated).max() < 0.004  # F/T and floor forces agree: no aliased kink
    assert -0.05 < true.min() and true.max() < 0.03  # a gentle motion keeps the ZMP well inside the foot


@pytest.mark.parametrize("controller", ["zmp", "attitude", "integrated", "integrated-ni"])
def test_stiff_epsac_controllers_stand_still_where_the_open_loop_does(controller: str) -> None:
    outcome = run(controller, 2.5, actuation="stiff")
    assert not outcome.result.fell
    assert outcome.metrics["torso_pitch_max_deg"] < 0.5
    assert outcome.metrics["com_dev_max_m"] < 0.005


def test_stiff_motors_slip_at_their_torque_limit_instead_of_exceeding_it() -> None:
    """Unlimited, the ZMP controller's joints took 5.6× their motors' 55 N·m under the paper's push."""
    outcome = run("zmp", 3.0, actuation="stiff", push={**PAPER_PUSH, "body": "neck"})
    assert outcome.metrics["joint_torque_peak_ratio"] <= 1.0 + 1e-9
    assert outcome.metrics["joint_torque_peak_ratio"] > 0.99  # it did reach the limit: the test exercises slipping
