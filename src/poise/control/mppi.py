"""`mppi`: model-predictive path integral control on the same joint splines and rollouts.

MPPI (Williams et al., "Information-Theoretic Model Predictive Control",
2018) averages the candidates instead of keeping the best one, each weighted
by the exponential of its cost below the cheapest, in units of the
temperature λ:

.. math::

    Q ← \\frac{\\sum_s e^{−(J_s − J_{\\min})/λ} Q_s}{\\sum_s e^{−(J_s − J_{\\min})/λ}}.

λ → 0 is predictive sampling; λ → ∞ the plain mean of the candidates. The
default λ = 1 weighs a candidate that costs one unit more (one scale of one
term of :class:`~poise.control.stand_cost.StandCost`, e.g. 2 cm of capture
point over the whole horizon) by e^{−1}. Everything else is
:class:`~poise.control.sampling.SamplingPlanner`'s, an offline baseline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.control.sampling import SamplingParams, SamplingPlanner

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class MppiParams(SamplingParams):
    """:class:`~poise.control.sampling.SamplingParams` and the temperature.

    Attributes:
        temperature: λ (cost units, > 0).
    """

    temperature: float = 1.0

    def __post_init__(self) -> None:
        super().__post_init__()
        if not self.temperature > 0.0:
            raise ValueError(f"temperature must be > 0; got {self.temperature}")


class Mppi(SamplingPlanner):
    """The candidates' cost-weighted mean becomes the plan.

    Args:
        params: settings (default MppiParams()).
    """

    name = "mppi"

    def __init__(self, params: MppiParams | None = None) -> None:
        super().__init__(params or MppiParams())

    def update(self, candidates: FloatArray, costs: FloatArray) -> FloatArray:
        assert isinstance(self.params, MppiParams)
        weights = np.exp(-(costs - costs.min()) / self.params.temperature)
        return np.tensordot(weights / weights.sum(), candidates, axes=1)
