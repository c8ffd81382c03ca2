"""The robust extension of EPSAC: reshaping the singular values of G.

The method's own paper (ref. [15] of the seed paper) is not available; poise
implements this reading of the seed's equations (11)–(12):

1. G = P Σ Vᵀ (thin SVD), σ_1 ≥ … ≥ σ_Nu.
2. C_p(i) = |G(1,1)| / Σ_{j=1}^{i} |G(i,j)|, i = 1 … Nu: the share of the
   first impulse coefficient h_N1 in row i of G (C_p(1) = 1, and C_p falls as
   the response builds up along the rows).
3. Σ_C(i) = max(σ_i, σ_Nu + (σ_1 − σ_Nu)·C_p(i)): σ_1 is kept, every other
   singular value is raised towards σ_1 in proportion to C_p and none is
   lowered, so the new hyper-ellipsoid contains the old one.
4. G_c = P Σ_C Vᵀ replaces G in the unconstrained law and in the QP.

A strength s ∈ [0, 1] interpolates σ_i + s·(Σ_C(i) − σ_i): s = 0 is the
nominal G, s = 1 the rule above. The authors' own gain files (double
integrator, Ts = 5 ms, Nu = 3, N2 = 20) show σ = [8.39e-3, 4.88e-4, 2.45e-5]
raised to [8.39e-3, 1.82e-3, 8.61e-4]; the rule at s = 1 gives
[8.39e-3, 2.12e-3, 9.54e-4], at s ≈ 0.86 close to theirs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.errors import quote

FloatArray = NDArray[np.float64]


def contribution_ratios(g: FloatArray) -> FloatArray:
    """C_p(i) = |G(1,1)| / Σ_{j≤i} |G(i,j)| for i = 1 … Nu (rows beyond G are not used).

    A row whose leading entries are all zero (no response yet) gets C_p = 1:
    it carries no information that would justify raising nothing.
    """
    nu = g.shape[1]
    rows = min(nu, g.shape[0])
    lead = abs(g[0, 0])
    ratios = np.ones(nu)
    for i in range(rows):
        total = float(np.sum(np.abs(g[i, : i + 1])))
        if total > 0.0:
            ratios[i] = lead / total
    return ratios


@dataclass(frozen=True, eq=False)
class RobustG:
    """The outcome of the extension, kept for inspection.

    Attributes:
        g: the matrix the control law uses, G_c.
        sigma: the nominal singular values σ.
        sigma_c: the singular values of G_c.
        ratios: C_p.
    """

    g: FloatArray
    sigma: FloatArray
    sigma_c: FloatArray
    ratios: FloatArray


def robustify(g: FloatArray, strength: float = 1.0) -> RobustG:
    """Apply the SVD extension to G with the given strength (0: nominal, 1: the rule).

    Args:
        g: the nominal G, (rows, Nu) with rows ≥ Nu.
        strength: s ∈ [0, 1].

    Returns:
        RobustG with G_c = P diag(σ + s(Σ_C − σ)) Vᵀ.
    """
    if not (0.0 <= strength <= 1.0):
        raise ValueError(f"robust strength must be in [0, 1]; got {quote(strength)}")
    p, sigma, vt = np.linalg.svd(g, full_matrices=False)
    ratios = contribution_ratios(g)[: sigma.size]
    target = np.maximum(sigma, sigma[-1] + (sigma[0] - sigma[-1]) * ratios)
    sigma_c = sigma + strength * (target - sigma)
    return RobustG(g=(p * sigma_c) @ vt, sigma=sigma, sigma_c=sigma_c, ratios=ratios)
