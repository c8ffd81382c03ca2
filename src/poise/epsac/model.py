"""Discrete single-input single-output linear models, the plants EPSAC predicts.

A :class:`LinearModel` is kept in discrete state-space form

.. math::

    x(t+1) = A_d\\,x(t) + B_d\\,u(t), \\qquad y(t) = C_d\\,x(t) + D_d\\,u(t),

whichever way it was given: continuous matrices are discretised with a
zero-order hold (ZOH), a discrete transfer function in the backward shift
operator :math:`q^{-1}` is realised in observer canonical form. The impulse
response is :math:`h_0 = D_d`, :math:`h_k = C_d A_d^{k-1} B_d` (k ≥ 1) and the
step response :math:`g_k = \\sum_{m \\le k} h_m`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from poise.epsac.validation import as_float_array, as_shape, require_finite, require_monic, require_positive

FloatArray = NDArray[np.float64]


def expm(matrix: FloatArray) -> FloatArray:
    """Matrix exponential by scaling and squaring of a Taylor series.

    The matrix is scaled by 2^-s so that its infinity norm is below 1/2, the
    Taylor series is summed to 18 terms (truncation error below 1e-25 of the
    scaled norm), and the result is squared s times. Enough for the small,
    well-scaled matrices of balance models (2 to 10 states).

    Args:
        matrix: square matrix M.

    Returns:
        exp(M).
    """
    norm = float(np.linalg.norm(matrix, ord=np.inf)) if matrix.size else 0.0
    squarings = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    scaled = matrix / (2.0**squarings)
    result = np.eye(matrix.shape[0])
    term = np.eye(matrix.shape[0])
    for order in range(1, 19):
        term = term @ scaled / order
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A discrete SISO plant in state-space form, sample time ``ts`` seconds.

    Attributes:
        a: state transition matrix A_d, shape (n, n).
        b: input matrix B_d, shape (n,).
        c: output matrix C_d, shape (n,).
        d: feedthrough D_d (output per unit of the input applied at the same sample).
        ts: sample time in seconds.
    """

    a: FloatArray
    b: FloatArray
    c: FloatArray
    d: float
    ts: float

    def __post_init__(self) -> None:
        require_positive("ts", self.ts)
        for name in ("a", "b", "c"):
            object.__setattr__(self, name, as_float_array(name, getattr(self, name)))
        object.__setattr__(self, "d", float(as_shape("d", self.d, ())))
        if self.a.ndim != 2:
            raise ValueError(f"a must be a square matrix (n, n); got shape {self.a.shape}")
        n = self.a.shape[0]
        if self.a.shape != (n, n) or self.b.shape != (n,) or self.c.shape != (n,):
            raise ValueError(
                f"state-space shapes must be a (n, n), b (n,), c (n,); got "
                f"{self.a.shape}, {self.b.shape}, {self.c.shape}"
            )
        for name, value in (("a", self.a), ("b", self.b), ("c", self.c), ("d", self.d)):
            require_finite(name, value)

    @property
    def order(self) -> int:
        """Number of states n."""
        return self.a.shape[0]

    @classmethod
    def from_state_space(
        cls, a: ArrayLike, b: ArrayLike, c: ArrayLike, d: float | ArrayLike, ts: float
    ) -> "LinearModel":
        """Discretise a continuous SISO model ẋ = A x + B u, y = C x + D u with a ZOH.

        Uses exp([[A, B], [0, 0]]·ts) = [[A_d, B_d], [0, 1]].

        Args:
            a: continuous state matrix, (n, n).
            b: continuous input matrix, (n,) or (n, 1).
            c: output matrix, (n,) or (1, n).
            d: feedthrough, a scalar (or a 1 × 1 array).
            ts: sample time in seconds, > 0.
        """
        require_positive("ts", ts)
        a = np.atleast_2d(as_float_array("a", a))
        n = a.shape[0]
        a = as_shape("a", a, (n, n))
        b = as_shape("b", b, (n,))
        c = as_shape("c", c, (n,))
        d_scalar = float(as_shape("d", d, ()))
        augmented = np.zeros((n + 1, n + 1))
        augmented[:n, :n] = a
        augmented[:n, n] = b
        discrete = expm(augmented * ts)
        return cls(a=discrete[:n, :n], b=discrete[:n, n].copy(), c=c, d=d_scalar, ts=float(ts))

    @classmethod
    def from_transfer_function(
        cls, num: Sequence[float], den: Sequence[float], ts: float
    ) -> "LinearModel":
        """Realise y = (num/den)(q⁻¹)·u in observer canonical form.

        Args:
            num: b_0, b_1, …, coefficients of q⁻⁰, q⁻¹, … (b_0 is the feedthrough).
            den: 1, a_1, a_2, …; den[0] must be 1 (monic).
            ts: sample time in seconds, > 0.
        """
        require_positive("ts", ts)
        den_arr = require_monic("den", den)
        num_arr = as_float_array("num", num)
        if num_arr.ndim != 1 or num_arr.size == 0:
            raise ValueError("num must be a non-empty sequence of coefficients of q^-1")
        require_finite("num", num_arr)
        n = max(den_arr.size, num_arr.size) - 1
        a_coef = np.zeros(n + 1)
        a_coef[: den_arr.size] = den_arr
        b_coef = np.zeros(n + 1)
        b_coef[: num_arr.size] = num_arr
        feedthrough = b_coef[0]
        a = np.zeros((n, n))
        if n:
            a[:, 0] = -a_coef[1:]
            a[: n - 1, 1:] = np.eye(n - 1)
        b = b_coef[1:] - a_coef[1:] * feedthrough
        c = np.zeros(n)
        if n:
            c[0] = 1.0
        return cls(a=a, b=b, c=c, d=float(feedthrough), ts=float(ts))

    def impulse_response(self, n: int) -> FloatArray:
        """h_0 … h_{n−1}: output to a unit pulse at sample 0 from rest (h_0 = D_d)."""
        h = np.empty(n)
        if n == 0:
            return h
        h[0] = self.d
        row = self.c.copy()  # C A^(k-1)
        for k in range(1, n):
            h[k] = row @ self.b
            row = row @ self.a
        return h

    def step_response(self, n: int) -> FloatArray:
        """g_0 … g_{n−1}: output to a unit step starting at sample 0 from rest."""
        return np.cumsum(self.impulse_response(n))

    def free_response_matrix(self, steps: Sequence[int]) -> FloatArray:
        """Rows C_d A_d^k for each k in ``steps``: the output at t+k due to the state x(t)."""
        steps = list(steps)
        rows = np.zeros((len(steps), self.order))
        if not steps:
            return rows
        power = np.eye(self.order)
        k_now = 0
        for index in np.argsort(steps):
            while k_now < steps[index]:
                power = power @ self.a
                k_now += 1
            rows[index] = self.c @ power
        return rows

    def simulate(self, u: ArrayLike, x0: ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
        """Brute-force simulation from x0 under the input sequence u.

        Returns:
            (y, x_final): outputs y(0) … y(N−1) with y(k) = C x(k) + D u(k), and x(N).
        """
        u = np.asarray(u, dtype=float)
        x = np.zeros(self.order) if x0 is None else np.asarray(x0, dtype=float).copy()
        y = np.empty(u.size)
        for k, u_k in enumerate(u):
            y[k] = self.c @ x + self.d * u_k
            x = self.a @ x + self.b * u_k
        return y, x
