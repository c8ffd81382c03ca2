"""`zmp`: the ZMP-based CoM controller (the seed's section III-A), on both horizontal axes.

Each axis is EPSAC on the cart-table model (input the CoM acceleration,
output the ZMP p = c − (z_c/g)·c̈), realigned every period to the estimated
CoM position and velocity, with the ZMP at rest (the standing CoM's ground
projection) as its set point. The QP keeps the predicted ZMP inside the
support polygon over the whole horizon (the seed's equation 14 is that bound
at the current sample). The acceleration it applies moves the CoM plan
(:class:`poise.control.plan.ReferencePlan`); the pelvis makes the plan's
step (the seed: "the CoM is located at the hip x, y axes", with the legs'
share: :meth:`poise.control.base.Stabilizer.pelvis_motion`), at its standing
height, the torso held upright.

Which ZMP is the output (``zmp_feedback``): the seed feeds back the measured
ZMP and lets EPSAC's disturbance model take what the cart-table does not
explain (``"measured"``). Measured on COMAN, that loop does not hold. The multibody ZMP answers a
commanded CoM acceleration more strongly than the cart-table does (stiff
joints, a 2 cm pelvis shift in 0.5 s: 16.2 mm peak against the cart-table's
13.2), the disturbance model reads the excess as a lasting disturbance and
moves the CoM against it, which needs a larger ZMP still: the stiff COMAN fell
from standing in 0.47 s. With series-elastic joints driven by the torque of
the commanded motion (:mod:`poise.robot.servo`) the excess is the joints' own
springs pulling toward the plan; fed back, it toppled the robot under the
73 N pelvis push of Fig. 4. ``"model"`` (the default) predicts the ZMP from the
realigned state and the applied acceleration alone: the push shows in the CoM
state instead.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from poise.control.base import Stabilizer
from poise.types import BodyReference, RobotInfo, RobotState
from poise.control.plan import ReferencePlan
from poise.control.rocking import EdgeRocking
from poise.epsac import DisturbanceModel, Epsac, QpStatus, RobustVia
from poise.models import cart_table_model

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class ZmpParams:
    """Settings of the ZMP controller (one set for every scenario and robot).

    Attributes:
        n1: first prediction step; 0 bounds the current ZMP, which the
            acceleration applied now already moves.
        n2: last prediction step; 100 × 5 ms = 0.5 s sees past 1/ω ≈ 0.22 s,
            the time constant of the ZMP output's unstable zero (the demo's
            cart-table diverges at N2 = 40).
        nu: free moves; 10 gives the QP room to hold the ZMP on a bound.
        alpha: reference smoothing towards the set point.
        robust: strength of the SVD extension. 0: with N1 = 0 and the
            cart-table's feedthrough the documented rule raises every σ to ≈ σ1
            (cond(G_c) ≈ 1), which cuts the first-move gain 5.4× (γ 32.3 → 5.9,
            :mod:`poise.epsac.gain`), as a move penalty λ ≈ 0.017 does; measured
            on COMAN, that made the loop too slow for a push near the ankle's
            capacity (the open loop survived pushes it fell under) and for the
            73 N soft push (docs/robust-extension.md: the λ-matched loop fares the same).
        robust_via: how ``robust`` acts: ``"svd"`` (the extension) or ``"penalty"``
            (the nominal G with the move penalty that gives the same first move,
            :func:`poise.epsac.matched_weight`: the study of docs/robust-extension.md).
        weight: the move penalty λ (the paper's 0).
        cutoff_hz: the output disturbance filter C = 1 − e^{−2π f_c Ts} q⁻¹
            (the seed's 5 Hz), used with ``zmp_feedback = "measured"``.
        margin_m: the ZMP is kept this far inside the polygon's edges. 0: the
            standing posture rocks on the very edge of its feet, and a margin
            cost the controller that much of the foot (1 cm of COMAN's 7 cm
            heel is 14 % of its backward capacity).
        max_acceleration_m_s2: CoM acceleration bound (|c̈| ≤ 0.5 g).
        zmp_feedback: ``"model"`` or ``"measured"`` (see the module docstring).
        reference_time_constant_s: τ of the CoM plan (:mod:`poise.control.plan`);
            0.25 s here, the best of τ ∈ {0, 0.1, 0.25} for the impulse
            capacity at the neck and the pelvis and the soft push before the
            saturated τ below; the shipped loops relax faster with it
            (:data:`ZMP_CONTROLLER`, 0.1 s, which I and NI run too).
        max_com_lead_m: the plan's anti-windup bound (m).
        saturated_time_constant_s: τ of the CoM plan while the ankles are
            saturated (:meth:`~poise.control.base.Stabilizer.ankles_saturated`),
            or None for τ throughout.
        reference_from_state: per axis (x, y), where EPSAC's reference starts
            (:class:`~poise.epsac.Epsac`): the share s of r(t|t) = (1 − s)·y(t) +
            s·c(t) taken from the CoM state rather than from the ZMP y(t) (s = 0,
            the rule of reference/epsac.md). With N1 = 0 and y(t) = c + (−z_c/g)·c̈(t−1)
            (``zmp_feedback = "model"``), s = 0 holds the ZMP where the last
            acceleration put it: u(t) keeps 0.69·(1 − s) of u(t−1), a 13.5 ms lag at
            s = 0, and the lag is also the loop's static stiffness (u = 0.69·u(t−1) +
            K·e holds a CoM error with 3.2 times the gain). Measured on COMAN
            (2026-12-22, the no-harm grids): sagittally, from the CoM (s = 1) the
            stiff joints' heel-to-toe rocking that lag keeps going ends (90 N for
            0.1 s backward at the neck: settled in 0.74 s; from the ZMP ±1.8° at 3 Hz
            to the end), but the ZMP controller and I fall under the paper's soft push
            (73 N held 1 s at the pelvis) and under 200 N for 0.1 s backward at the
            pelvis, which the standing posture stands; with s = 0.5 the rocking ends
            for I and NI (±0.25° for this controller, ±1.9° with s = 0) but the ZMP
            controller still falls under the soft push, NI under 40 N held 2 s forward
            at the neck. Laterally s = 0 made the CoM settle more than 0.05 s after the open
            loop's in 6 of 104 series-elastic pushes, all of them sideways (120 N at the
            neck: 1.00 s against 0.92), s = 0.5 and s = 1 in none; s = 1 lowered the
            largest sideways force held 2 s (neck 35 → 30 N, pelvis 60–70 → 50 N,
            the standing posture's), s = 0.5 by one grid step on one side at the pelvis
            (70 → 60 N); on the G1, s = 0.5 settled later in none of 54 pushes (6 with
            s = 0), with no harm, but held 35 N sideways at the neck (40) and 50 N at
            the pelvis (60; the standing posture's 50). Hence (0, 0.5) here
            (:data:`ZMP_CONTROLLER`), and s = 1 sagittally only while the feet rock
            (``rocking_window_s``).
        rocking_window_s: per axis (x, y), None or the window (s) of
            :class:`~poise.control.rocking.EdgeRocking`: while the measured ZMP shows the
            feet rocking edge to edge along the axis, EPSAC's reference there starts from
            the CoM state (s = 1), and from ``reference_from_state`` again once they do
            not. The rocking the lag above keeps going ends; a push held against one edge
            keeps the loop it needs (measured: :data:`ZMP_CONTROLLER`).
    """

    n1: int = 0
    n2: int = 100
    nu: int = 10
    alpha: float = 0.9
    robust: float = 0.0
    robust_via: RobustVia = "svd"
    weight: float = 0.0
    cutoff_hz: float = 5.0
    margin_m: float = 0.0
    max_acceleration_m_s2: float = 5.0
    zmp_feedback: Literal["model", "measured"] = "model"
    reference_time_constant_s: float = 0.25
    max_com_lead_m: float = 0.02
    saturated_time_constant_s: float | None = None
    reference_from_state: tuple[float, float] = (0.0, 0.0)
    rocking_window_s: tuple[float | None, float | None] = (None, None)


class ZmpAxis:
    """EPSAC for the CoM along one horizontal axis (``axis`` 0: x, sagittal; 1: y, lateral)."""

    def __init__(self, params: ZmpParams, com_height_m: float, ts: float, axis: int = 0) -> None:
        self.params = params
        self.ts = ts
        limit = params.max_acceleration_m_s2
        self.mpc = Epsac(cart_table_model(com_height_m, ts), n1=params.n1, n2=params.n2, nu=params.nu,
                         alpha=params.alpha, robust=params.robust, robust_via=params.robust_via,
                         weight=params.weight, u_min=-limit, u_max=limit,
                         disturbance=DisturbanceModel.lowpass(params.cutoff_hz, ts),
                         reference_from_state=params.reference_from_state[axis])
        self._zmp_bounds: tuple[float, float] | None = None  # the ZMP bounds the EPSAC loop holds
        self.axis = axis

    def reset(self, acceleration: float = 0.0) -> None:
        """Start from rest with this last acceleration."""
        self.mpc.reset(u=acceleration)

    def acceleration(self, com: float, com_velocity: float, zmp: float, zmp_min: float, zmp_max: float,
                     target: float) -> float:
        """The CoM acceleration to apply now (m/s²).

        The ZMP bounds go to the EPSAC loop only when they change (they change
        with the support polygon, not every sample): :meth:`Epsac.set_bounds`.
        """
        if self._zmp_bounds != (zmp_min, zmp_max):
            limit = self.params.max_acceleration_m_s2
            self.mpc.set_bounds(u_min=-limit, u_max=limit, y_min=zmp_min, y_max=zmp_max)
            self._zmp_bounds = (zmp_min, zmp_max)
        return self.mpc.step(zmp, target, state=(com, com_velocity))

    def rocking(self, rocks: bool) -> None:
        """Start the reference from the CoM state while the feet rock edge to edge, else from the set share."""
        share = 1.0 if rocks else self.params.reference_from_state[self.axis]
        if share != self.mpc.reference_from_state:  # most samples: no switch, and no check of the share
            self.mpc.set_reference_from_state(share)

    def model_zmp(self, com: float) -> float:
        """The cart-table's ZMP now, c − (z_c/g)·u(t−1) (m): the output with ``zmp_feedback = "model"``."""
        return com + float(self.mpc.plant.d) * self.mpc.u_last

    @property
    def infeasible(self) -> bool:
        """Whether the last step's QP had no solution inside the bounds."""
        return self.mpc.last is not None and self.mpc.last.status is QpStatus.INFEASIBLE


#: The ZMP controller's own settings: :class:`ZmpParams` with a CoM plan of τ = 0.1 s that
#: relaxes with 0.5 s while the ankles are saturated (as :class:`~poise.control.dcm.DcmParams`'s).
#: Measured on COMAN: with τ = 0.25 s throughout, after a sideways push the standing posture
#: survives the feet rocked from one edge to the other at 4 Hz for 2 s (200 N at the pelvis: the
#: hips commanded ±3 cm, the CoM settled in 1.84 s against the open loop's 0.83 s); with τ = 0.1 s
#: it settles in 0.87 s. With 0.1 s throughout it fell under 200 N backward at the pelvis, which
#: the standing posture survives; relaxing with 0.5 s while saturated it stands (2.15 s). I's and
#: NI's ZMP loops run it too (:mod:`poise.control.integrated`). Measured against it: a plausible
#: gyro spike (1 or 2 rad/s for 50 ms) 0.6 s after the paper's push, near the limit of what the
#: feet hold, now topples it (with 0.25 s it stood both and fell at 3 rad/s; dcm, whose plan
#: is the same, falls at all three, as do I and LQR at 2 rad/s).
#:
#: Sagittally EPSAC's reference starts from the CoM while the feet rock heel to toe (a 0.4 s
#: window). Measured on the no-harm grids (2026-12-22, against the loop from the ZMP throughout):
#: with stiff joints the rigid body's rocking ends (the paper's push: the CoM settles in 1.08 s,
#: 3.44 s before, the feet still rocking ±1.1° at the end), and the ZMP controller's CoM settles
#: more than 0.05 s after the open loop's in 8 of 39 pushes (20), I's and NI's in 5 (16 each),
#: all pushes of 30–90 N the rigid posture takes in 0–0.53 s; no outcome changed, on stiff joints, on
#: series-elastic ones (COMAN) or on the G1, whose runs did not change at all. Sideways too
#: (window 0.4 s on y): the ZMP controller late in 4 of 39 stiff pushes, but I kept rocking
#: heel to toe after 240 N on the neck's forward diagonals (settled 2.6–2.9 s, 1.11 s with the
#: sagittal window alone), where the feet rock on a corner and the ZMP stays a centimetre inside
#: the standing box's heel edge: not shipped.
ZMP_CONTROLLER = ZmpParams(reference_time_constant_s=0.1, saturated_time_constant_s=0.5,
                           reference_from_state=(0.0, 0.5), rocking_window_s=(0.4, None))


class ZmpController(Stabilizer):
    """The seed's ZMP-based CoM controller, x and y."""

    name = "zmp"

    def __init__(self, params: ZmpParams | None = None) -> None:
        super().__init__()
        self.params = params or ZMP_CONTROLLER

    @classmethod
    def with_robust_strength(cls, strength: float, via: RobustVia = "svd") -> "ZmpController":
        """Default parameters but the SVD extension's strength (and how it acts)."""
        return cls(replace(ZMP_CONTROLLER, robust=strength, robust_via=via))

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        self.axes = [ZmpAxis(self.params, info.com_height_m, info.ts, k) for k in range(2)]
        for axis in self.axes:
            axis.reset()
        self.com_plan = ReferencePlan(self.params.reference_time_constant_s, info.ts, self.params.max_com_lead_m,
                                      self.params.saturated_time_constant_s)
        self._measured_zmp = self.params.zmp_feedback == "measured"
        windows = self.params.rocking_window_s
        x_min, y_min, x_max, y_max = self._standing_box()
        self._rocking = None if windows == (None, None) else EdgeRocking((x_min, y_min), (x_max, y_max), windows,
                                                                         info.ts)
        # The ZMP reference is where the robot stands, the CoM's ground projection
        # at rest (reference/epsac.md: "the support-polygon centre (or a ZMP reference)").
        # The centre of COMAN's feet is 3 cm ahead of the ankles: standing there cost
        # 3 cm of forward margin, and the paper's neck push then toppled every variant.
        self.target = state.com_m[:2].copy()

    def com_motion(self, state: RobotState) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(c_ref − c, ċ_ref, c̈) in x and y: the CoM's next step, velocity and acceleration."""
        box = self.zmp_box(self.params.margin_m)
        measured = self._measured_zmp and bool(np.isfinite(state.zmp_m).all())
        acceleration = np.zeros(2)
        if self._rocking is not None:
            for axis, rocks in zip(self.axes, self._rocking.update(state.zmp_m)):
                axis.rocking(rocks)
        for k, axis in enumerate(self.axes):
            com, velocity = float(state.com_m[k]), float(state.com_velocity_m_s[k])
            zmp = float(state.zmp_m[k]) if measured else axis.model_zmp(com)
            acceleration[k] = axis.acceleration(com, velocity, zmp, box[0, k], box[1, k], self.target[k])
        step, velocity = self.com_step(state, acceleration)
        return step, velocity, acceleration

    def qp_infeasible(self) -> bool:
        """Whether either axis's QP had no solution inside its bounds in the last step."""
        return any(axis.infeasible for axis in self.axes)

    def _step(self, state: RobotState) -> BodyReference:
        _, _, acceleration = self.com_motion(state)
        return self.com_reference(state, acceleration)
