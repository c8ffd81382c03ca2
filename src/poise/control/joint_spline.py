"""JointSpline: joint references over a horizon as a piecewise-linear spline of a few knots.

A plan is K knots Q_0 … Q_{K−1} (each a vector of joint positions, rad) at
τ_k = k·T/(K − 1) from the plan's start over the horizon T. Between knots
the reference moves linearly (a first-order hold), and it holds the last
knot after T:

.. math::

    q^*(τ) = (1 − α) Q_i + α Q_{i+1}, \\quad \\dot q^*(τ) = (Q_{i+1} − Q_i)/Δτ,
    \\qquad τ_i ≤ τ < τ_{i+1},\\; α = (τ − τ_i)/Δτ,\\; Δτ = T/(K − 1).

Both are linear in the knots, so a batch of candidate plans is evaluated at
every rollout step by two fixed (N, K) weight matrices. Step n of a rollout
(n = 0 … N − 1, each ``step_s`` long) takes the reference at its end,
τ = (n + 1)·step_s, as the IK's reference is the motion at the end of the
control period, and the rate of the segment the step lies in (its middle).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class JointSpline:
    """A piecewise-linear spline of K evenly spaced knots over ``horizon_s``, sampled every ``step_s``.

    Args:
        horizon_s: T, the plan's length (s).
        knots: K ≥ 2.
        step_s: the rollout step (s); the horizon is ``round(T/step_s)`` steps.

    Raises:
        ValueError: K < 2, or a horizon shorter than one step.
    """

    def __init__(self, horizon_s: float, knots: int, step_s: float) -> None:
        if knots < 2:
            raise ValueError(f"a joint spline needs at least 2 knots (got {knots})")
        self.steps = int(round(horizon_s / step_s))
        if self.steps < 1 or not step_s > 0.0:
            raise ValueError(f"the horizon ({horizon_s!r} s) must hold at least one step of {step_s!r} s")
        self.horizon_s = float(horizon_s)
        self.step_s = float(step_s)
        self.knot_times_s = np.linspace(0.0, self.horizon_s, knots)
        ends = (np.arange(self.steps) + 1.0) * self.step_s
        middles = (np.arange(self.steps) + 0.5) * self.step_s
        self.position_weights = self.weights(ends)[0]  # (N, K)
        self.velocity_weights = self.weights(middles)[1]  # (N, K), 1/s

    def weights(self, times_s: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(W, D), (len(times), K) each: q*(τ) = W·Q and q̇*(τ) = D·Q at each time τ from the plan's start."""
        times = np.atleast_1d(np.asarray(times_s, dtype=float))
        knots = self.knot_times_s
        spacing = knots[1] - knots[0]
        segment = np.clip(np.searchsorted(knots, times, side="right") - 1, 0, knots.size - 2)
        fraction = np.clip((times - knots[segment]) / spacing, 0.0, 1.0)
        rows = np.arange(times.size)
        positions = np.zeros((times.size, knots.size))
        positions[rows, segment] = 1.0 - fraction
        positions[rows, segment + 1] += fraction
        inside = (times >= 0.0) & (times < self.horizon_s)  # held before and after: no rate
        rates = np.zeros_like(positions)
        rates[rows[inside], segment[inside]] = -1.0 / spacing
        rates[rows[inside], segment[inside] + 1] = 1.0 / spacing
        return positions, rates

    def evaluate(self, knots: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(positions, rates), (S, N, nu) each, of (S, K, nu) candidate plans at every rollout step."""
        return (np.einsum("nk,skj->snj", self.position_weights, knots),
                np.einsum("nk,skj->snj", self.velocity_weights, knots))

    def at(self, knots: FloatArray, time_s: float) -> tuple[FloatArray, FloatArray]:
        """(position, rate), (nu,) each, of one (K, nu) plan at ``time_s`` from its start (the rate: of the
        segment the moment just before ``time_s`` lies in, as a rollout step ending then takes it)."""
        positions, _ = self.weights(np.array([time_s]))
        _, rates = self.weights(np.array([max(time_s - 0.5 * self.step_s, 0.0)]))
        return positions[0] @ knots, rates[0] @ knots

    def shifted(self, knots: FloatArray, by_s: float) -> FloatArray:
        """The (K, nu) plan that starts ``by_s`` later: its knots on this plan's path at τ_k + ``by_s`` (the last
        knot held past the horizon); between them it cuts this plan's corners unless ``by_s`` is a knot spacing."""
        positions, _ = self.weights(self.knot_times_s + by_s)
        return positions @ knots
