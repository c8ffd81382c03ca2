"""The constrained EPSAC step as a small dense QP, solved with DAQP.

Over the moves U (length Nu), with e = R − Ȳ the error the unconstrained law sees:

.. math::

    \\min_U \\tfrac12 U^T H U + f^T U
    \\quad\\text{s.t.}\\quad U_{lo} - u(t-1) \\le U \\le U_{hi} - u(t-1),\\;
    Y_{lo} - \\bar Y \\le A U \\le Y_{hi} - \\bar Y,

with H = G_cᵀG_c + λI, f = −G_cᵀ e (the paper's cost (8) halved, with the
robust G_c when the extension is on) and A = G, the nominal prediction.
H, G_c and A do not change between samples, so two DAQP workspaces are set up
once and only f and the bounds are updated: one with every bound hard, and
one with the output bounds soft, used when the hard problem is infeasible
(the push is larger than any admissible input can absorb). The soft problem
keeps the input bounds and minimises the output-bound violation, which
saturates the input in the direction that helps most.

The bounds the solver sees move every sample with the base (the output rows'
by Ȳ, the inputs' by u(t−1)), so they cannot be set up once per set of
bounds either. A sample writes f and the shifted bounds into arrays allocated once and hands
DAQP those same arrays. DAQP's own solve, warm-started from the last active
set, takes ~0.2 µs at Nu = 3, N2 = 20 and its Python interface ~4 µs; the
rest is NumPy calls on small arrays (0.3–1 µs each), so their number is what
this module keeps low.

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
#: What DAQP is given for an infinite bound.
_INFINITE = 1e30


class QpStatus(str, Enum):
    """How a step's moves were obtained."""

    UNCONSTRAINED = "unconstrained"  #: the closed-form optimum, no bound active
    CONSTRAINED = "constrained"  #: the QP, some bound active
    INFEASIBLE = "infeasible"  #: no input found that meets the output bounds; soft fallback


