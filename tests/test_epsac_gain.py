"""Tests of poise.epsac.gain: the first-move gain and the move penalty that matches the robust one."""

from __future__ import annotations

import numpy as np
import pytest

from poise.epsac import Epsac, LinearModel, first_move_gain, matched_weight, robustify
from poise.epsac.gain import gain_row, nominal_g, step_error

#: Loops of every kind poise runs: (n1, n2, nu, α); the first two are the ZMP and attitude loops' horizons.
LOOPS = [(0, 100, 10, 0.9), (1, 20, 3, 0.0), (1, 20, 3, 0.995), (0, 30, 5, 0.0), (2, 40, 6, 0.5)]


@pytest.mark.parametrize(("n1", "n2", "nu", "alpha"), LOOPS)
@pytest.mark.parametrize(("weight", "strength"), [(0.0, 0.0), (0.0, 1.0), (1e-3, 0.5), (0.05, 0.0)])
def test_gain_is_the_controllers_first_move(double_integrator: LinearModel, cart_table: LinearModel, n1: int,
                                            n2: int, nu: int, alpha: float, weight: float, strength: float) -> None:
    """γ equals the move an Epsac from rest applies on a unit set-point step (brute force: one step)."""
    for plant in (double_integrator, cart_table):
        if n1 == 0 and plant is double_integrator and weight == 0.0:
            continue  # row k = 0 of a model without feedthrough is zero: fine, but G_c ≠ G needs it
        mpc = Epsac(plant, n1=n1, n2=n2, nu=nu, alpha=alpha, weight=weight, robust=strength)
        u = mpc.step(0.0, 1.0)
        gamma = first_move_gain(plant, n1, n2, nu, weight=weight, robust=strength, alpha=alpha)
        assert gamma == pytest.approx(u, rel=1e-9)
        assert mpc.first_move_gain == pytest.approx(u, rel=1e-9)


@pytest.mark.parametrize(("n1", "n2", "nu", "alpha"), LOOPS)
def test_gain_row_solves_the_penalised_least_squares(cart_table: LinearModel, rng: np.random.Generator, n1: int,
                                                     n2: int, nu: int, alpha: float) -> None:
    """k·e is the first move of argmin |e − G U|² + λ|U|², solved here as a stacked least-squares problem."""
    g = robustify(nominal_g(cart_table, n1, n2, nu), 0.7).g
    error = rng.normal(size=g.shape[0])
    for weight in (0.0, 1e-4, 0.3):
        stacked = np.vstack((g, np.sqrt(weight) * np.eye(nu)))
        moves = np.linalg.lstsq(stacked, np.concatenate((error, np.zeros(nu))), rcond=None)[0]
        assert gain_row(g, weight) @ error == pytest.approx(moves[0], rel=1e-8, abs=1e-10)


@pytest.mark.parametrize(("n1", "n2", "nu", "alpha"), [(0, 100, 10, 0.9), (1, 20, 3, 0.0), (1, 20, 3, 0.995),
                                                       (1, 100, 10, 0.9)])
def test_matched_penalty_gives_the_robust_first_move(double_integrator: LinearModel, cart_table: LinearModel,
                                                     n1: int, n2: int, nu: int, alpha: float) -> None:
    """The nominal Epsac with λ* moves on a unit error exactly as the robust one does; robust_via='penalty' is it."""
    for plant in (double_integrator, cart_table):
        robust = Epsac(plant, n1=n1, n2=n2, nu=nu, alpha=alpha, robust=1.0)
        penalty = matched_weight(plant, n1, n2, nu, robust=1.0, alpha=alpha)
        matched = Epsac(plant, n1=n1, n2=n2, nu=nu, alpha=alpha, weight=penalty)
        via = Epsac(plant, n1=n1, n2=n2, nu=nu, alpha=alpha, robust=1.0, robust_via="penalty")
        target = robust.step(0.0, 1.0)
        # (1e-6: the double integrator's G at Nu = 10 has cond ≈ 1e5, its γ at λ* is rounded that much)
        assert matched.step(0.0, 1.0) == pytest.approx(target, rel=1e-6)
        assert via.weight == penalty and np.allclose(via.G_used, via.G, rtol=0, atol=1e-12 * abs(via.G).max())
        assert via.step(0.0, 1.0) == pytest.approx(target, rel=1e-6)
        # the nominal loop moves more: the penalty is doing the work
        assert abs(Epsac(plant, n1=n1, n2=n2, nu=nu, alpha=alpha).step(0.0, 1.0)) >= abs(target)


