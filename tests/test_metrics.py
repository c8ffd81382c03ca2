"""Tests of poise.experiments.metrics on synthetic signals whose answers are known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from poise.experiments.metrics import along, compute_metrics, settling_time


def test_settling_time_of_a_decaying_oscillation() -> None:
    """x = A e^{−t/τ} sin(ωt): it stays in ±5 % of A after the last peak above that band."""
    t = np.arange(0.0, 10.0, 0.001)
    tau, omega, amplitude = 0.5, 2 * np.pi, 0.05
    x = amplitude * np.exp(-t / tau) * np.sin(omega * t)
    band = 0.05 * np.abs(x).max()
    last_out = t[np.flatnonzero(np.abs(x) > band)[-1]]
    assert settling_time(t, x, 0.0) == pytest.approx(last_out, abs=0.002)
    # The envelope reaches the band at τ·ln(A/band) ≈ 1.5 s: the settling time is just before it.
    assert settling_time(t, x, 0.0) < tau * math.log(amplitude / band)


def test_settling_time_floor_of_one_millimetre() -> None:
    """A 0.5 mm wiggle never leaves the 1 mm floor band: settled at once."""
    t = np.arange(0.0, 2.0, 0.005)
    assert settling_time(t, 5e-4 * np.sin(10 * t), 0.0) == 0.0


def synthetic_log(com_x: np.ndarray, pitch: np.ndarray, zmp_margin: np.ndarray) -> dict[str, np.ndarray]:
    """A log with just the channels the metrics read."""
    n = com_x.size
    com = np.zeros((n, 3))
    com[:, 0] = com_x
    return {
        "time_s": np.arange(n) * 0.005,
        "com_true_m": com,
        "torso_pitch_true_rad": pitch,
        "torso_roll_true_rad": np.zeros(n),
        "zmp_margin_est_m": zmp_margin,
        "controller_us": np.full(n, 10.0),
        "estimator_us": np.full(n, 20.0),
        "ik_us": np.full(n, 30.0),
    }


def test_offset_deviation_and_margin() -> None:
    """A CoM that moves 4 cm and settles 1 cm ahead; a ZMP that leaves the polygon by 2 mm."""
    n = 1000
    t = np.arange(n) * 0.005
    com = np.where(t < 1.0, 0.0, 0.01 + 0.03 * np.exp(-(t - 1.0) / 0.2))
    pitch = np.radians(np.where(t < 1.0, 1.0, 1.0 + 3.0 * np.exp(-(t - 1.0))))
    margin = np.full(n, 0.05)
    margin[300] = -0.002
    m = compute_metrics(synthetic_log(com, pitch, margin), direction_deg=0.0, onset_s=0.9, fell=False,
                        infeasible_samples=3, wall_time_s=0.5, control_dt_s=0.005)
    assert m["com_dev_max_m"] == pytest.approx(0.04)
    assert m["com_final_offset_m"] == pytest.approx(0.01, abs=1e-6)
    assert m["torso_pitch_max_deg"] == pytest.approx(3.0)
    assert m["zmp_margin_min_m"] == pytest.approx(-0.002)
    assert m["qp_infeasible_samples"] == 3
    assert m["real_time_factor"] == pytest.approx(10.0)
    assert m["tick_time_median_us"] == pytest.approx(60.0)
    band = max(0.05 * 0.04, 1e-3)  # the CoM decays by 0.03·e^{−τ/0.2} into ±2 mm of its final value
    assert m["com_settling_time_s"] == pytest.approx(0.1 + 0.2 * math.log(0.03 / band), abs=0.006)


def test_metrics_along_the_push_direction() -> None:
    """A push at 90° is measured along +y."""
    vectors = np.array([[1.0, 2.0, 0.0]])
    assert along(vectors, 90.0)[0] == pytest.approx(2.0)
    assert along(vectors, 180.0)[0] == pytest.approx(-1.0)


def test_fallen_run_has_no_settling_time() -> None:
    """A fall makes the settling time undefined (NaN, null in JSON)."""
    n = 400
    log = synthetic_log(np.linspace(0, 0.3, n), np.zeros(n), np.full(n, 0.01))
    m = compute_metrics(log, direction_deg=0.0, onset_s=0.5, fell=True, infeasible_samples=0,
                        wall_time_s=1.0, control_dt_s=0.005)
    assert m["fell"] is True and math.isnan(m["com_settling_time_s"])


def test_a_ball_is_measured_from_its_first_contact_not_its_scheduled_time() -> None:
    """The paper's ball (2 kg, 5 m/s, at the torso, t = 1.5 s) touches a radius early: the baseline is the state
    before the first contact, so the open loop's pitch is measured from upright (it had left zero at 1.475 s)."""
    from sim_helpers import run

    from poise.experiments.metrics import contact_onset_s

    ball = {"mass_kg": 2.0, "speed_m_s": 5.0, "at_s": 1.5, "body": "torso"}
    outcome = run("open-loop", duration_s=2.5, ball=ball)
    log = outcome.result.log
    onset = contact_onset_s(log, 1.5)
    assert 1.45 < onset < 1.5  # 0.06 m at 5 m/s is 12 ms early, and the ball hits the front of the torso
    before = np.searchsorted(log["time_s"], onset - 1e-9)
    assert abs(log["torso_pitch_true_rad"][before] - log["torso_pitch_true_rad"][0]) < 1e-3  # still upright
    pitch = np.degrees(np.abs(log["torso_pitch_true_rad"][before:] - log["torso_pitch_true_rad"][before]).max())
    assert outcome.metrics["torso_pitch_max_deg"] == pytest.approx(pitch, rel=1e-12)
    assert contact_onset_s({"time_s": log["time_s"], "ball_momentum_ns": np.zeros((log["time_s"].size, 3))}, 1.5) == 1.5
