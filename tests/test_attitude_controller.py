"""Tests of the attitude controller: on the double integrator, then on COMAN."""

from __future__ import annotations

import numpy as np

from sim_helpers import PAPER_PUSH, run

from poise.control.attitude import AttitudeAxis, AttitudeParams
from poise.models import double_integrator_model


def test_returns_a_double_integrator_to_zero_without_overshoot() -> None:
    """From 2 rad/s (a push's angular velocity) the angle rises as a free body's would, returns, never crosses 0."""
    ts = 0.005
    plant = double_integrator_model(ts)
    axis = AttitudeAxis(AttitudeParams(), ts)
    x, angles = np.array([0.0, 2.0]), []
    for _ in range(2000):
        a = axis.acceleration(x[0], x[1], 0.0)
        x = plant.a @ x + plant.b * a
        angles.append(x[0])
    angles = np.array(angles)
    # The free-body reference from (0, 2 rad/s) peaks at 2·τ_r/e (critically damped, τ_r = 0.3 s):
    # the trunk carries on turning and is brought back; the seed's first-order reference stopped it near 2°.
    peak = 2.0 * AttitudeParams().return_time_s / np.e
    assert abs(angles.max() - peak) < 0.2 * peak
    assert angles.min() > -1e-3 * angles.max()  # no overshoot through upright
    assert abs(angles[-1]) < 1e-3


def test_stays_up_under_the_paper_push_at_the_neck() -> None:
    """180 N half sine at the neck: the trunk turns forward, then comes back upright."""
    outcome = run("attitude", duration_s=5.0, push={**PAPER_PUSH, "at_s": 1.5})
    log = outcome.result.log
    assert not outcome.result.fell
    assert outcome.metrics["torso_pitch_max_deg"] > 2.0
    assert abs(np.degrees(log["torso_pitch_true_rad"][-1] - log["torso_pitch_true_rad"][0])) < 1.0
