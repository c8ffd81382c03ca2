"""`predictive-sampling`: the best of a few random joint plans, replanned every few periods.

Predictive sampling (Howell et al., "Predictive Sampling: Real-time Behaviour
Synthesis with MuJoCo", 2022; the default planner of MuJoCo MPC): roll S
candidate plans out on the model, keep the cheapest, the unperturbed nominal
among the candidates so that the plan never gets worse by the model's own
account,

.. math::

    Q ← Q_{s^*}, \\qquad s^* = \\arg\\min_s J_s.

A whole-body baseline: what a user with MuJoCo and no balance theory would
pick instead of the paper's stabilizers. It plans the joints directly from
the estimated state (:class:`~poise.control.sampling.SamplingPlanner`) and is
an *offline baseline* on this project's machine: each plan takes far longer
than a control period, and the simulator waits for it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from poise.control.sampling import SamplingPlanner

FloatArray = NDArray[np.float64]


class PredictiveSampling(SamplingPlanner):
    """The cheapest candidate becomes the plan (ties: the first, the nominal)."""

    name = "predictive-sampling"

    def update(self, candidates: FloatArray, costs: FloatArray) -> FloatArray:
        return candidates[int(np.argmin(costs))].copy()
