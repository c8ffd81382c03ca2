"""`lqr`: infinite-horizon discrete LQR on the cart-table model, both horizontal axes.

The cart-table model (Kajita, Kanehiro, Kaneko, Fujiwara, Harada, Yokoi,
Hirukawa, "Biped walking pattern generation by using preview control of
zero-moment point", ICRA 2003; :func:`poise.models.cart_table_model`),
sampled with a zero-order hold at Ts: state x = [c, ċ], input the CoM
acceleration u = c̈, output the ZMP p = c − (z_c/g)·u,

.. math::

    x_{k+1} = A x_k + B u_k, \\qquad p_k = C x_k + D u_k.

In the error e = x − [c_ref, 0] from the CoM at rest (whose ZMP, p_ref = c_ref,
is the set point, as for the ZMP and DCM controllers), the cost

.. math::

    J = \\sum_k Q\\,(p_k - p_{ref})^2 + q_c\\,(c_k - c_{ref})^2 + R\\,u_k^2
      = \\sum_k e_k^T Q_x e_k + 2 e_k^T N u_k + \\tilde R u_k^2,

with Q_x = Q CᵀC + q_c·diag(1, 0), N = Q Cᵀ D, R̃ = R + Q D², is minimised by
u = −K e, K = (R̃ + BᵀPB)⁻¹(BᵀPA + Nᵀ), P the stabilising solution of the
discrete algebraic Riccati equation (DARE)

.. math::

    P = A^T P A + Q_x - (A^T P B + N)(\\tilde R + B^T P B)^{-1}(B^T P A + N^T),

found once, at reset, by iterating the Riccati recursion from P = Q_x until it
stops changing (numpy only). The acceleration is then clipped so that the ZMP
it makes stays in the support polygon's bounding box less a margin, the
seed's equation 14: c̈ ∈ [(c − p_max)·g/z_c, (c − p_min)·g/z_c]. As in the ZMP
controller, it moves the CoM plan (:class:`poise.control.plan.ReferencePlan`),
with its velocity and acceleration in the reference; the pelvis makes the
plan's step at its standing height and the torso is held upright. No QP is solved (the
clipping interval is never empty): no sample is ever ``qp_infeasible``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.control.base import Stabilizer
from poise.physics import GRAVITY_M_S2
from poise.types import BodyReference, RobotInfo, RobotState
from poise.control.plan import ReferencePlan
from poise.models import cart_table_model

FloatArray = NDArray[np.float64]


class RiccatiNotConverged(RuntimeError):
    """The Riccati recursion did not settle within its iteration budget."""


def discrete_lqr(a: FloatArray, b: FloatArray, q: FloatArray, r: float, n: FloatArray | None = None, *,
                 tolerance: float = 1e-12, max_iterations: int = 100_000) -> tuple[FloatArray, FloatArray, int]:
    """The infinite-horizon discrete LQR of x⁺ = a x + b u with stage cost xᵀqx + 2xᵀn u + r u², one input.

    Iterates P ← aᵀPa + q − (aᵀPb + n)(r + bᵀPb)⁻¹(bᵀPa + nᵀ) from P = q until
    the largest change is at most ``tolerance`` times the largest entry of P.

    Args:
        a: (n_x, n_x) transition matrix.
        b: (n_x,) input vector.
        q: (n_x, n_x) state weight (symmetric, q − n nᵀ/r ⪰ 0).
        r: input weight (> 0).
        n: (n_x,) state-input cross weight (default zero).
        tolerance: relative convergence threshold.
        max_iterations: iteration budget.

    Returns:
        (P, K, iterations): the DARE solution, the gain of u = −K x ((n_x,)),
        and the iterations it took.

    Raises:
        RiccatiNotConverged: if P still changes after ``max_iterations``.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float).reshape(-1, 1)
    q = np.asarray(q, dtype=float)
    n = np.zeros((a.shape[0], 1)) if n is None else np.asarray(n, dtype=float).reshape(-1, 1)
    p = q.copy()
    for iteration in range(1, max_iterations + 1):
        cross = a.T @ p @ b + n
        new = a.T @ p @ a + q - cross @ cross.T / (r + (b.T @ p @ b).item())
        new = 0.5 * (new + new.T)
        change = float(np.abs(new - p).max())
        p = new
        if change <= tolerance * float(np.abs(p).max()):
            gain = (b.T @ p @ a + n.T) / (r + (b.T @ p @ b).item())
            return p, gain.ravel(), iteration
    raise RiccatiNotConverged(f"Riccati recursion still changing by {change:.3g} after {max_iterations} iterations")