def test_documented_readings_of_n1(double_integrator: LinearModel, cart_table: LinearModel) -> None:
    """docs/robust-extension.md: with N1 = 0 the cart-table's σ all rise to ≈ σ1 and γ falls ~5×, as λ ≈ 0.016
    does; with the paper's N1 = 1 the extension barely acts there; on the double integrator it needs N1 ≥ 1."""
    zmp0 = robustify(nominal_g(cart_table, 0, 100, 10), 1.0)
    assert zmp0.sigma_c[0] / zmp0.sigma_c[-1] < 1.05 < zmp0.sigma[0] / zmp0.sigma[-1]
    ratio0 = first_move_gain(cart_table, 0, 100, 10, alpha=0.9) / first_move_gain(cart_table, 0, 100, 10, robust=1.0,
                                                                                  alpha=0.9)
    assert 4.5 < ratio0 < 6.5
    assert 0.012 < matched_weight(cart_table, 0, 100, 10, alpha=0.9) < 0.02
    ratio1 = first_move_gain(cart_table, 1, 100, 10, alpha=0.9) / first_move_gain(cart_table, 1, 100, 10, robust=1.0,
                                                                                  alpha=0.9)
    assert 1.0 < ratio1 < 1.02
    inert = robustify(nominal_g(double_integrator, 0, 20, 3), 1.0)
    np.testing.assert_allclose(inert.sigma_c, inert.sigma)  # h_0 = 0: C_p(i > 1) = 0, nothing is raised
    ratio = first_move_gain(double_integrator, 1, 20, 3) / first_move_gain(double_integrator, 1, 20, 3, robust=1.0)
    assert 15 < ratio < 30


def test_strength_zero_matches_the_loops_own_penalty(cart_table: LinearModel) -> None:
    """With no extension to match, λ* is the loop's own λ."""
    assert matched_weight(cart_table, 0, 100, 10, robust=0.0, weight=0.02) == 0.02


def test_largest_of_two_matching_penalties(double_integrator: LinearModel) -> None:
    """The free-body attitude reference's γ first rises with λ: two penalties match, the larger is returned."""
    s = np.arange(1, 21) * 0.005 / 0.3
    error = 1.0 - (1.0 + s) * np.exp(-s)
    penalty = matched_weight(double_integrator, 1, 20, 3, robust=1.0, error=error)
    gamma = lambda weight: first_move_gain(double_integrator, 1, 20, 3, weight=weight, error=error)  # noqa: E731
    target = first_move_gain(double_integrator, 1, 20, 3, robust=1.0, error=error)
    assert gamma(penalty) == pytest.approx(target, rel=1e-9)
    above = np.geomspace(penalty * 1.01, penalty * 1e6, 200)
    assert all(abs(gamma(w)) < abs(target) for w in above)
    below = np.geomspace(penalty * 1e-6, penalty * 0.99, 200)
    assert any(abs(gamma(w)) > abs(target) for w in below)  # the other crossing lies below


def test_refuses_when_no_penalty_matches(cart_table: LinearModel) -> None:
    """With a large own λ the extension raises the first move: no further penalty can match it."""
    with pytest.raises(ValueError, match="no move penalty >= 0.1 gives the nominal loop the first move"):
        matched_weight(cart_table, 0, 100, 10, robust=1.0, weight=0.1, alpha=0.9)


def test_bad_arguments(cart_table: LinearModel) -> None:
    """Each bad argument is refused with its name."""
    with pytest.raises(ValueError, match="robust_via must be 'svd' or 'penalty'"):
        Epsac(cart_table, robust=1.0, robust_via="lambda")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="error must hold 20 finite entries"):
        first_move_gain(cart_table, 1, 20, 3, error=np.ones(19))
    with pytest.raises(ValueError, match="alpha must be in"):
        step_error(1, 20, 1.0)
    with pytest.raises(ValueError, match="weight must be finite"):
        gain_row(np.eye(3), -1.0)
