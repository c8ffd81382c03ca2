"""Tests of poise.sim.simulator: the closed loop on COMAN, open loop."""

from __future__ import annotations

import numpy as np
import pytest

from sim_helpers import PAPER_PUSH, run

from poise.config import build_scenario
import poise

WEIGHT_N = 31.2 * 9.81


def test_open_loop_stands_quietly_for_ten_seconds() -> None:
    """Unpushed: no fall, CoM drift under 1 mm from 1 s to 10 s, floor force = m·g within 1 %."""
    outcome = run(duration_s=10.0)
    log = outcome.result.log
    assert not outcome.result.fell
    t = log["time_s"]
    com = log["com_true_m"]
    drift = np.linalg.norm(com[-1, :2] - com[np.searchsorted(t, 1.0), :2])
    assert drift < 1e-3
    assert abs(log["contact_force_z_n"][-1] / WEIGHT_N - 1.0) < 0.01
    assert abs(log["foot_loads_n"][-1].sum() / WEIGHT_N - 1.0) < 0.03  # F/T see all but the sole plates


def test_open_loop_under_the_paper_push_tips_forward() -> None:
    """180 N half sine at the neck: the compliant COMAN without balance control pitches and tips over its toes.

    The paper's ODE model pitched 5.2° and stayed up. Here the joints are
    series-elastic and nothing moves the CoM back: the capture point of the
    whole-body velocity (≈ 0.37 m/s) is inside the foot, but a spring ankle
    builds its torque too late and the foot rotates about the toe.
    """
    result = run(duration_s=4.0, push=PAPER_PUSH).result
    log = result.log
    assert result.fell and "tilted" in result.fall_reason
    assert log["com_true_m"][-1, 0] > 0.13  # forward, past the toe
    assert np.degrees(log["torso_pitch_true_rad"]).max() > 5.0


def test_sideways_push_moves_the_robot_left() -> None:
    """direction = 90 pushes the robot to its left (+y)."""
    log = run(duration_s=2.0, push={"peak_n": 50.0, "duration_s": 0.1, "at_s": 1.0, "direction_deg": 90.0}).result.log
    i = np.argmax(np.abs(log["com_true_m"][:, 1]))
    assert log["com_true_m"][i, 1] > 0.003
    assert np.abs(log["com_true_m"][:, 0]).max() < 0.002


def test_runs_are_deterministic() -> None:
    """The same scenario gives the same numbers, bit for bit."""
    scenario = build_scenario({"duration_s": 1.5, "push": {"peak_n": 60.0, "duration_s": 0.1, "at_s": 0.5}}, "t")
    a, b = poise.run(scenario).result, poise.run(scenario).result
    for name in ("com_true_m", "zmp_est_m", "joint_targets_rad", "qpos"):
        np.testing.assert_array_equal(a.log[name], b.log[name])


def test_log_records_the_push_impulse() -> None:
    """Σ|F|·Ts of the logged force equals the half sine's 2·F·T/π (the push acts on every physics step)."""
    outcome = run(duration_s=2.0, push={"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0})
    log = outcome.result.log
    # The log holds the force at each control instant; integrate it at the control period
    # (the rectangle rule on 20 samples of the half sine is within 0.2 % of the integral).
    impulse = np.linalg.norm(log["push_force_n"], axis=1).sum() * 0.005
    assert impulse == pytest.approx(2 * 60.0 * 0.1 / np.pi, rel=0.005)
    pushed = np.flatnonzero(np.linalg.norm(log["push_force_n"], axis=1) > 0.5)
    assert log["time_s"][pushed[0]] == pytest.approx(1.005, abs=1e-6)  # from the onset …
    assert log["time_s"][pushed[-1]] == pytest.approx(1.095, abs=1e-6)  # … for 0.1 s
    assert abs(impulse - 2 * 60.0 * 0.1 / np.pi) < 0.05
