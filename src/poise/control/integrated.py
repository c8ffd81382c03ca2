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
orientation, with its velocity (d/dt of R·r_com = ω × R·r_com).

Its acceleration, −U_B/(U_B + L_B)·(α × R·r_com + ω × (ω × R·r_com)), is not
fed forward. Measured on PAL's Talos (examples/talos_urdf.yaml: U_B 0.61 of
the mass, r_com 0.38 m above the hip; COMAN 0.48 and 0.23 m), the servos'
torque for that pelvis acceleration, on top of the attitude loop's own
angular acceleration, drove the ZMP to the heel and the trunk to 35° under
a 300 N, 0.1 s neck push that the open loop, zmp and NI stand; without it I
stands (1.1°), and a 521 N pelvis push too. On COMAN's no-harm grid it cost 4
of I's 158 standing pushes of 252 (the 450 N forward pelvis push and 285 N
diagonal torso pushes; the open loop stands none of them) and no harm.

The attitude loops of I and NI (:data:`INTEGRATED_ATTITUDE`) differ from the
attitude controller's pitch loop: the seed's first-order reference (α = 0.995),
a torso plan with τ = 0.1 s, a 10 rad/s² bound and a 2 Hz input-disturbance
estimate. Measured on COMAN, the free-body reference let the trunk swing
forward 25–33° while the ZMP loop held the 73 N push of Fig. 4 at the pelvis,
and the robot fell; with these settings it holds that push with the CoM
within 1 cm. The 10 rad/s² bound (60 before) kept the G1's trunk from braking
so hard under a sideways push at the neck that I fell where the standing
posture stood (capacity 0.89 of its; 1.02 with the bound).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from poise.control.attitude import FIRST_ORDER_ATTITUDE, AttitudeController, AttitudeParams
from poise.control.base import Stabilizer
from poise.types import BodyReference, RobotInfo, RobotState
from poise.control.zmp import ZmpController, ZmpParams
from poise.epsac import RobustVia
from poise.geometry import cross
from poise.models import hip_compensation
from poise.rotations import rotation_from_pitch_roll

FloatArray = NDArray[np.float64]

#: The attitude loops' settings inside I and NI (see the module docstring).
INTEGRATED_ATTITUDE = replace(FIRST_ORDER_ATTITUDE, input_disturbance_hz=2.0)

#: The ZMP loops' settings inside I and NI: :class:`ZmpParams` with a CoM plan of τ = 0.15 s that
#: relaxes with 0.5 s while the ankles are saturated. Measured on COMAN with stiff joints (the
#: paper's assumption), with :class:`ZmpParams`'s 0.25 s throughout, I and NI fell under 0.1 s
#: half sines at the neck that the standing posture stands, from 60 N forward and 30 N backward.
#: The whole rigid body rocked on its feet, heel to toe; the ZMP controller alone, and I's trunk loops
#: alone, each kept that rocking going (the soles tilting about 1° for the rest of the run), and
#: together they fell. With 0.15 s they stand every neck push the open loop stands (30–90 N
#: backward, 30–120 N forward) and the paper's 180 N too, still rocking; with 0.2 s they fell at
#: 30 and 60 N. With 0.1 s (the ZMP controller's, with the saturated 0.5 s, 1 s or none) the
#: series-elastic COMAN fell under 450 N forward-left at the pelvis, which the standing posture
#: survives and 0.15 s stands.
INTEGRATED_ZMP = ZmpParams(reference_time_constant_s=0.15, saturated_time_constant_s=0.5)


class IntegratedNoCompensation(Stabilizer):
    """The seed's NI: the ZMP and attitude controllers at once, uncoupled."""

    name = "integrated-ni"
    compensate = False

    def __init__(self, zmp: ZmpParams | None = None, attitude: AttitudeParams | None = None) -> None:
        super().__init__()
        self.zmp = ZmpController(zmp or INTEGRATED_ZMP)
        self.attitude = AttitudeController(attitude or INTEGRATED_ATTITUDE)

    @classmethod
    def with_robust_strength(cls, strength: float, via: RobustVia = "svd") -> "IntegratedNoCompensation":
        """Default parameters but the SVD extension's strength (and how it acts) in all four loops."""
        return cls(zmp=replace(INTEGRATED_ZMP, robust=strength, robust_via=via),
                   attitude=replace(INTEGRATED_ATTITUDE, robust=strength, robust_via=via))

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
        """The hip's move from the measured to the reference torso orientation (eq. 16), and its velocity."""
        info, standing_t = self.info, self._standing_t
        r_com = info.upper_body_com_from_hip_m
        ratio = info.upper_body_mass_kg / (info.upper_body_mass_kg + info.leg_mass_kg)

        def turn(pitch: float, roll: float) -> FloatArray:
            return rotation_from_pitch_roll(pitch, roll) @ standing_t  # the turn from standing

        reference = turn(angle[0], angle[1])
        shift = (hip_compensation(reference, r_com, info.upper_body_mass_kg, info.leg_mass_kg)
                 - hip_compensation(turn(state.torso_pitch_rad, state.torso_roll_rad), r_com,
                                    info.upper_body_mass_kg, info.leg_mass_kg))
        # −ratio · ω × (R r_com) in plain floats (3-vectors: numpy's calls cost more than the sums)
        spin = cross((float(rate[1]), float(rate[0]), 0.0), (reference @ r_com).tolist())
        return shift, np.array([-ratio * c for c in spin])


class Integrated(IntegratedNoCompensation):
    """The seed's I: both controllers, decoupled by the three-mass CoM compensation."""

    name = "integrated"
    compensate = True
