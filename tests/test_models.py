"""Tests of poise.models: the cart-table, the double integrator, the three-mass compensation."""

from __future__ import annotations

import numpy as np
import pytest

from poise.models import cart_table_model, double_integrator_model, hip_compensation, next_reference
from poise.rotations import rotation_from_pitch_roll


def test_cart_table_is_p_equals_c_minus_zc_over_g_times_acceleration() -> None:
    """Simulated under any accelerations, the output is x − (z_c/g)·ẍ (the closed form)."""
    plant = cart_table_model(0.5, 0.005)
    u = np.sin(np.arange(200) * 0.05)
    y, _ = plant.simulate(u, [0.01, 0.2])
    t = np.arange(200) * 0.005
    # Exact ZOH position of a piecewise-constant acceleration, then the ZMP.
    x, v, positions = 0.01, 0.2, []
    for a in u:
        positions.append(x)
        x, v = x + v * 0.005 + 0.5 * a * 0.005**2, v + a * 0.005
    np.testing.assert_allclose(y, np.array(positions) - 0.5 / 9.81 * u, atol=1e-12)
    assert t.size == y.size


def test_next_reference_is_one_exact_double_integrator_step() -> None:
    """x + ẋT + aT²/2 and ẋ + aT equal the ZOH double integrator's step."""
    plant = double_integrator_model(0.005)
    x = np.array([0.2, -1.3])
    expected = plant.a @ x + plant.b * 4.0
    assert next_reference(0.2, -1.3, 4.0, 0.005) == pytest.approx(tuple(expected))


def test_equation_16_by_hand() -> None:
    """A pitch θ about y of r = (0, 0, h): Δr = −U_B/(U_B+L_B)·(h sin θ, 0, h(cos θ − 1))."""
    theta, h, upper, leg = 0.2, 0.25, 15.0, 7.0
    rotation = rotation_from_pitch_roll(theta, 0.0)
    delta = hip_compensation(rotation, np.array([0.0, 0.0, h]), upper, leg)
    k = upper / (upper + leg)
    np.testing.assert_allclose(delta, [-k * h * np.sin(theta), 0.0, -k * h * (np.cos(theta) - 1.0)], atol=1e-12)


def test_compensation_keeps_the_two_mass_com() -> None:
    """After the upper body turns by R about the moved hip, the CoM of U_B and L_B is where it was."""
    upper, leg = 14.97, 7.27
    r_com = np.array([0.003, 0.0, 0.234])
    for pitch, roll in ((0.3, 0.0), (-0.2, 0.1), (0.05, -0.25)):
        rotation = rotation_from_pitch_roll(pitch, roll)
        delta = hip_compensation(rotation, r_com, upper, leg)
        before = (upper * r_com + leg * np.zeros(3)) / (upper + leg)
        after = (upper * (delta + rotation @ r_com) + leg * delta) / (upper + leg)
        np.testing.assert_allclose(after, before, atol=1e-12)
