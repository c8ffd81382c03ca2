"""The first move of an EPSAC loop, and the move penalty that makes the nominal loop's equal the robust one's.

Unconstrained, EPSAC applies u(t) = u(t−1) + k·(R − Ȳ), with k the first row of
the gain K = (G_usedᵀ G_used + λI)⁻¹ G_usedᵀ (:mod:`poise.epsac.controller`).
The *first-move gain* is the move the loop makes, from rest, on a unit step of
its set point: the reference r(t+k|t) = α·r(t+k−1|t) + (1−α)·w from
r(t|t) = y(t) then lies e_k = 1 − α^k above the base response over the rows
k = N1 … N2, and

.. math::

    \\gamma(\\lambda, s) = k(\\lambda, s) \\cdot e,
    \\qquad e_k = 1 - \\alpha^k .

(Row k = 0, present with N1 = 0, never sees an error: r(t|t) = y(t) is where
the base response starts.) It is how much u(t) moves per unit of output
error; the rest of the gain row says how that move is spread over the
horizon. A loop that builds its own reference trajectory (the attitude
controller's free-body return) passes the e that a unit output error gives
it (``error=``).

Both the SVD extension (:mod:`poise.epsac.robust`, strength s) and a move
penalty λ lower γ. :func:`matched_weight` finds the λ at which the nominal
loop's first move equals the robust one's: what a plain move penalty would
have done to the loop's first move, so that a study can ask what the extension
does beyond it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from poise.errors import quote
from scipy.optimize import brentq

from poise.epsac.model import LinearModel
from poise.epsac.predictor import g_matrix, prediction_steps
from poise.epsac.robust import robustify
from poise.epsac.validation import require_int_range

FloatArray = NDArray[np.float64]

#: Penalties tried, as multiples of σ₁² of G, when bracketing the matched λ (smallest first).
_SCAN = 10.0 ** np.arange(-12.0, 6.01, 0.25)


def nominal_g(plant: LinearModel, n1: int, n2: int, nu: int) -> FloatArray:
    """The nominal G of ``plant`` over the rows k = N1 … N2 with Nu moves (equation 6)."""
    require_int_range("n1", n1, 0)
    require_int_range("n2", n2, max(n1, 1))
    require_int_range("nu", nu, 1, n2 - n1 + 1)
    impulse = plant.impulse_response(n2 + 1)
    return g_matrix(impulse, np.cumsum(impulse), n1, n2, nu)


def step_error(n1: int, n2: int, alpha: float = 0.0) -> FloatArray:
    """e_k = 1 − α^k, k = N1 … N2: R − Ȳ on a unit step of the set point, from rest."""
    if not (0.0 <= alpha < 1.0):
        raise ValueError(f"alpha must be in [0, 1); got {quote(alpha)}")
    return 1.0 - alpha ** prediction_steps(n1, n2).astype(float)


def gain_row(g_used: FloatArray, weight: float = 0.0) -> FloatArray:
    """k, the first row of (G_usedᵀ G_used + λI)⁻¹ G_usedᵀ: u(t) − u(t−1) = k·(R − Ȳ)."""
    if not (math.isfinite(weight) and weight >= 0.0):
        raise ValueError(f"weight must be finite and >= 0; got {quote(weight)}")
    nu = g_used.shape[1]
    return np.linalg.solve(g_used.T @ g_used + weight * np.eye(nu), g_used.T)[0]


def _error(n1: int, n2: int, alpha: float, error: ArrayLike | None) -> FloatArray:
    """The error profile: ``error`` checked (one entry per row), else the set-point step through α."""
    if error is None:
        return step_error(n1, n2, alpha)
    profile = np.asarray(error, dtype=float)
    rows = n2 - n1 + 1
    if profile.shape != (rows,) or not np.isfinite(profile).all():
        raise ValueError(f"error must hold {rows} finite entries, one per row k = {n1}..{n2}; got shape {profile.shape}")
    return profile


def first_move_gain(plant: LinearModel, n1: int, n2: int, nu: int, *, weight: float = 0.0, robust: float = 0.0,
                    alpha: float = 0.0, error: ArrayLike | None = None) -> float:
    """γ: the move u(t) − u(t−1) of the unconstrained loop per unit of output error, from rest.

    Args:
        plant: the discrete model.
        n1, n2, nu: the horizons (as :class:`poise.epsac.Epsac`).
        weight: the move penalty λ ≥ 0.
        robust: the SVD extension's strength s ∈ [0, 1].
        alpha: the reference smoothing α ∈ [0, 1) (0: the reference jumps to the set point).
        error: R − Ȳ per unit of output error over the rows k = N1 … N2, for a
            loop whose reference is not the first-order one (default: 1 − α^k).

    Returns:
        k·e in the input's unit per unit of output (the module docstring).
    """
    g_used = robustify(nominal_g(plant, n1, n2, nu), robust).g
    return float(gain_row(g_used, weight) @ _error(n1, n2, alpha, error))


def matched_weight(plant: LinearModel, n1: int, n2: int, nu: int, *, robust: float = 1.0, weight: float = 0.0,
                   alpha: float = 0.0, error: ArrayLike | None = None) -> float:
    """The move penalty λ* ≥ λ that gives the nominal loop the first move of the robust one.

    Solves γ(λ*, s = 0) = γ(λ, s) for λ*, a 1-D root. γ(λ*) falls to 0 as
    λ* grows (as e₁ᵀGᵀe/λ*), but it need not fall monotonically: the free-body
    attitude reference's γ first rises with λ*, and two penalties match. The
    one returned is the largest, the crossing on the branch where the penalty
    only slows the first move down: penalties are scanned downwards in steps of
    10^¼ from 10⁶·σ₁² (σ₁ the largest singular value of G), and the first
    bracket is refined with Brent's method.

    Args:
        plant, n1, n2, nu, alpha, error: the loop (as :func:`first_move_gain`).
        robust: the strength s ∈ [0, 1] whose first move is to be matched.
        weight: the robust loop's own move penalty λ (the paper's 0).

    Raises:
        ValueError: no penalty λ* ≥ λ gives that first move (the extension
            made it larger, or of the other sign).
    """
    g = nominal_g(plant, n1, n2, nu)
    profile = _error(n1, n2, alpha, error)
    target = float(gain_row(robustify(g, robust).g, weight) @ profile)

    def excess(penalty: float) -> float:
        return float(gain_row(g, penalty) @ profile) - target

    if abs(excess(weight)) <= 1e-12 * abs(target):
        return weight
    scale = float(np.linalg.norm(g, 2)) ** 2
    penalties = weight + scale * _SCAN[::-1]
    high, tail = penalties[0], excess(penalties[0])
    if target != 0.0 and tail * target < 0.0:
        for low in [*penalties[1:], weight]:
            if excess(low) * tail <= 0.0:
                return float(brentq(excess, low, high, xtol=1e-15 * scale, rtol=1e-12))
            high = low
    raise ValueError(f"no move penalty >= {weight:g} gives the nominal loop the first move {target:.6g} of robust"
                     f" strength {robust:g} (the nominal loop's is {excess(weight) + target:.6g})")
