"""Distributing the contact wrench between the two feet, within what feet can do.

The floating base's six equations of motion fix the sum of the two soles'
wrenches, not how they share it. poise picks the wrenches w = [F_l, τ_l, F_r, τ_r]
(world axes, at the sole sites) of least weighted norm Σ‖F_i‖² + ‖τ_i/ℓ‖²
subject to

- the base equations J_base^T w = g_base (equalities);
- each foot pushing, F_z ≥ 0;
- friction, |F_x|, |F_y| ≤ μ F_z (a pyramid inside the floor's cone);
- each foot's centre of pressure inside its sole: x_lo F_z ≤ −τ_y ≤ x_hi F_z
  and y_lo F_z ≤ τ_x ≤ y_hi F_z;

a 12-variable QP solved with DAQP. Without the last two, a plain least norm
asked one foot to pull on the floor under a sideways lean, and the servos
lifted it. When no distribution meets every bound (the commanded motion
needs a ZMP outside the feet), the inequalities are softened and the sample
is flagged.
"""

from __future__ import annotations

from dataclasses import dataclass

import daqp
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

_EQUALITY = 5
_SOFT = 8


@dataclass(frozen=True)
class WrenchLimits:
    """The feet's limits.

    Attributes:
        friction: μ of the friction pyramid; 0.7 stays inside the floor's 1.0
            with a margin for the pyramid's corners.
        torque_length_m: ℓ of the cost; 5 cm (half a sole's width) weighs an
            ankle torque like its force at that lever arm.
    """

    friction: float = 0.7
    torque_length_m: float = 0.05


class WrenchDistributor:
    """Solves the distribution QP for two feet with given sole rectangles.

    Args:
        sole_x_m, sole_y_m: each sole's extent about its sole site (m), in its own frame,
            which poise takes as aligned with the world (feet flat, facing +x).
        limits: friction and the torque weight.
    """

    def __init__(self, sole_x_m: tuple[float, float], sole_y_m: tuple[float, float],
                 limits: WrenchLimits | None = None) -> None:
        self.limits = limits or WrenchLimits()
        mu = self.limits.friction
        (x_lo, x_hi), (y_lo, y_hi) = sole_x_m, sole_y_m
        # One foot's rows on [Fx, Fy, Fz, τx, τy, τz], all "≤ 0".
        foot = np.array([
            [0, 0, -1, 0, 0, 0],          # Fz ≥ 0
            [1, 0, -mu, 0, 0, 0],         # Fx ≤ μ Fz
            [-1, 0, -mu, 0, 0, 0],        # −Fx ≤ μ Fz
            [0, 1, -mu, 0, 0, 0],
            [0, -1, -mu, 0, 0, 0],
            [0, 0, x_lo, 0, 1, 0],        # x_lo Fz ≤ −τy
            [0, 0, -x_hi, 0, -1, 0],      # −τy ≤ x_hi Fz
            [0, 0, y_lo, -1, 0, 0],       # y_lo Fz ≤ τx
            [0, 0, -y_hi, 1, 0, 0],       # τx ≤ y_hi Fz
        ], dtype=float)
        rows = foot.shape[0]
        self._inequalities = np.zeros((2 * rows, 12))
        self._inequalities[:rows, :6] = foot
        self._inequalities[rows:, 6:] = foot
        weight = np.tile(np.r_[np.ones(3), np.full(3, 1.0 / self.limits.torque_length_m**2)], 2)
        self._hessian = np.diag(weight)
        self._rows = 2 * rows
        # The QP's arrays, built once: each solve writes the six base rows (the equalities) only.
        self._a = np.vstack((np.zeros((6, 12)), self._inequalities))
        self._upper = np.zeros(6 + self._rows)
        self._lower = np.concatenate((np.zeros(6), np.full(self._rows, -1e30)))
        self._sense = np.zeros(6 + self._rows, dtype=np.int32)
        self._sense[:6] = _EQUALITY
        self._f = np.zeros(12)
        self.infeasible = False

    def solve(self, base_jacobian_t: FloatArray, base_forces: FloatArray) -> FloatArray:
        """Wrenches (12,) with base_jacobian_t @ w = base_forces (the six base rows).

        Args:
            base_jacobian_t: (6, 12) the base columns of the soles' Jacobians, transposed.
            base_forces: (6,) the generalised forces the contacts must supply on the base.
        """
        a, upper, lower, sense, f = self._a, self._upper, self._lower, self._sense, self._f
        a[:6] = base_jacobian_t
        upper[:6] = base_forces
        lower[:6] = base_forces
        sense[6:] = 0
        w, _, flag, _ = daqp.solve(self._hessian, f, a, upper, lower, sense)
        self.infeasible = flag != 1
        if self.infeasible:
            sense[6:] = _SOFT
            w, _, flag, _ = daqp.solve(self._hessian, f, a, upper, lower, sense)
            if flag not in (1, 2):  # numerically hopeless: the unconstrained least norm
                w = np.linalg.lstsq(base_jacobian_t @ np.diag(self._hessian.diagonal() ** -0.5),
                                    base_forces, rcond=None)[0] * self._hessian.diagonal() ** -0.5
        return np.asarray(w, dtype=float)
