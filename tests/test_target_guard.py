"""Tests of the last guard on joint targets."""

from __future__ import annotations

import numpy as np

from poise.robot.target_guard import TargetGuard


def test_nan_is_held_out_of_range_clipped_and_rate_limited() -> None:
    guard = TargetGuard(np.array([-1.0, -1.0]), np.array([1.0, 1.0]), 0.1, np.zeros(2))
    assert np.array_equal(guard(np.array([np.nan, 0.05])), [0.0, 0.05])  # NaN held, the other passes
    assert np.allclose(guard(np.array([np.inf, 5.0])), [0.0, 0.15])  # held; clipped to the range, then the rate
    assert np.allclose(guard(np.array([0.0, -5.0])), [0.0, 0.05])
    assert guard.interventions == 3
    guard(np.array([0.0, 0.0]))
    assert guard.interventions == 3  # a plausible target passes untouched
