"""`attitude`: the attitude controller (the seed's section III-B), pitch and roll.

Each angle is robust EPSAC on the double integrator (input the angular
acceleration, output the torso angle), realigned every period to the
torso's measured angle and rate (pelvis IMU and waist encoders), with the
standing posture as its set point and the seed's 5 Hz disturbance filter.
The acceleration it applies moves the torso's reference plan
(:class:`poise.control.plan.ReferencePlan`), so the upper body yields to a
push by rotating and returns upright with soft dynamics; the IK turns the
trunk about the hips (a hip strategy) while the pelvis is held where it stands.

The reference EPSAC tracks (``return_time_s``): the seed wants the body to
behave "as a free rotational body in space that rejects, with a soft dynamic
behaviour, the external disturbances". A free body keeps its rate; the
reference is therefore the critically damped return from the measured angle
θ *and rate* θ̇ to the set point w, with time constant τ_r,

.. math::

    r(t+s) = w + \\big((\\theta - w)(1 + s/\\tau_r) + \\dot\\theta\\,s\\big)\\,e^{-s/\\tau_r},

which lets a rotation that has started carry on and brings it back smoothly.
The seed's first-order reference, r(t+k) = α·r(t+k−1) + (1 − α)·w from
r(t) = θ, starts at rest instead: it stops a rotating trunk at once. Measured
on COMAN pushed at the pelvis, that stopping torque's reaction on the legs
moved the ZMP 5 cm the wrong way at the push's onset, and the controller fell
under pushes the standing posture survived (capacity 0.85 of the open
loop's); with τ_r = 0.3 s it is 1.00–1.02 of it at the pelvis and
1.15 at the neck forward. ``return_time_s = None`` restores the seed's form.
The shipped pitch loop returns with τ_r = 0.2 s, its angular acceleration
bounded by the trunk's reaction on the measured ZMP (:data:`ATTITUDE_PITCH`,
:mod:`poise.control.trunk_reaction`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from poise.control.base import Stabilizer
from poise.types import BodyReference, RobotInfo, RobotState
from poise.control.plan import ReferencePlan
from poise.control.trunk_reaction import SINGLE_SUPPORT_LOAD_FRACTION, acceleration_bounds, reaction_lever_m
from poise.physics import GRAVITY_M_S2
from poise.epsac import DisturbanceModel, Epsac, QpStatus, RobustVia
from poise.models import double_integrator_model

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class AttitudeParams:
    """Settings of the attitude loops (one set for every scenario and robot).

    Attributes:
        n1, n2, nu: horizons; (1, 20, 3) at 5 ms is the authors' own
            configuration (their gain files, see reference/epsac.md).
        return_time_s: τ_r of the free-body reference (see the module
            docstring), or None for the seed's first-order reference with ``alpha``.
        alpha: the first-order reference's smoothing (used when
            ``return_time_s`` is None): at α = 0.995 it returns upright with a
            time constant of −Ts/ln α ≈ 1 s.
        robust: strength of the SVD extension.
        robust_via: how ``robust`` acts: ``"svd"`` (the extension) or ``"penalty"``
            (the nominal G with the move penalty that gives the same first move per
            unit of angle error, matched on the loop's own reference: the free-body
            return's, or the first-order one's).
        weight: the move penalty λ (the paper's 0).
        cutoff_hz: the seed's disturbance filter, C = 1 − e^{−2π f_c Ts} q⁻¹.
        max_acceleration_rad_s2: angular acceleration bound; 20 rad/s² (60 stopped the
            trunk's lag under a push at the pelvis so hard that the reaction on the
            legs cost 4 % of the impulse capacity there).
        max_angle_rad: the torso reference is held within ±this of upright
            (0.5 rad ≈ 29°, within the hip joints' range with the knees bent).
        input_disturbance_hz: cut-off of EPSAC's input-disturbance estimate
            (:mod:`poise.epsac.controller`): the integral action that holds the
            trunk against a lasting torque; None for none. 0.5 Hz: without it
            the free-body trunk drifted forward under a held 50 N push at the
            pelvis (33° in 1.5 s, a fall where the standing posture stands);
            at 1 Hz it learned a short push's onset too and lost 11 % of the
            impulse capacity there.
        input_disturbance_release_hz: cut-off of the estimate's steps toward
            zero (:mod:`poise.epsac.controller`): a push that has ended is
            forgotten at this rate while a lasting one is still learned at
            ``input_disturbance_hz``; None: that rate both ways (see
            :data:`ATTITUDE_PITCH`).
        reference_time_constant_s: τ of the torso's reference plan (0: from the
            measured state, the seed's rule).
        max_lead_rad: the plan's anti-windup bound (rad).
        from_soles: the loop's error is the torso's angle relative to the soles
            (their tilt, ``RobotState.support_tilt_rad``, subtracted), so a whole
            body rocking on the edge of its feet is no error; False: the angle
            from the vertical, the seed's.
        feed_forward: the reference's rate and angular acceleration go to the
            servos with the angle (the torque of the commanded motion,
            :mod:`poise.robot.servo`); False: the angle alone.
        zmp_bound: the acceleration's change per period is bounded so that the
            trunk's reaction keeps the measured ZMP inside the standing soles
            along the loop's axis (:mod:`poise.control.trunk_reaction`): a trunk
            turning with a push is not braked while the ZMP is at the edge the
            braking would push it over (the feet take no more of the push's
            angular momentum), nor sent back upright faster than the feet allow.
            Released on one foot (a foot bearing under 10 % of the weight: the
            standing soles are not the support).
        side_release_m: the ZMP bound is lifted while the measured ZMP is within
            this distance of the soles' edges across the loop's axis (m): a foot
            rocking on its side edge (see :data:`ATTITUDE_PITCH`). None: a sole's
            half-extent across the axis (the robot's ``sole_y_m`` for the pitch
            loop), so the bound holds only while the ZMP lies between the outer
            soles' centre lines: beyond one, that foot bears nearly all the load
            (:data:`poise.control.integrated.INTEGRATED_PITCH`).
        edge_release_time_s: at an edge the ZMP bound forbids any change toward
            it and so holds the last acceleration while the ZMP stays there; with
            a time constant T (s) it lets that acceleration ease toward zero all
            the same, by T_s/T of itself per period (None: held), so a trunk
            braked or driven at the edge is not driven on for as long as the
            feet rock (:data:`poise.control.integrated.INTEGRATED_PITCH`).
    """

    n1: int = 1
    n2: int = 20
    nu: int = 3
    return_time_s: float | None = 0.3
    alpha: float = 0.995
    robust: float = 1.0
    robust_via: RobustVia = "svd"
    weight: float = 0.0
    cutoff_hz: float = 5.0
    max_acceleration_rad_s2: float = 20.0
    max_angle_rad: float = 0.5
    input_disturbance_hz: float | None = 0.5
    input_disturbance_release_hz: float | None = None
    reference_time_constant_s: float = 0.0
    max_lead_rad: float = math.inf
    from_soles: bool = False
    feed_forward: bool = True
    zmp_bound: bool = False
    side_release_m: float | None = 0.01
    edge_release_time_s: float | None = None


#: A torso plan (τ = 0.1 s, 0.1 rad anti-windup) and a 10 rad/s² acceleration bound: the roll loops'
#: (:data:`ATTITUDE_ROLL`, :data:`poise.control.integrated.INTEGRATED_ROLL`, each returning as a free
#: body; I's and NI's with a plan of 1 s) and, with the seed's first-order reference
#: (:data:`FIRST_ORDER_ATTITUDE`), I's and NI's pitch loop's. Measured: the free-body reference in roll
#: without this plan and bound let the Unitree G1's heavy trunk roll with a push at the neck and carry the
#: CoM sideways (capacity 0.72 of the standing posture's); the first-order reference with them held it (1.05).
TRUNK_PLAN = AttitudeParams(max_acceleration_rad_s2=10.0, reference_time_constant_s=0.1, max_lead_rad=0.1)

#: :data:`TRUNK_PLAN` with the seed's first-order reference (α = 0.995): with a faster disturbance estimate,
#: I's and NI's pitch loop (:data:`poise.control.integrated.INTEGRATED_ATTITUDE`). The attitude controller's
#: pitch loop keeps the free body and no plan: with this reference the trunk's braking at a pelvis push's
#: onset cost COMAN 7–13 % of the standing posture's capacity there.
FIRST_ORDER_ATTITUDE = replace(TRUNK_PLAN, return_time_s=None, alpha=0.995)

#: The attitude controller's pitch and roll loops: :class:`AttitudeParams` and
#: :data:`FIRST_ORDER_ATTITUDE` measuring the torso from the soles, the roll loop
#: without feed-forward (and returning as a free body, below). Measured on COMAN, 0.1 s half sines at the pelvis that the
#: standing posture survives near the feet-flat bound (300 N sideways, 450 N on the
#: forward diagonals, 200 N backward): the loops measuring from the vertical
#: straightened a trunk that rocked with the feet, and an upper body turning
#: against the tip hands its share of the tip's angular momentum to the CoM (it
#: ran past the soles' edge where the rigid posture's stopped: 10.7 against 7.4 cm
#: at 300 N sideways); measuring from the soles alone still fell at 300 N
#: sideways: the roll loop's angular acceleration, fed to the servos, is carried
#: in the servo model by a vertical force couple between the feet (knee targets
#: ±3° apart 20 ms into the push) that loads the foot the push already loads.
#: With both, all five stand, and the paper's neck push too (20° of pitch;
#: paper 18.6°).
#:
#: The pitch loop bounds its acceleration by the ZMP (``zmp_bound``), which lets
#: its free body return with τ_r = 0.2 s instead of 0.3 s. Measured on COMAN
#: (0.1 s half sines): unbounded, τ_r = 0.2 s toppled it under the paper's push
#: (braking the trunk at the toe's edge tipped the feet 7°, and it fell over its
#: heels on the way back), while with τ_r = 0.3 s the CoM settled after the
#: standing posture's in 73 of the no-harm study's 104 pushes; bounded with
#: 0.2 s, the paper's push stands (21.9°, CoM settled in 1.08 s against 2.08 s)
#: and 47 of 104 settle later, with no case where the standing posture stands and
#: it falls. 0.15 s settles faster still (25 of 104) but falls at 255 N on the
#: torso's forward diagonals, which the standing posture survives; 0.3 s, bounded
#: or not, stands 240 N on the neck's forward diagonals, which 0.2 s and the
#: standing posture do not. Released at a side edge: bounded throughout, a trunk
#: left to turn on at 450 N forward-left at the pelvis reached the 29° limit
#: while the feet rocked on their outer edges, and the robot fell sideways (it
#: stands, 26°, with the release). The faster return costs some tolerance of
#: sensing delay: with 20 ms of it and noisy encoders and F/T sensors (the
#: sensing study), one of twelve 160 N neck pushes the standing posture survives
#: topples it 2 s after the push (the trunk's return overshoots upright to −18°
#: and carries the CoM over the heels), where τ_r = 0.3 s stands all twelve.
#: The bound yields on one foot (``zmp_bound``). Measured inside NI and I (2026-12-22): bounded throughout,
#: both fell under 450 N for 0.1 s on the pelvis's forward diagonals, which leave them on one foot, where the
#: standing soles' box is not the support. At an edge the bound holds the last acceleration: inside I under
#: 300 N forward at the pelvis it held the trunk accelerating forward at 10 rad/s² while the ZMP sat at the
#: toes, until the trunk ran 44° forward and I fell; released when the trunk, braked at its bound, could no
#: longer stop within ±max_angle_rad, I stood (22°), but this loop at robust strength 0 then fell once in the
#: sensing study (160 N at the neck, 20 ms delay: braked, the trunk pushed the feet over the toes; held, it
#: stood at 30°): not shipped. I's and NI's loop instead eases a held acceleration toward zero at an edge
#: (``edge_release_time_s``, :data:`poise.control.integrated.INTEGRATED_PITCH`); in this loop that easing (0.1 s)
#: fell under 200 N forward at the G1's pelvis, which the standing posture stands, and settled 47 of COMAN's 104
#: half-sine pushes later than the standing posture (45 held), so this loop held (measured 2026-12-22; it eases in
#: 0.2 s since 2026-12-25, below; on that day's code 0.1 s stood the G1's 200 N, its trunk at 43.8°).
#: For this
#: loop the single-support release left COMAN's, the G1's and the stiff no-harm grids' outcomes and settling
#: counts, and every study's outcomes, as they were.
#:
#: The roll loop has no input-disturbance estimate (its integral action): with the 0.5 Hz one the
#: CoM settled after the standing posture's in 47 of the no-harm study's 104 half-sine pushes on
#: COMAN, without it in 43 (60 N sideways at the neck: 0.78 s against 1.06 s; the standing posture
#: 0.47 s), with no new harm on COMAN, the G1 or stiff joints (2026-12-22, the 2-vCPU machine, along the
#: first-order reference the loop had then). With its free-body return (below) the estimate costs less: 0.01–
#: 0.045 s on six sideways pushes at the neck, torso and pelvis (0.52 against 0.48 s at 60 N), within the
#: no-harm study's 0.05 s tolerance but never faster (measured 2026-12-25, single runs): it stays out. The
#: pitch loop keeps its own: without it 20 of 103 settle later, but the robot falls under 450 N
#: forward-right at the pelvis, which the standing posture stands. Learned and forgotten at 0.5 Hz it
#: left the trunk's slow tail: 60 N for 0.1 s forward at the neck puts d̂ at 3.5 rad/s² (the push's torque
#: on the trunk, d_raw 21 rad/s² at its peak, nothing after it), and d̂ then decays with 0.32 s while the
#: loop cancels a push that has ended: the trunk overshoots upright to −1.4° and returns over a second (the
#: CoM settles in 1.51 s, the standing posture's in 1.15; with 1 Hz both ways 24 of 102 settled later, but
#: it fell under 255 N on the torso's forward diagonals, 0.25 Hz 1.88 s there). Shipped: learned at 0.5 Hz,
#: released at 1 Hz (``input_disturbance_release_hz``; a held push, 30 N at the neck, is still learned to
#: its 10.3 rad/s²): there 0.59 s. Lab grids (open loop and this loop, 2026-12-25, the 2-vCPU machine, with
#: the first-order roll loop it then had; with the free-body one, below, 0 and 6): COMAN's no-harm pushes settle
#: later than the standing posture's in 16 of 104 (45 before), with no harm; with stiff joints the push of its one
#: harm (150 N forward-left at the neck) stands now, 9 of 39 later; the G1 no harm, 2 of 54 later, once the
#: estimate is held while the torso is at its angle limit
#: (:meth:`AttitudeAxis.held_within_limit`; released without that hold it fell under 200 N backward at the
#: G1's pelvis). The rate is where the grids' marginal cases fall either way: released at 0.75 Hz or 2 Hz the
#: stiff harm stays, at 1.5 Hz the G1 falls under 200 N backward at the pelvis (16–17 of COMAN's 104 settle
#: later at every one). With stiff joints, under the paper's push, it still falls at every rate tried.
#:
#: The roll loop returns the trunk as a free body with τ_r = 0.1 s (with :data:`TRUNK_PLAN`'s plan and bound;
#: I's and NI's roll loop too, with 0.3 s, :data:`poise.control.integrated.INTEGRATED_ROLL`). Along the
#: first-order reference its plan rang at about 3 Hz after a sideways push (60 N for 0.1 s at the neck: ±0.4° for a
#: second; the CoM settled in 0.78 s, the standing posture's in 0.47 s; now 0.48 s), and on the no-harm grids
#: (lab, 2026-12-25, the 2-vCPU machine) the CoM settled after the standing posture's in 16 of COMAN's 104
#: half-sine pushes (now 0), 2 of the G1's 54 (now 2) and 9 of the stiff joints' 39 (now 6), with no harm on any grid
#: either way. Between the grid's 30 N steps, with stiff joints on the neck's forward diagonals (140–175 N in 5 N
#: steps, all of which the standing posture stands), the first-order loop fell 4 times (165 and 175 N
#: forward-left, 160 and 170 N forward-right), the free body with 0.1 s never; with 0.15 s twice (150 N
#: forward-left, 165 N forward-right; later than the standing posture in only 2 of COMAN's 104), 0.2 s three
#: times, 0.3 s six. With I's feed-forward and 2 Hz estimate and 0.3 s it stood them too, but settled 300 N
#: sideways at the pelvis in 2.46 s (the standing posture 1.39 s). A move penalty (λ 0.01–1) settles the small
#: pushes "sooner" by not returning: 60 N sideways at the neck leaves the trunk leaned 3°.
#:
#: At an edge the pitch loop eases a held acceleration toward zero in 0.2 s (``edge_release_time_s``; I's and NI's
#: loop in 0.1 s). Measured on COMAN (2026-12-25, the 2-vCPU machine), 370 N for 0.1 s forward at the pelvis
#: (103 % of the feet-flat bound; the standing posture tips 7.9° onto its toes and comes back): held, the
#: +6.4 rad/s² that returned the trunk lagging 1.1° behind at the push's onset stayed on for 0.12 s while the ZMP
#: sat at the toes, the trunk rebounded forward, and braking it at the 20 rad/s² bound let it reach 33° and carry
#: the CoM over the toes; eased in 0.2 s it stands (the trunk at 42°, the CoM settled in 1.84 s). Lab grids (the
#: open loop and this loop on the three no-harm grids and both edge studies): no new harm (the 370 N one gone;
#: the G1's 360 N to the right at the pelvis, a roll case, remains), later than the standing posture 0 of
#: COMAN's 104 and 2 of the G1's 54 as before, 4 of the stiff joints' 39 (6), grid capacity with stiff joints
#: forward at the neck 120 → 150 N. Eased in 0.1 s it stood 370 N too, but the trunk reached 43.8° (the fall
#: limit is 45°) under 200 N forward at the G1's pelvis (25.5° with 0.2 s); 0.3 s stands both (40° and 35°).
#: With stiff joints, under the paper's push, it still falls.
ATTITUDE_PITCH = replace(AttitudeParams(), from_soles=True, return_time_s=0.2, zmp_bound=True,
                         input_disturbance_release_hz=1.0, edge_release_time_s=0.2)
ATTITUDE_ROLL = replace(TRUNK_PLAN, from_soles=True, feed_forward=False, input_disturbance_hz=None, return_time_s=0.1)


def side_release_distance_m(params: AttitudeParams, info: RobotInfo, k: int) -> float:
    """Axis ``k``'s (0 pitch, 1 roll) side release (m): ``params.side_release_m``, or if None a sole's
    half-extent across the axis (``sole_y_m`` for pitch, ``sole_x_m`` for roll): the outer soles' centre lines."""
    if params.side_release_m is not None:
        return params.side_release_m
    low, high = info.sole_y_m if k == 0 else info.sole_x_m
    return 0.5 * (high - low)


class AttitudeAxis:
    """Robust EPSAC for one torso angle."""

    def __init__(self, params: AttitudeParams, ts: float) -> None:
        limit = params.max_acceleration_rad_s2
        self.params = params
        release_s = params.edge_release_time_s
        if release_s is not None and not release_s > 0.0:
            raise ValueError(f"edge_release_time_s must be > 0 s, or None (held); got {release_s!r}")
        self.edge_relax = 0.0 if release_s is None else min(ts / release_s, 1.0)  # per period, at a ZMP edge
        self.plan = ReferencePlan(params.reference_time_constant_s, ts, params.max_lead_rad)
        self.at_limit = False  # the torso held at its angle limit last period (held_within_limit)
        free_body = params.return_time_s is not None
        self._ahead_s = np.arange(1, params.n2 + 1) * ts  # s of r(t+s), s = Ts … N2·Ts
        #: R − Ȳ of a unit angle error at rest, rows k = N1 … N2, that the λ-matched penalty is matched on: the
        #: free body's 1 − (1 + s/τ_r) e^{−s/τ_r}, s = k·Ts; None: the first-order reference's 1 − α^k
        #: (:mod:`poise.epsac.gain`).
        self.match_error: FloatArray | None = None
        if free_body:
            rows_s = np.arange(params.n1, params.n2 + 1) * ts / params.return_time_s
            self.match_error = 1.0 - (1.0 + rows_s) * np.exp(-rows_s)
        self.mpc = Epsac(double_integrator_model(ts), n1=params.n1, n2=params.n2, nu=params.nu,
                         alpha=0.0 if free_body else params.alpha, robust=params.robust,
                         robust_via=params.robust_via, match_error=self.match_error, weight=params.weight,
                         u_min=-limit, u_max=limit, disturbance=DisturbanceModel.lowpass(params.cutoff_hz, ts),
                         input_disturbance_hz=params.input_disturbance_hz,
                         input_disturbance_release_hz=params.input_disturbance_release_hz)

    def acceleration(self, angle: float, rate: float, target: float,
                     bounds: tuple[float, float] | None = None) -> float:
        """The angular acceleration to apply now (rad/s²), within ``bounds`` (low, high) if given
        (intersected with the loop's own ±``max_acceleration_rad_s2``). While the torso was held at its
        angle limit (:meth:`held_within_limit`) the input-disturbance estimate is held too."""
        u_min = u_max = None
        if bounds is not None:
            limit = self.params.max_acceleration_rad_s2
            u_min, u_max = max(bounds[0], -limit), min(bounds[1], limit)
            if u_min > u_max:  # the last move is outside the loop's own limit: hold it there
                u_min = u_max = min(max(self.mpc.u_last, -limit), limit)
        tau = self.params.return_time_s
        if tau is None:
            setpoint: float | FloatArray = target
        else:
            s = self._ahead_s
            setpoint = target + ((angle - target) * (1.0 + s / tau) + rate * s) * np.exp(-s / tau)
        return self.mpc.step(angle, setpoint, state=(angle, rate), u_min=u_min, u_max=u_max,
                             hold_disturbance=self.at_limit)

    def held_within_limit(self, planned: float, measured: float, target: float) -> float:
        """The planned torso angle (rad) held within ±``max_angle_rad`` of ``target``; notes whether the
        plan or the ``measured`` angle was past that limit (``at_limit``, for the next period).

        There the accelerations EPSAC made are not the ones the torso follows, and the difference is
        not a disturbance: learned as one, it winds up (measured on the Unitree G1, 200 N for 0.1 s
        backward at the pelvis: the trunk hung past its limit for a second, d̂ swung ±10 rad/s² with
        the servos' ringing, and with the estimate's release (:data:`ATTITUDE_PITCH`) it fell).
        """
        limit = self.params.max_angle_rad
        held = min(max(planned, target - limit), target + limit)
        self.at_limit = bool(held != planned or abs(measured - target) > limit)
        return held

    @property
    def infeasible(self) -> bool:
        """Whether the last step's QP had no solution inside the bounds."""
        return self.mpc.last is not None and self.mpc.last.status is QpStatus.INFEASIBLE


class AttitudeController(Stabilizer):
    """The seed's attitude controller, pitch and roll; the pelvis holds its standing position.

    Args:
        params: the pitch loop's settings (default :data:`ATTITUDE_PITCH`, the free-body reference).
        roll: the roll loop's (default :data:`ATTITUDE_ROLL` with ``params`` defaulted too, else ``params``).
    """

    name = "attitude"

    def __init__(self, params: AttitudeParams | None = None, roll: AttitudeParams | None = None) -> None:
        super().__init__()
        self.params = params or ATTITUDE_PITCH
        self.roll_params = roll or (ATTITUDE_ROLL if params is None else self.params)

    @classmethod
    def with_robust_strength(cls, strength: float, via: RobustVia = "svd") -> "AttitudeController":
        """Default parameters but the SVD extension's strength (and how it acts), in both loops."""
        return cls(replace(ATTITUDE_PITCH, robust=strength, robust_via=via),
                   replace(ATTITUDE_ROLL, robust=strength, robust_via=via))

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        self.axes = [AttitudeAxis(self.params, info.ts), AttitudeAxis(self.roll_params, info.ts)]
        self.targets = (info.standing_torso_pitch_rad, info.standing_torso_roll_rad)
        self._lever_m = reaction_lever_m(info)
        self._single_support_n = SINGLE_SUPPORT_LOAD_FRACTION * info.mass_kg * GRAVITY_M_S2  # below it a foot is off
        self._side_release_m = tuple(side_release_distance_m(axis.params, info, k) for k, axis in enumerate(self.axes))

    def _zmp_bounds(self, k: int, axis: AttitudeAxis, state: RobotState) -> tuple[float, float] | None:
        """Axis ``k``'s (0 pitch, 1 roll) acceleration bounds from the trunk's reaction, or None (no bound,
        or released: on one foot, or the ZMP at a side edge)."""
        if not axis.params.zmp_bound:
            return None
        if float(np.min(state.foot_loads_n)) < self._single_support_n:
            return None
        zmp_m = state.zmp_m
        x_min, y_min, x_max, y_max = self._standing_box()
        extent = ((x_min, x_max), (y_min, y_max))  # along x (pitch), along y (roll)
        (low, high), (side_low, side_high) = extent[k], extent[1 - k]
        side, release = float(zmp_m[1 - k]), self._side_release_m[k]
        if not (side_low + release < side < side_high - release):  # at a side edge, or unmeasured
            return None
        return acceleration_bounds(float(zmp_m[k]), low, high, axis.mpc.u_last, self._lever_m,
                                   -1.0 if k == 0 else 1.0, axis.edge_relax)

    def torso_motion(self, state: RobotState) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(angle, rate, acceleration) references of (pitch, roll) for the next period."""
        measured = ((state.torso_pitch_rad, state.torso_pitch_rate_rad_s),
                    (state.torso_roll_rad, state.torso_roll_rate_rad_s))
        tilt, tilt_rate = state.support_tilt_rad, state.support_tilt_rate_rad_s
        angle, rate, acceleration = np.zeros(2), np.zeros(2), np.zeros(2)
        for k, (axis, (theta, omega), target) in enumerate(zip(self.axes, measured, self.targets)):
            # From the soles: the torso relative to the feet, as the IK realises it.
            on_feet, on_feet_rate = float(theta - tilt[k]), float(omega - tilt_rate[k])
            bounds = self._zmp_bounds(k, axis, state)
            if axis.params.from_soles:
                a = axis.acceleration(on_feet, on_feet_rate, target, bounds)
            else:
                a = axis.acceleration(float(theta), float(omega), target, bounds)
            # The plan moves the torso relative to the feet, as the IK realises it: realigned to the world
            # angle, a sole's tilt (a foot rocking on its edge) would be added to the hips every period.
            position, velocity = axis.plan.step([on_feet], [on_feet_rate], [a])
            angle[k] = axis.held_within_limit(float(position[0]), on_feet, target)
            rate[k], acceleration[k] = float(velocity[0]), a
        return angle, rate, acceleration

    def qp_infeasible(self) -> bool:
        """Whether either axis's QP had no solution inside its bounds in the last step."""
        return any(axis.infeasible for axis in self.axes)

    def _step(self, state: RobotState) -> BodyReference:
        angle, rate, acceleration = self.torso_motion(state)
        for k, axis in enumerate(self.axes):
            if not axis.params.feed_forward:
                rate[k] = acceleration[k] = 0.0
        return BodyReference(
            self.info.standing_pelvis_m.copy(), float(angle[0]), float(angle[1]),
            torso_pitch_rate_rad_s=float(rate[0]), torso_roll_rate_rad_s=float(rate[1]),
            torso_pitch_acceleration_rad_s2=float(acceleration[0]),
            torso_roll_acceleration_rad_s2=float(acceleration[1]),
        )