class HorizonQP:
    """Two reusable DAQP workspaces for one (H, G_c, A), and the arrays a sample fills for them."""

    def __init__(self, hessian: FloatArray, cost_rows: FloatArray, constraint_matrix: FloatArray) -> None:
        """Set up the workspaces.

        Args:
            hessian: H, (Nu, Nu), positive definite.
            cost_rows: G_c, (rows, Nu): f = −G_cᵀ e.
            constraint_matrix: A, (rows, Nu): the output rows.
        """
        nu = hessian.shape[0]
        row_size = np.abs(constraint_matrix).max(axis=1, initial=0.0)
        controllable = row_size > _NEGLIGIBLE * row_size.max(initial=0.0)
        # Bound positions (inputs first, then output rows) the solver sees, and those it cannot act on.
        self._kept = np.concatenate((np.arange(nu), nu + np.flatnonzero(controllable)))
        self._fixed = nu + np.flatnonzero(~controllable)
        rows = int(controllable.sum())
        self._hessian = np.array(hessian, order="C")  # its own: DAQP keeps a writable view of it
        self._cost_map = (-cost_rows).T  # −G_cᵀ, laid out as G_cᵀ is (the same products, negated)
        self._a = np.ascontiguousarray(constraint_matrix[controllable])
        self._row_weight = np.abs(self._a).sum(axis=1)  # Σ_j |A_ij|, the scale of row i's tolerance
        self._least_slack = _PRIMAL_TOL * (1.0 + self._row_weight)  # the tolerance at U = 0, its smallest
        # The bounds DAQP sees, [U_hi; Y_hi] − offset clipped to ±1e30, rewritten in place every sample.
        self._upper, self._lower, self._slack = np.empty(nu + rows), np.empty(nu + rows), np.empty(rows)
        self._upper_inputs, self._upper_outputs = self._upper[:nu], self._upper[nu:]
        self._lower_inputs, self._lower_outputs = self._lower[:nu], self._lower[nu:]
        zeros = np.zeros(nu)
        big = np.full(nu + rows, _INFINITE)
        soft_sense = np.zeros(nu + rows, dtype=np.int32)
        soft_sense[nu:] = _SOFT
        self._hard, self._soft = daqp.Model(), daqp.Model()
        for model, sense in ((self._hard, np.zeros(nu + rows, dtype=np.int32)), (self._soft, soft_sense)):
            # Bounds are metres and m/s²: hold them to a nanometre rather than DAQP's default 1e-6.
            model.settings = {"primal_tol": _PRIMAL_TOL}
            model.setup(self._hessian, zeros, self._a, big, -big, sense)

    def solve(self, error: FloatArray, lower: FloatArray, upper: FloatArray,
              offset: FloatArray) -> tuple[FloatArray, QpStatus]:
        """The moves for the error e = R − Ȳ and the bounds [U_lo; Y_lo] ≤ [u(t−1) + U; Ȳ + A U] ≤ [U_hi; Y_hi].

        Args:
            error: e over the rows.
            lower, upper: the bounds on the inputs then the output rows (±inf: none).
            offset: [u(t−1), …, u(t−1); Ȳ], what the moves add to.

        Returns:
            The moves U and how they were found (constrained, or infeasible: the soft problem's).
        """
        linear = self._cost_map.dot(error)
        fixed_violated = False
        if self._fixed.size:
            fixed = self._fixed
            fixed_violated = bool(np.count_nonzero(upper[fixed] - offset[fixed] < 0.0)
                                  or np.count_nonzero(lower[fixed] - offset[fixed] > 0.0))
            kept = self._kept
            upper, lower, offset = upper[kept], lower[kept], offset[kept]
        bupper, blower = self._upper, self._lower
        np.minimum(np.subtract(upper, offset, out=bupper), _INFINITE, out=bupper)
        np.maximum(np.subtract(lower, offset, out=blower), -_INFINITE, out=blower)
        self._hard.update(f=linear, bupper=bupper, blower=blower)
        moves, _, flag, _ = self._hard.solve()
        if flag == _DAQP_OPTIMAL and self._meets_output_bounds(moves):
            status = QpStatus.INFEASIBLE if fixed_violated else QpStatus.CONSTRAINED
        else:
            status = QpStatus.INFEASIBLE
            self._soft.update(f=linear, bupper=bupper, blower=blower)
            moves, _, flag, _ = self._soft.solve()
            if flag not in (_DAQP_OPTIMAL, _DAQP_SOFT_OPTIMAL):
                # Numerically hopeless (DAQP's iteration limit or cycling on an
                # ill-conditioned horizon): the closed-form optimum, held to the input bounds.
                moves = np.linalg.solve(self._hessian, -linear)
        # The solver's tolerance-sized excursions (~1e-8) past the input bounds
        # are removed: those bounds are actuator limits and hold exactly.
        np.maximum(moves, self._lower_inputs, out=moves)
        return np.minimum(moves, self._upper_inputs, out=moves), status

    def _meets_output_bounds(self, moves: FloatArray) -> bool:
        """Whether A·U is within the output bounds, to a tolerance s_i = 1e-9·(1 + Σ_j |A_ij|·(1 + max|U|)) on row i.

        The test against the smallest tolerance, at U = 0, is tried first: it
        is one computed once, and (rounding being monotone) no larger than
        s_i, so where it passes the full test passes too.
        """
        outputs = self._a.dot(moves)
        if self._within(outputs, self._least_slack):
            return True
        slack = np.multiply(self._row_weight, 1.0 + max(map(abs, moves.tolist())), out=self._slack)
        slack += 1.0
        slack *= _PRIMAL_TOL
        return self._within(outputs, slack)

    def _within(self, outputs: FloatArray, slack: FloatArray) -> bool:
        """Y_lo − Ȳ − slack ≤ outputs ≤ Y_hi − Ȳ + slack on every row (False for a NaN)."""
        rows = outputs.size
        return (np.count_nonzero(outputs <= np.add(self._upper_outputs, slack)) == rows
                and np.count_nonzero(outputs >= np.subtract(self._lower_outputs, slack)) == rows)
