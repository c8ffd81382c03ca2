"""One EPSAC sample as linear maps on z = [y, w, u(t−1), x(t), history(t−1), d̂], and what a step computed.

Between two samples everything the law computes (the mismatch n(t), the
history's update, the base response Ȳ, the reference R and the unconstrained
moves U*) is linear in z, so :func:`linear_maps` folds it into matrices once,
when the controller is built (:class:`poise.epsac.controller.Epsac`), and a
sample is a few matrix-vector products. The reference trajectory is

.. math::

    r(t+k|t) = \\alpha^k y(t) + \\sum_{m=1}^{k} \\alpha^{k-m} (1-\\alpha)\\, w(t+m)

over the rows k = N1 … N2. :class:`EpsacStep` keeps a sample's z and
evaluates the vectors a caller inspects only when asked for them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.epsac.disturbance import DisturbanceModel
from poise.epsac.model import LinearModel
from poise.epsac.predictor import Predictor
from poise.epsac.qp import QpStatus

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class LinearMaps:
    """Everything a sample computes is linear in z = [y, w, u(t−1), x(t), history(t−1), d̂].

    Attributes:
        mismatch: n(t) = mismatch @ z.
        history: history(t) = history @ z.
        y_base: Ȳ = y_base @ z.
        reference: R = reference @ z (constant set point w).
        moves: unconstrained U* = moves @ z.
        bounded: the bounded quantities at the unconstrained optimum,
            [u(t) … u(t+Nu−1); Ȳ + G U*] = bounded @ z (nominal G).
        moves_from_w, ref_from_w, bounded_from_w: what a set-point
            trajectory w(t+1 … t+N2) adds to U*, R and the bounded quantities.
        g_used: G_used.
        g: the nominal G.
    """

    mismatch: FloatArray
    history: FloatArray
    y_base: FloatArray
    reference: FloatArray
    moves: FloatArray
    bounded: FloatArray
    moves_from_w: FloatArray
    ref_from_w: FloatArray
    bounded_from_w: FloatArray
    g_used: FloatArray
    g: FloatArray


def linear_maps(plant: LinearModel, disturbance: DisturbanceModel, predictor: Predictor, alpha: float, n2: int,
                gain: FloatArray, g_used: FloatArray, reference_from_state: float = 0.0) -> LinearMaps:
    """Fold the mismatch, the history update, Ȳ, R and U* into matrices on z.

    Args:
        plant, disturbance, predictor: the controller's model, its C/D model and its prediction rows.
        alpha: the reference smoothing α.
        n2: the last prediction step N2 (a set-point trajectory has N2 entries).
        gain: (G_usedᵀG_used + λI)⁻¹ G_usedᵀ, the unconstrained law.
        g_used: G_used, the G of the law (the robust G_c or the nominal G).
        reference_from_state: the share s of r(t|t) taken from the state's output:
            r(t|t) = (1 − s)·y(t) + s·C x(t) (see :class:`poise.epsac.Epsac`).
    """
    nx, nh = plant.order, disturbance.history_size
    size = 4 + nx + nh
    y_col, w_col, u_col, x_cols, h_cols, d_col = 0, 1, 2, slice(3, 3 + nx), slice(3 + nx, size - 1), size - 1
    mismatch = np.zeros(size)
    mismatch[y_col], mismatch[u_col], mismatch[x_cols] = 1.0, -plant.d, -plant.c
    transition, innovation = disturbance.update_matrices()
    history = np.outer(innovation, mismatch)
    history[:, h_cols] += transition
    y_base = predictor.noise_rows @ history
    y_base[:, x_cols] += predictor.state_rows
    y_base[:, u_col] += predictor.held_input
    y_base[:, d_col] += predictor.held_input - plant.d  # d̂ held, through the state only
    # r(t+k|t) = α^k r(t|t) + Σ_{m=1..k} α^(k−m) (1−α) w(t+m), rows k = N1 … N2; r(t|t) = (1 − s) y(t) + s C x(t).
    steps = predictor.steps
    from_y = alpha ** steps.astype(float)
    reference = np.zeros((steps.size, size))
    reference[:, y_col] = (1.0 - reference_from_state) * from_y
    reference[:, x_cols] = reference_from_state * np.outer(from_y, plant.c)
    reference[:, w_col] = 1.0 - from_y
    lags = steps[:, None] - np.arange(1, n2 + 1)[None, :]
    ref_from_w = np.where(lags >= 0, (1.0 - alpha) * alpha ** np.maximum(lags, 0), 0.0)
    moves = gain @ (reference - y_base)
    inputs = moves.copy()
    inputs[:, u_col] += 1.0
    moves_from_w = gain @ ref_from_w
    return LinearMaps(
        mismatch=mismatch,
        history=history,
        y_base=y_base,
        reference=reference,
        moves=moves,
        bounded=np.vstack((inputs, y_base + predictor.g @ moves)),
        moves_from_w=moves_from_w,
        ref_from_w=ref_from_w,
        bounded_from_w=np.vstack((moves_from_w, predictor.g @ moves_from_w)),
        g_used=g_used,
        g=predictor.g,
    )


class EpsacStep:
    """What one :meth:`~poise.epsac.controller.Epsac.step` computed, for inspection and plotting.

    The vectors are evaluated on first access from the sample's data, so that
    the control loop does not pay for them.

    Attributes:
        u: the input applied now, u(t).
        u_base: the base input u(t−1).
        du: all Nu optimizing moves U*.
        status: unconstrained, constrained or infeasible.
    """

    __slots__ = ("u", "u_base", "du", "status", "_z", "_maps", "_setpoint_term")

    def __init__(
        self,
        u: float,
        u_base: float,
        du: FloatArray,
        status: QpStatus,
        z: FloatArray,
        maps: LinearMaps,
        setpoint_term: FloatArray | None,
    ) -> None:
        self.u, self.u_base, self.du, self.status = u, u_base, du, status
        self._z, self._maps, self._setpoint_term = z, maps, setpoint_term

    @property
    def y_base(self) -> FloatArray:
        """Ȳ, the base response over the rows k = N1 … N2."""
        return self._maps.y_base @ self._z

    @property
    def reference(self) -> FloatArray:
        """R, the reference trajectory over the rows."""
        reference = self._maps.reference @ self._z
        return reference if self._setpoint_term is None else reference + self._setpoint_term

    @property
    def y_pred(self) -> FloatArray:
        """Ȳ + G_used·U*, the predicted outputs."""
        return self.y_base + self._maps.g_used @ self.du

    @property
    def y_model(self) -> FloatArray:
        """Ȳ + G·U*, the nominal prediction: the output bounds hold on it."""
        return self.y_base + self._maps.g @ self.du

    @property
    def mismatch(self) -> float:
        """n(t) = y(t) − (C x(t) + D u(t−1))."""
        return float(self._maps.mismatch @ self._z)
