"""Tests of poise.demo: the cart-table recovers with the ZMP in the foot."""

from __future__ import annotations

import numpy as np
import pytest

from poise.demo import run_demo


def test_demo_recovers_within_bounds() -> None:
    """After a 0.3 m/s CoM velocity the ZMP stays in ±0.1 m and the CoM returns to the centre."""
    result = run_demo()
    assert result.zmp_peak_m <= 0.1 + 1e-9
    assert result.constrained_samples > 0  # the bound was reached and held
    assert result.infeasible_samples == 0
    assert abs(result.com_m[-1]) < 1e-4 and abs(result.com_velocity_m_s[-1]) < 1e-4


def test_the_zmp_stays_in_the_foot_between_samples_too() -> None:
    """Integrating the point mass at 0.1 ms under the demo's held accelerations (an integration independent of
    the controller's discrete model): it passes through every logged CoM sample, and its ZMP x − (z_c/g)·ẍ
    leaves ±0.1 m between the samples by at most the CoM's travel in one period, |ẋ|·Ts (the bound holds at
    the samples; within a period the held acceleration's ZMP moves with the CoM: 1.4 mm here)."""
    result = run_demo()
    fine, x, v = 50, float(result.com_m[0]), float(result.com_velocity_m_s[0])
    dt = 0.005 / fine
    zmp_fine = []
    for k, a in enumerate(result.acceleration_m_s2):
        assert x == pytest.approx(result.com_m[k], abs=1e-9)
        for _ in range(fine):
            zmp_fine.append(x - 0.5 / 9.81 * a)
            x, v = x + v * dt + 0.5 * a * dt * dt, v + a * dt
    assert np.abs(zmp_fine).max() <= 0.1 + np.abs(result.com_velocity_m_s).max() * 0.005


def test_unrecoverable_velocity_reports_infeasible() -> None:
    """0.6 m/s puts the capture point past the toe (0.135 m > 0.1 m): the QP says infeasible."""
    result = run_demo(initial_velocity_m_s=0.6)
    assert result.infeasible_samples > 0