@dataclass(frozen=True)
class LqrParams:
    """Settings of the LQR stabilizer (one set for every scenario).

    Attributes:
        zmp_weight: Q on (p − p_ref)² (1/m²), the quantity to regulate; the scale.
        com_weight: q_c on (c − c_ref)² (1/m²): 5 Q, so that the CoM itself
            is regulated and not only its ZMP. With q_c = 0.01 Q (and R → 0) the
            poles approach the cheap-control limit, a double pole at −ω (the
            mirror image of the ZMP output's unstable zero, where the DCM law
            with k_ξ = 1 puts them; −4.4 ± 0.5j s⁻¹ on COMAN), and, measured
            on COMAN, after the paper's push the CoM stayed near the toes
            (12.7 cm ahead) for a second and settled in 2.88 s; 19 of the
            no-harm study's 104 impulsive pushes settled more than 0.05 s
            after the open loop's. q_c = 5 Q puts them at −5.8 ± 3.8j: the
            paper's push settles in 1.38 s (with the 0.1 s plan below), none
            of the 104 later than the open loop, with no harm. With the
            0.25 s plan, 1, 3, 5 and 10 Q settled the paper's push in 1.96,
            1.60, 1.47 and 1.34 s; 10 Q fell under 450 N forward-left at the
            pelvis, which the standing posture survives.
        input_weight: R on c̈² (s⁴/m²): a 1 m/s² acceleration costs as much as a
            1 cm ZMP error. The acceleration's own ZMP term (z_c/g ≈ 5 cm per
            m/s²) weighs it 25 times more (Q·(z_c/g)² ≈ 2.5e-3), so R only
            regularises (R = 1e-3, with q_c = 0.01 Q, fell under the paper's push).
        margin_m: the ZMP is kept this far inside the polygon's bounding box
            (0, as the ZMP controller).
        reference_time_constant_s: τ of the CoM plan (:mod:`poise.control.plan`); 0.1 s,
            as the ZMP and DCM controllers'. Measured on COMAN with q_c = 5 Q: with
            0.25 s, stiff joints (the paper's assumption) fell under neck pushes the
            standing posture stands (60 and 120 N forward, 90 N backward and on the
            diagonals: the rigid body's rocking on its feet grew); with 0.1 s they
            stand them and settle in 0.2–0.9 s, and the series-elastic COMAN still
            stands 450 N forward-left and 200 N backward at the pelvis (with
            q_c = 0.01 Q, 0.1 s had fallen under that backward push).
        max_com_lead_m: the plan's anti-windup bound (m).
        saturated_time_constant_s: τ of the CoM plan while the ankles are
            saturated, 0.5 s, as :class:`~poise.control.dcm.DcmParams`'s (measured
            the same way: the LQR fell under the same 200 N backward pelvis push
            with τ throughout, and stands it with this).
        tolerance: relative convergence threshold of the Riccati recursion.
        max_iterations: its budget (it takes ~10³ at Ts = 5 ms: P converges as
            λ^{2k}, |λ| = e^{−4.4·Ts} ≈ 0.978).
    """

    zmp_weight: float = 1.0
    com_weight: float = 5.0
    input_weight: float = 1e-4
    margin_m: float = 0.0
    reference_time_constant_s: float = 0.1
    max_com_lead_m: float = 0.02
    saturated_time_constant_s: float | None = 0.5
    tolerance: float = 1e-12
    max_iterations: int = 100_000


class LqrStabilizer(Stabilizer):
    """Discrete LQR of the ZMP on the cart-table model, the acceleration clipped to keep the ZMP inside.

    After reset, ``riccati`` (P, 2 × 2), ``gain`` (K, (2,)) and ``iterations``
    describe the solution; after each step, ``zmp_command_m`` holds the ZMP
    the applied accelerations make, (2,).
    """

    name = "lqr"

    def __init__(self, params: LqrParams | None = None) -> None:
        super().__init__()
        self.params = params or LqrParams()

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        p = self.params
        self.model = model = cart_table_model(info.com_height_m, info.ts)
        c, d = model.c, float(model.d)
        self.state_weight = p.zmp_weight * np.outer(c, c) + p.com_weight * np.diag([1.0, 0.0])
        self.cross_weight = p.zmp_weight * c * d
        self.input_weight = p.input_weight + p.zmp_weight * d * d
        self.riccati, self.gain, self.iterations = discrete_lqr(
            model.a, model.b, self.state_weight, self.input_weight, self.cross_weight,
            tolerance=p.tolerance, max_iterations=p.max_iterations)
        self._g_over_z = GRAVITY_M_S2 / info.com_height_m
        self.com_plan = ReferencePlan(p.reference_time_constant_s, info.ts, p.max_com_lead_m, p.saturated_time_constant_s)
        self.target = state.com_m[:2].copy()
        self.zmp_command_m = self.target.copy()

    def _step(self, state: RobotState) -> BodyReference:
        com, velocity = state.com_m[:2], state.com_velocity_m_s[:2]
        k0, k1 = float(self.gain[0]), float(self.gain[1])
        acceleration = -k0 * (com - self.target) - k1 * velocity
        bounds = self.zmp_box(self.params.margin_m)
        # Equation 14: p = c − (z_c/g)·c̈ ∈ [p_min, p_max].
        acceleration = np.minimum(np.maximum(acceleration, (com - bounds[1]) * self._g_over_z),
                                  (com - bounds[0]) * self._g_over_z)
        self.zmp_command_m = com - acceleration / self._g_over_z
        return self.com_reference(state, acceleration)
