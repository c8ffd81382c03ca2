"""The constrained EPSAC step as a small dense QP, solved with DAQP.

Over the moves U (length Nu):

.. math::

    \\min_U \\tfrac12 U^T H U + f^T U
    \\quad\\text{s.t.}\\quad U_{lo} \\le U \\le U_{hi},\\;
    Y_{lo} \\le A U \\le Y_{hi},

with H = G_cᵀG_c + λI, f = −G_cᵀ(R − Ȳ) (the paper's cost (8) halved, with the
robust G_c when the extension is on) and A = G, the nominal prediction.
H and A do not change between samples, so two DAQP workspaces are set up
once and only f and the bounds are updated: one with every bound hard, and
one with the output bounds soft, used when the hard problem is infeasible
(the push is larger than any admissible input can absorb). The soft problem
keeps the input bounds and minimises the output-bound violation, which
saturates the input in the direction that helps most.

Rows of A that are zero, or negligible next to the others (outputs no move can change, such as the current
output of a plant without feedthrough when N1 = 0) are left out of the
solver; if their bound is already violated the sample is infeasible. A
solution DAQP calls optimal is checked against every output bound: a row
scarcely larger than negligible (found by the property tests: a feedthrough
of 1e-12 against a bound it could only meet with an input of 1e11) can pass
DAQP's tolerance while the bound is missed by far, and then the sample is
infeasible too.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import daqp
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: DAQP's exit flags (https://darnstrom.github.io/daqp/): 1 optimal, 2 optimal
#: with soft constraints violated; the others (−1 infeasible, −4 iteration
#: limit, …) send the sample to the soft problem.
_DAQP_OPTIMAL = 1
_DAQP_SOFT_OPTIMAL = 2
_SOFT = 8
_PRIMAL_TOL = 1e-9
#: A row of A this much smaller than the largest is one no move can change.
_NEGLIGIBLE = 1e-12


class QpStatus(str, Enum):
    """How a step's moves were obtained."""

    UNCONSTRAINED = "unconstrained"  #: the closed-form optimum, no bound active
    CONSTRAINED = "constrained"  #: the QP, some bound active
    INFEASIBLE = "infeasible"  #: no input found that meets the output bounds; soft fallback


@dataclass(frozen=True)
class QpSolution:
    """Moves U and how they were found."""

    moves: FloatArray
    status: QpStatus


class HorizonQP:
    """Two reusable DAQP workspaces for one (H, A) pair."""

    def __init__(self, hessian: FloatArray, constraint_matrix: FloatArray) -> None:
        """Set up the workspaces.

        Args:
            hessian: H, (Nu, Nu), positive definite.
            constraint_matrix: A, (rows, Nu): the output rows.
        """
        nu = hessian.shape[0]
        row_size = np.abs(constraint_matrix).max(axis=1, initial=0.0)
        controllable = row_size > _NEGLIGIBLE * row_size.max(initial=0.0)
        # Bound positions (inputs first, then output rows) the solver sees, and those it cannot act on.
        self._kept = np.concatenate((np.arange(nu), nu + np.flatnonzero(controllable)))
        self._fixed = nu + np.flatnonzero(~controllable)
        rows = int(controllable.sum())
        self._nu = nu
        self._hessian = np.ascontiguousarray(hessian)
        self._a = np.ascontiguousarray(constraint_matrix[controllable])
        zeros = np.zeros(nu)
        big = np.full(nu + rows, 1e30)
        self._hard = daqp.Model()
        # Bounds are metres and m/s²: hold them to a nanometre rather than DAQP's default 1e-6.
        self._hard.settings = {"primal_tol": _PRIMAL_TOL}
        self._hard.setup(self._hessian, zeros, self._a, big, -big, np.zeros(nu + rows, dtype=np.int32))
        soft_sense = np.zeros(nu + rows, dtype=np.int32)
        soft_sense[nu:] = _SOFT
        self._soft = daqp.Model()
        self._soft.settings = {"primal_tol": _PRIMAL_TOL}
        self._soft.setup(self._hessian, zeros, self._a, big, -big, soft_sense)

    def solve(self, linear: FloatArray, upper: FloatArray, lower: FloatArray) -> QpSolution:
        """Solve with the cost vector f and the bounds [U_hi; Y_hi], [U_lo; Y_lo].

        Infinite bounds are passed to DAQP as ±1e30.
        """
        fixed_violated = False
        if self._fixed.size:
            fixed_violated = bool((upper[self._fixed] < 0.0).any() or (lower[self._fixed] > 0.0).any())
            upper, lower = upper[self._kept], lower[self._kept]
        upper = np.minimum(upper, 1e30)
        lower = np.maximum(lower, -1e30)
        self._hard.update(f=linear, bupper=upper, blower=lower)
        moves, _, flag, _ = self._hard.solve()
        if flag == _DAQP_OPTIMAL and self._meets_output_bounds(moves, lower, upper):
            status = QpStatus.INFEASIBLE if fixed_violated else QpStatus.CONSTRAINED
            return QpSolution(self._within_input_bounds(moves, lower, upper), status)
        self._soft.update(f=linear, bupper=upper, blower=lower)
        moves, _, flag, _ = self._soft.solve()
        if flag not in (_DAQP_OPTIMAL, _DAQP_SOFT_OPTIMAL):
            # Numerically hopeless (DAQP's iteration limit or cycling on an
            # ill-conditioned horizon): the closed-form optimum, held to the input bounds.
            moves = np.linalg.solve(self._hessian, -linear)
        return QpSolution(self._within_input_bounds(moves, lower, upper), QpStatus.INFEASIBLE)

    def _meets_output_bounds(self, moves: FloatArray, lower: FloatArray, upper: FloatArray) -> bool:
        """Whether A·U is within the output bounds, to the solver's tolerance scaled by each row."""
        outputs = self._a @ moves
        slack = _PRIMAL_TOL * (1.0 + np.abs(self._a).sum(axis=1) * (1.0 + np.abs(moves).max(initial=0.0)))
        nu = self._nu
        return bool(np.all(outputs <= upper[nu:] + slack) and np.all(outputs >= lower[nu:] - slack))

    def _within_input_bounds(self, moves: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
        """The solver's moves with its tolerance-sized excursions (~1e-8) past the
        input bounds removed: those bounds are actuator limits and hold exactly."""
        return np.minimum(np.maximum(moves, lower[: self._nu]), upper[: self._nu])
