"""Tests of poise.control.joint_spline: knots, linear segments, held ends, rates, shifts."""

from __future__ import annotations

import numpy as np
import pytest

from poise.control.joint_spline import JointSpline

#: (K, nu) = (3, 2): knots at 0, 0.2 and 0.4 s.
KNOTS = np.array([[0.0, 1.0], [0.2, 1.0], [0.2, 0.0]])


def test_the_spline_passes_through_its_knots_linearly_and_holds_the_last() -> None:
    """q*(τ_k) = Q_k, linear between, Q_{K−1} after the horizon; the rate is the segment's slope, 0 after."""
    spline = JointSpline(0.4, 3, 0.01)
    positions, rates = spline.weights(np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.7]))
    np.testing.assert_allclose(positions @ KNOTS, [[0, 1], [0.1, 1], [0.2, 1], [0.2, 0.5], [0.2, 0], [0.2, 0]],
                               atol=1e-12)
    np.testing.assert_allclose(rates @ KNOTS, [[1, 0], [1, 0], [0, -5], [0, -5], [0, 0], [0, 0]], atol=1e-12)


def test_a_batch_is_evaluated_at_every_steps_end_and_one_plan_as_the_loop_takes_it() -> None:
    """Step n takes the position at (n + 1)·dt and the rate of its middle; ``at`` gives the same."""
    spline = JointSpline(0.4, 3, 0.01)
    assert spline.steps == 40
    batch = np.stack([KNOTS, 2.0 * KNOTS])
    positions, rates = spline.evaluate(batch)
    assert positions.shape == rates.shape == (2, 40, 2)
    np.testing.assert_allclose(positions[1], 2.0 * positions[0])
    for n in (0, 9, 19, 20, 39):
        position, rate = spline.at(KNOTS, (n + 1) * 0.01)
        np.testing.assert_allclose(position, positions[0, n], atol=1e-12)
        np.testing.assert_allclose(rate, rates[0, n], atol=1e-12)


def test_a_shifted_plans_knots_lie_on_the_old_path_later() -> None:
    """Shifted by 0.1 s, the knots are the old path at 0.1, 0.3 and 0.5 s (held past its horizon); a knot
    spacing on, the two plans agree exactly."""
    spline = JointSpline(0.4, 3, 0.01)
    shifted = spline.shifted(KNOTS, 0.1)
    np.testing.assert_allclose(shifted, [[0.1, 1.0], [0.2, 0.5], [0.2, 0.0]], atol=1e-12)
    np.testing.assert_allclose(spline.shifted(KNOTS, 0.2), [[0.2, 1.0], [0.2, 0.0], [0.2, 0.0]], atol=1e-12)


def test_bad_splines_are_refused() -> None:
    with pytest.raises(ValueError, match="at least 2 knots"):
        JointSpline(0.4, 1, 0.01)
    with pytest.raises(ValueError, match="at least one step"):
        JointSpline(0.001, 3, 0.01)
