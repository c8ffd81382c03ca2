"""Tests of poise.control.mppi: the cost-weighted mean of the candidates, on the same rollouts."""

from __future__ import annotations

import numpy as np
import pytest

import poise
from poise.control.mppi import Mppi, MppiParams

CANDIDATES = np.arange(24.0).reshape(3, 2, 4)


def test_the_plan_is_the_candidates_mean_weighted_by_their_costs() -> None:
    """Weights e^{−(J − J_min)/λ}: λ = 1 and costs (0, 1, 2) weigh the candidates 1, e^{−1}, e^{−2}."""
    weights = np.exp(-np.array([0.0, 1.0, 2.0]))
    expected = np.tensordot(weights / weights.sum(), CANDIDATES, axes=1)
    np.testing.assert_allclose(Mppi().update(CANDIDATES, np.array([5.0, 6.0, 7.0])), expected)


def test_a_cold_temperature_picks_the_best_and_a_hot_one_averages() -> None:
    costs = np.array([3.0, 1.0, 2.0])
    np.testing.assert_allclose(Mppi(MppiParams(temperature=1e-6)).update(CANDIDATES, costs), CANDIDATES[1])
    np.testing.assert_allclose(Mppi(MppiParams(temperature=1e6)).update(CANDIDATES, costs), CANDIDATES.mean(axis=0),
                               rtol=1e-5)
    with pytest.raises(ValueError, match="temperature must be > 0"):
        MppiParams(temperature=0.0)


def test_it_runs_by_name_and_stands() -> None:
    """0.4 s of `mppi` from the scenario's name: up, joints planned directly (no IK)."""
    outcome = poise.run(poise.Scenario(controller="mppi", duration_s=0.4))
    assert not outcome.metrics["fell"] and np.isnan(outcome.log["ik_error_m"]).all()
    assert np.abs(outcome.log["com_true_m"][:, 0] - outcome.log["com_true_m"][0, 0]).max() < 0.005
