"""`integrated` (the seed's I) and `integrated-ni` (NI): ZMP and attitude controllers together.

Both run the ZMP-based CoM controller and the attitude controller side by
side: the pelvis follows the CoM controller, the torso the attitude
controller. NI stops there, so the CoM controller sees the CoM shift that the
torso's rotation causes as a disturbance and fights it. I adds the
three-mass compensation of the seed's equation (16): the hip moves by
Δr = −U_B/(U_B + L_B)·(R − I)·r_com so that the upper body's rotation leaves
the CoM of pelvis and upper body where it was, and the two controllers are
decoupled. Because each reference starts from the measured state, the hip
moves by the change of Δr from the measured to the reference torso
orientation, with its velocity (d/dt of R·r_com = ω × R·r_com). Both are the
torso's turn relative to the soles: the attitude loops' plan moves the torso
relative to the feet, as the IK realises it, and a whole body rocking on its
feet turns no upper body about the hips. Measured on COMAN (2026-12-22), the
measured turn taken from the vertical instead read the soles' tilt as a turn
to undo and moved the hip for it: under 450 N for 0.1 s on the pelvis's
forward diagonals, a stance foot rolled 5° on its outer edge for over a second,
I's CoM settled in 1.83 and 2.01 s (1.17 and 1.26 s relative to the soles) and
with the ZMP controller's lateral reference it fell there.

Its acceleration, −U_B/(U_B + L_B)·(α × R·r_com + ω × (ω × R·r_com)), is not
fed forward. Measured on PAL's Talos (examples/talos_urdf.yaml: U_B 0.61 of
the mass, r_com 0.38 m above the hip; COMAN 0.48 and 0.23 m), the servos'
torque for that pelvis acceleration, on top of the attitude loop's own
angular acceleration, drove the ZMP to the heel and the trunk to 35° under
a 300 N, 0.1 s neck push that the open loop, zmp and NI stand; without it I
stands (1.1°), and a 521 N pelvis push too. On COMAN's no-harm grid it cost 4
of I's 158 standing pushes of 252 (the 450 N forward pelvis push and 285 N
diagonal torso pushes; the open loop stands none of them) and no harm.

The pitch loop of I and NI (:data:`INTEGRATED_ATTITUDE`) differs from the
attitude controller's: the seed's first-order reference (α = 0.995),
a torso plan with τ = 0.1 s, a 10 rad/s² bound and a 2 Hz input-disturbance
estimate. Measured on COMAN, the free-body reference let the trunk swing
forward 25–33° while the ZMP loop held the 73 N push of Fig. 4 at the pelvis,
and the robot fell; with these settings it holds that push with the CoM
within 1 cm. The 10 rad/s² bound (60 before) kept the G1's trunk from braking
so hard under a sideways push at the neck that I fell where the standing
posture stood (capacity 0.89 of its; 1.02 with the bound). Their roll loop
measures the torso from the soles and returns it as a free body
(:data:`INTEGRATED_ROLL`); their pitch loop is bounded by the trunk's reaction
on the ZMP (:data:`INTEGRATED_PITCH`).

The ZMP loops of I and NI are the ZMP controller's (:data:`ZMP_CONTROLLER`:
the CoM plan relaxes in 0.1 s, 0.5 s while the ankles are saturated, the
lateral reference starts halfway between the ZMP and the CoM). Measured on
COMAN (2026-12-22): with the lateral reference from the ZMP alone their CoM
settled after the open loop's in 10 (I) and 7 (NI) of the no-harm study's 104
half-sine pushes, all sideways; halfway, 1 and 4 (the G1: 0 and 2 of 54, 8
and 8 before; stiff joints: 16 and 16 of 39, 23 and 25), with no fall where
the standing posture stands, at the cost of 5–10 N of the sideways forces held
2 s on the G1 (neck 35 N, the open loop 30; pelvis 50 N, the open loop's).
With the compensation's measured turn from the vertical (above) I fell with
it under 450 N on the pelvis's forward diagonals, which the standing posture
stands: a push that leaves it on one foot for over a second. They had
0.25 s first, then 0.15 s: on stiff joints, with 0.25 s, the rigid body's
rocking heel to toe under 30 N backward and 60 N forward neck pushes grew until
they fell, and with 0.1 s the series-elastic COMAN fell under 450 N
forward-left at the pelvis, both pushes the standing posture stands. With the
roll loop measured from the soles, 0.1 s stands that pelvis push (settled in
2.25 s, the open loop 2.66 s), NI's 150 N forward-left at the neck with stiff
joints too, and 90 N sideways at the neck settles in 0.42 s against the open
loop's 0.75 s (1.00 s with 0.15 s; measured 2026-12-22 on the 2-vCPU machine).
Measured, not shipped: their reference smoothed at α 0.8 (the no-harm grids: no
CoM of theirs settled after the open loop's on COMAN, 1 and 4 of 104 with 0.9 and the first-order roll loop then,
and I holds 40 N at the neck, 35) turns I's trunk 4.0° under the paper's soft
push (1.1°; the paper's 1.76°) and 31.7° under the G1's scaled pelvis push
(31.2°; its range 28.6°, the test allows 3° past it): CHANGELOG.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from poise.control.attitude import FIRST_ORDER_ATTITUDE, TRUNK_PLAN, AttitudeController, AttitudeParams
from poise.control.base import Stabilizer
from poise.types import BodyReference, RobotInfo, RobotState
from poise.control.zmp import ZMP_CONTROLLER, ZmpController, ZmpParams
from poise.epsac import RobustVia
from poise.geometry import cross
from poise.models import hip_compensation
from poise.rotations import rotation_from_pitch_roll

FloatArray = NDArray[np.float64]

#: The pitch loop's settings inside I and NI (see the module docstring), and the roll loop's base.
INTEGRATED_ATTITUDE = replace(FIRST_ORDER_ATTITUDE, input_disturbance_hz=2.0)

#: I's and NI's pitch loop: :data:`INTEGRATED_ATTITUDE` with its acceleration bounded by the trunk's reaction on
#: the measured ZMP (``zmp_bound``, as the attitude controller's pitch loop), the bound lifted while the ZMP lies
#: beyond the outer soles' centre lines (``side_release_m`` None: a sole's half-width from the robot's spec, 5 cm on
#: COMAN, whose soles' centre lines are 7.3 cm from the middle and the two-foot box's side edges 12.3 cm, 3.5 cm
#: on the G1) and eased at an edge in 0.1 s (``edge_release_time_s``). Measured on
#: COMAN (2026-12-22): 200 N for 0.1 s backward at the pelvis (103 % of the feet-flat bound) rocks the standing
#: posture on its heels; the unbounded loop, straightening a trunk that tipped back with the feet, turned it
#: forward, its reaction drove the feet further over the heels, and I and NI fell (NI stood 185 N, fell at
#: 195 N); bounded, the trunk turns back with the tip, the feet come down flat, and both stand. Bounded with a
#: 1 cm side release and the acceleration held at an edge, NI stood every push of the no-harm grids, but I fell
#: under 300 N forward at the pelvis (the bound held its trunk accelerating forward at 10 rad/s² for 0.35 s with
#: the ZMP at the toes: 44°) and under 450 N on the pelvis's forward diagonals (it held +10 rad/s² 25 ms longer
#: at the onset, while the far foot unloaded, and the lifted foot landed elsewhere: the standing posture stands
#: 450 N there, not 460 N); eased in 0.1 s, I stands 300 N (27°); released beyond the soles' centre lines, the
#: diagonals too. Eased alone it still fell on the diagonals, released alone at 300 N. The price: with the CoM
#: 20 % lower than modelled (the robustness study) NI stands five fewer backward pushes (48 of 54, 53 before);
#: those five stand with the plain bound (1 cm side release, the acceleration held) and this ZMP loop (measured).
INTEGRATED_PITCH = replace(INTEGRATED_ATTITUDE, zmp_bound=True, side_release_m=None, edge_release_time_s=0.1)

#: Their roll loop measures the torso from the soles (``from_soles``), as the attitude controller's loops do.
#: Measured on COMAN with stiff joints (the paper's assumption), 0.1 s half sines on the neck's diagonals that the
#: standing posture stands: measuring from the vertical, the loop read the whole body rolling on the feet's outer
#: edges as the torso's roll and turned the trunk against it, and I fell under 120 and 150 N forward-left and
#: forward-right, NI under 120 N on all four diagonals and 150 N forward-left and forward-right (the no-harm-stiff
#: study, 2026-12-15); from the soles, with the CoM plan of 0.15 s they then had, I stood all of them and NI all but
#: the two at 150 N.
#:
#: It returns the trunk as a free body (``return_time_s`` 0.3 s, :class:`~poise.control.attitude.AttitudeParams`'s
#: default, with :data:`~poise.control.attitude.TRUNK_PLAN`), not along the first-order reference of the pitch loop.
#: Measured on the no-harm grids (2026-12-25, the 2-vCPU machine): with the first-order reference I's CoM settled
#: after the open loop's in 1 of COMAN's 104 half-sine pushes and NI's in 4 (250 and 300 N sideways at the pelvis,
#: 0.06–0.08 s later), NI's in 2 of the G1's 54 (350 N sideways at the pelvis: 2.59 s against 2.08); with the free
#: body in none, with no fall where the standing posture stands; their grid capacities moved up on COMAN's neck
#: (I 180 → 210 N forward; NI 120 → 150 N on the backward diagonals) and down once (NI 285 → 255 N forward-right at
#: the torso, the open loop's 255). With τ_r = 0.15 s the same counts, but NI's capacity on the G1's pelvis's
#: backward diagonals fell 300 → 250 N. With stiff joints both settle as before (5 of 39 later each: sagittal).
#:
#: Its torso plan relaxes toward the measured roll in 1 s (``reference_time_constant_s``; :data:`TRUNK_PLAN`'s
#: 0.1 s before), so the servos hold the trunk through a push's fast part as the standing posture does. Measured
#: on the Unitree G1 (2026-12-25, the 2-vCPU machine): under 360 N for 0.1 s sideways at the pelvis (97 % of the
#: feet-flat bound) the standing posture comes to rest on its outer sole's edge with the CoM 6 mm inside it and,
#: pushed to the right, comes back; I and NI, their trunks yielding to the plan of 0.1 s, rested there with the CoM
#: 5–10 mm further out and fell. With 1 s both stand it both ways (I settles in 2.0 s, NI in 2.6–2.9 s; the standing
#: posture 2.8 s to the right, a fall to the left). I stood it with 0.3 s too, NI not with 0.3, 0.5 or 0.7 s (0.7 s
#: one way); holding the standing roll outright (τ 100 s, no acceleration) stands it as well, as the ZMP controller
#: does. On the no-harm grids (the open loop, I and NI, lab runs): no harm on COMAN's, the G1's or the stiff grid
#: or in the edge studies; NI's CoM settles 0.055 s after the open loop's under 250 N on the pelvis's backward
#: diagonals (1.39 against 1.34 s; 1.38 with 0.1 s), I's never; capacity: I's torso forward 225 → 255 N and NI's
#: torso forward-right 255 → 285 N, I's neck forward 210 → 180 N (the open loop 150), NI's neck backward diagonals
#: 150 → 120 N (the open loop's), I's sideways held 2 s at the neck 35 → 30 N (the open loop 25 on COMAN, 30 on
#: the G1).
INTEGRATED_ROLL = replace(TRUNK_PLAN, input_disturbance_hz=INTEGRATED_ATTITUDE.input_disturbance_hz, from_soles=True,
                          return_time_s=0.3, reference_time_constant_s=1.0)


class IntegratedNoCompensation(Stabilizer):
    """The seed's NI: the ZMP and attitude controllers at once, uncoupled."""

    name = "integrated-ni"
    compensate = False

    def __init__(self, zmp: ZmpParams | None = None, attitude: AttitudeParams | None = None,
                 roll: AttitudeParams | None = None) -> None:
        super().__init__()
        self.zmp = ZmpController(zmp or ZMP_CONTROLLER)
        self.attitude = AttitudeController(attitude or INTEGRATED_PITCH, roll or INTEGRATED_ROLL)

    @classmethod
    def with_robust_strength(cls, strength: float, via: RobustVia = "svd") -> "IntegratedNoCompensation":
        """Default parameters but the SVD extension's strength (and how it acts) in all four loops."""
        return cls(zmp=replace(ZMP_CONTROLLER, robust=strength, robust_via=via),
                   attitude=replace(INTEGRATED_PITCH, robust=strength, robust_via=via),
                   roll=replace(INTEGRATED_ROLL, robust=strength, robust_via=via))

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        for part in (self.zmp, self.attitude):
            part.info = info
            part._start(state, info)
        standing = rotation_from_pitch_roll(info.standing_torso_pitch_rad, info.standing_torso_roll_rad)
        self._standing_t = standing.T  # the standing torso orientation's inverse, for the turns from standing

    def _step(self, state: RobotState) -> BodyReference:
        step, velocity, acceleration = self.zmp.com_motion(state)
        angle, rate, angular_acceleration = self.attitude.torso_motion(state)
        pelvis, pelvis_velocity, pelvis_acceleration = self.pelvis_motion(state, step, velocity, acceleration)
        if self.compensate:
            shift, shift_velocity = self._compensation(state, angle, rate)
            pelvis += shift
            pelvis_velocity += shift_velocity
        return BodyReference(
            pelvis, angle[0], angle[1],
            pelvis_velocity_m_s=pelvis_velocity, pelvis_acceleration_m_s2=pelvis_acceleration,
            torso_pitch_rate_rad_s=rate[0], torso_roll_rate_rad_s=rate[1],
            torso_pitch_acceleration_rad_s2=angular_acceleration[0],
            torso_roll_acceleration_rad_s2=angular_acceleration[1],
        )

    def qp_infeasible(self) -> bool:
        """Whether any of the four loops' QPs had no solution inside its bounds in the last step."""
        return self.zmp.qp_infeasible() or self.attitude.qp_infeasible()

    def _compensation(self, state: RobotState, angle: FloatArray,
                      rate: FloatArray) -> tuple[FloatArray, FloatArray]:
        """The hip's move from the measured to the reference torso orientation relative to the soles (eq. 16), and
        its velocity."""
        info, standing_t = self.info, self._standing_t
        r_com = info.upper_body_com_from_hip_m
        ratio = info.upper_body_mass_kg / (info.upper_body_mass_kg + info.leg_mass_kg)

        def turn(pitch: float, roll: float) -> FloatArray:
            return rotation_from_pitch_roll(pitch, roll) @ standing_t  # the turn from standing

        reference = turn(angle[0], angle[1])  # the plan's, relative to the soles
        tilt = state.support_tilt_rad
        measured = turn(state.torso_pitch_rad - float(tilt[0]), state.torso_roll_rad - float(tilt[1]))
        shift = (hip_compensation(reference, r_com, info.upper_body_mass_kg, info.leg_mass_kg)
                 - hip_compensation(measured, r_com, info.upper_body_mass_kg, info.leg_mass_kg))
        # −ratio · ω × (R r_com) in plain floats (3-vectors: numpy's calls cost more than the sums)
        spin = cross((float(rate[1]), float(rate[0]), 0.0), (reference @ r_com).tolist())
        return shift, np.array([-ratio * c for c in spin])


class Integrated(IntegratedNoCompensation):
    """The seed's I: both controllers, decoupled by the three-mass CoM compensation."""

    name = "integrated"
    compensate = True
