"""An EPSAC design: what a controller derives from its plant and settings alone, built once per process.

The prediction rows and G (:mod:`poise.epsac.predictor`), the SVD extension's
G_c (:mod:`poise.epsac.robust`) or the matched move penalty
(:mod:`poise.epsac.gain`), the Hessian GᵀG + λI, and the law folded into
matrices on the sample's data (:mod:`poise.epsac.linear_maps`). A study builds
the same controllers run after run, so equal settings share one design.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from poise.epsac.disturbance import DisturbanceModel
from poise.epsac.gain import matched_weight
from poise.epsac.linear_maps import LinearMaps, linear_maps
from poise.epsac.model import LinearModel
from poise.epsac.predictor import Predictor, prediction_steps
from poise.epsac.robust import RobustG, robustify
from poise.epsac.validation import as_shape, require_finite

FloatArray = NDArray[np.float64]

#: How a robust strength acts (:class:`~poise.epsac.Epsac`'s ``robust_via``): the SVD extension, or the matched
#: move penalty.
RobustVia = Literal["svd", "penalty"]


@dataclass(frozen=True, eq=False)
class Design:
    """What an :class:`~poise.epsac.Epsac` derives from its plant and settings alone (shared, read-only arrays).

    Attributes:
        weight: λ, the move penalty the law uses (the matched one with ``robust_via="penalty"``).
        predictor: the prediction rows and G.
        robust_g: G_c of the SVD extension (G itself at strength 0).
        hessian: GᵀG + λI of the G the law uses.
        maps: the law as matrices on z (:func:`~poise.epsac.linear_maps.linear_maps`).
    """

    weight: float
    predictor: Predictor
    robust_g: RobustG
    hessian: FloatArray
    maps: LinearMaps


#: Designs built in this process, by their inputs' values: a study builds the same controllers run after run.
DESIGNS: dict[tuple[object, ...], Design] = {}


def design_of(plant: LinearModel, disturbance: DisturbanceModel, n1: int, n2: int, nu: int, alpha: float,
              weight: float, strength: float, robust_via: RobustVia, match_error: ArrayLike | None,
              reference_from_state: float = 0.0) -> Design:
    """The design of these (validated) settings: built once per process, then the same object.

    The key holds every input's value (the arrays' bytes), so an equal
    setting gets the arrays an own build would compute, bit for bit.

    Raises:
        ValueError: a prediction that overflows, a ``match_error`` of the wrong size or not finite, or moves
            the outputs do not see (rank of G below ``nu`` with ``weight = 0``).
    """
    error = None
    if robust_via == "penalty" and match_error is not None:
        error = as_shape("match_error", match_error, (prediction_steps(n1, n2).size,))
        require_finite("match_error", error)
    key = (plant.a.tobytes(), plant.a.shape, plant.b.tobytes(), plant.c.tobytes(), disturbance.c.tobytes(),
           disturbance.d.tobytes(), *(x.hex() for x in (plant.d, plant.ts, alpha, weight, strength)),  # −0.0 ≠ 0.0
           n1, n2, nu, robust_via, None if error is None else error.tobytes(),
           reference_from_state.hex())
    design = DESIGNS.get(key)
    if design is not None:
        return design
    predictor = Predictor.build(plant, disturbance, n1, n2, nu)
    if not all(np.isfinite(m).all() for m in (predictor.g, predictor.state_rows, predictor.held_input)):
        raise ValueError(f"plant: its prediction over k = {n1}..{n2} overflows (inf/NaN entries in G): "
                         f"rescale the plant (a, b, c, d) or lower n2")
    if robust_via == "penalty":
        weight = matched_weight(plant, n1, n2, nu, robust=strength, weight=weight, alpha=alpha, error=error)
        strength = 0.0
    robust_g = robustify(predictor.g, strength)
    g_used = robust_g.g
    if weight == 0.0 and np.linalg.matrix_rank(g_used) < nu:
        raise ValueError(
            f"nu = {nu} moves are not all seen by the predicted outputs k = {n1}..{n2} "
            f"(G has rank {np.linalg.matrix_rank(g_used)}): lower nu, raise n2, or set weight > 0"
        )
    hessian = g_used.T @ g_used + weight * np.eye(nu)
    gain = np.linalg.solve(hessian, g_used.T)  # (GᵀG + λI)⁻¹ Gᵀ
    design = Design(weight, predictor, robust_g, hessian,
                    linear_maps(plant, disturbance, predictor, alpha, n2, gain, g_used, reference_from_state))
    for array in (*vars(predictor).values(), *vars(robust_g).values(), hessian, *vars(design.maps).values()):
        if isinstance(array, np.ndarray):
            array.flags.writeable = False  # shared by every controller of this design
    DESIGNS[key] = design
    return design
