"""`dcm`: capture-point (DCM) feedback on the linear inverted pendulum, both horizontal axes.

The LIPM stabilizers of IHMC and mc_rtc (Englsberger, Ott, Albu-Schäffer,
"Three-dimensional bipedal walking control based on divergent component of
motion", IEEE T-RO 31(2), 2015; Caron, Kheddar, Tempier, "Stair climbing
stabilization of the HRP-4 humanoid robot using whole-body admittance
control", ICRA 2019, mc_rtc's LIPM stabilizer) regulate the divergent
component of motion, the capture point

.. math::

    \\xi = c + \\dot c/\\omega, \\qquad \\omega = \\sqrt{g/z_c},

whose dynamics under the LIPM, ξ̇ = ω(ξ − p), are driven by the ZMP p. The
feedback law, for a reference ξ_ref at rest (ξ̇_ref = 0),

.. math::

    p_d = \\xi + k_\\xi\\,(\\xi - \\xi_{ref}),

gives ξ̇ = −k_ξ ω (ξ − ξ_ref): the capture point returns with the time
constant 1/(k_ξ ω), and the stable CoM, ċ = ω(ξ − c), follows it. ξ_ref is the
CoM at reset (the robot at rest). The desired ZMP is saturated to the support
polygon (its bounding box less a margin), which keeps the capture point
recoverable as long as it is inside; the CoM acceleration is the LIPM's

.. math::

    \\ddot c = \\omega^2 (c - p_d),

and, as in the ZMP controller, it moves the CoM plan
(:class:`poise.control.plan.ReferencePlan`), with its velocity and
acceleration in the reference so the compliant servos carry the motion's
torques. The pelvis makes the plan's step at its standing height
(:meth:`poise.control.base.Stabilizer.pelvis_motion`); the torso is held upright. No QP is solved: the saturation is
always feasible, and no sample is ever ``qp_infeasible``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.control.base import Stabilizer
from poise.physics import pendulum_rate
from poise.types import BodyReference, RobotInfo, RobotState
from poise.control.plan import ReferencePlan

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class DcmParams:
    """Settings of the DCM stabilizer (one set for every scenario).

    Attributes:
        dcm_gain: k_ξ (dimensionless). 3 returns the capture point with the
            time constant 1/(3ω) ≈ 75 ms: measured on COMAN against 1 and 2,
            it kept the impulse capacity at least the standing posture's in
            every direction tried (neck and pelvis), where 1 lost up to 11 %
            (with the plan's τ = 0). k_ξ = 1 would return it with the
            time constant 1/ω ≈ 0.22 s and make the closed loop
            c̈ = −ω²(c − ξ_ref) − 2ω·ċ, a critically damped pair of poles at −ω:
            the mirror image of the ZMP output's unstable zero at +ω, which is
            where the LQR that minimises the ZMP error places them (see
            :mod:`poise.control.lqr`). Englsberger's and mc_rtc's gains are
            rates, k (1/s), in ξ̇ = −k(ξ − ξ_ref) (mc_rtc: the desired CoM
            acceleration ω(k(ξ_ref − ξ) − ċ)); k_ξ = k/ω, so k_ξ = 1 is
            k ≈ 4.5 s⁻¹ on COMAN (z_c = 0.49 m).
        margin_m: the desired ZMP is kept this far inside the support
            polygon's bounding box (0, as the ZMP controller: the edge is
            where the standing posture itself rocks).
        reference_time_constant_s: τ of the CoM plan (:mod:`poise.control.plan`); 0.1 s:
            with 0.25 s (the ZMP controller's) it settled a sideways push 0.4 s
            slower than the standing posture, with 0.1 s faster after every push
            of the no-harm study.
        max_com_lead_m: the plan's anti-windup bound (m).
        saturated_time_constant_s: τ of the CoM plan while the ankles are
            saturated (the measured ZMP at the feet's edge and the capture point
            within 1 cm of it: :meth:`~poise.control.base.Stabilizer.ankles_saturated`),
            0.5 s: there only the posture's springs resist, so the plan stops
            accepting the push. Measured on COMAN, 200 N for 0.1 s backward at the
            pelvis (103 % of the feet-flat bound), which the standing posture
            survives by rocking on its heels: with τ throughout, the plan followed
            the CoM back, the hips moved 7 cm behind where they stand and the
            robot fell over its heels. Without the capture-point condition the
            plan also held at the edge under pushes the ankles do capture (180 N
            forward at the pelvis: 4.4° of torso pitch against 2.9°).
    """

    dcm_gain: float = 3.0
    margin_m: float = 0.0
    reference_time_constant_s: float = 0.1
    max_com_lead_m: float = 0.02
    saturated_time_constant_s: float | None = 0.5


class DcmStabilizer(Stabilizer):
    """Capture-point feedback with a saturated desired ZMP, x and y.

    After each step, ``capture_point_m`` (ξ) and ``desired_zmp_m`` (p_d) hold
    the law's terms, (2,) each.
    """

    name = "dcm"

    def __init__(self, params: DcmParams | None = None) -> None:
        super().__init__()
        self.params = params or DcmParams()

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        self.omega = pendulum_rate(info.com_height_m)
        self.com_plan = ReferencePlan(self.params.reference_time_constant_s, info.ts, self.params.max_com_lead_m,
                                      self.params.saturated_time_constant_s)
        self.capture_point_ref_m = state.com_m[:2].copy()  # at rest ξ = c
        self.capture_point_m = self.capture_point_ref_m.copy()
        self.desired_zmp_m = self.capture_point_ref_m.copy()

    def _step(self, state: RobotState) -> BodyReference:
        omega = self.omega
        com, velocity = state.com_m[:2], state.com_velocity_m_s[:2]
        xi = com + velocity / omega
        bounds = self.zmp_box(self.params.margin_m)
        desired = np.minimum(np.maximum(xi + self.params.dcm_gain * (xi - self.capture_point_ref_m), bounds[0]),
                             bounds[1])
        acceleration = omega * omega * (com - desired)
        self.capture_point_m, self.desired_zmp_m = xi, desired
        return self.com_reference(state, acceleration)
