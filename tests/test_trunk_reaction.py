"""Tests of the trunk's reaction bounds: the stopping test against a brute-force braking of the trunk."""

from __future__ import annotations

import pytest

from poise.control.trunk_reaction import stops_within


def braked_stop_rad(angle_rad: float, rate_rad_s: float, max_acceleration_rad_s2: float) -> float:
    """Where a trunk braked at full angular acceleration comes to rest (1 µs steps)."""
    dt = 1e-6
    theta, omega = angle_rad, rate_rad_s
    while omega != 0.0:
        braking = max_acceleration_rad_s2 * dt
        omega = 0.0 if braking >= abs(omega) else omega - braking * (1.0 if omega > 0.0 else -1.0)
        theta += omega * dt
    return theta


@pytest.mark.parametrize(("angle", "rate"), [(0.2, 2.0), (0.3, 1.0), (-0.1, -2.5), (0.4, -1.0), (0.0, 3.0)])
def test_a_trunk_stops_within_its_range_exactly_when_braking_at_full_acceleration_stops_it_there(angle: float,
                                                                                                   rate: float) -> None:
    """|θ + θ̇|θ̇|/(2α)| < limit agrees with where the braked trunk comes to rest, for limits just either side."""
    stop = abs(braked_stop_rad(angle, rate, 10.0))
    assert stops_within(angle, rate, 10.0, stop * 1.001)
    assert not stops_within(angle, rate, 10.0, stop * 0.999)
