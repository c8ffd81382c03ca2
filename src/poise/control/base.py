"""The Stabilizer interface every balance controller implements.

A stabilizer reads the estimated :class:`~poise.robot.estimator.RobotState`
once per control period and returns a
:class:`~poise.robot.ik.BodyReference` (pelvis position, torso pitch and
roll) for the inverse kinematics. It knows nothing of MuJoCo: what it may
know of the robot is in :class:`RobotInfo`.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from poise.control.plan import ReferencePlan
from poise.epsac import RobustVia
from poise.robot.estimator import RobotState
from poise.robot.ik import BodyReference

FloatArray = NDArray[np.float64]
GRAVITY_M_S2 = 9.81


@dataclass(frozen=True, eq=False)
class RobotInfo:
    """What a controller knows of the robot (from the controller's model, at rest).

    Attributes:
        mass_kg: total mass m.
        com_height_m: CoM height z_c in the standing posture.
        upper_body_mass_kg: U_B of the three-mass model (pelvis, torso, arms, head).
        leg_mass_kg: L_B, the mass of one leg without its foot, lumped at the hip.
        upper_body_com_from_hip_m: r_com, CoM of U_B relative to the hip centre, (3,).
        standing_pelvis_m: pelvis position in the standing posture, (3,).
        standing_torso_pitch_rad, standing_torso_roll_rad: torso inclination standing.
        support_polygon_m: (k, 2) double-support polygon standing.
        sole_x_m, sole_y_m: one sole's extent about its sole site (m).
        ft_height_m: F/T sensor height above the sole.
        com_per_pelvis: (2,) how far the whole-body CoM moves, in x and y, per
            metre the pelvis moves with the feet and the torso orientation held
            (∂c/∂p_pelvis, dimensionless, < 1: the legs move less than the hips;
            0.75 on COMAN). The paper places the CoM at the hip; its three-mass
            model says (U_B + L_B)/m ≈ 0.71.
        ts: control period (s).
        joint_torque_limits_nm: each actuated joint's motor torque limit, actuator order (N·m).
    """

    mass_kg: float
    com_height_m: float
    upper_body_mass_kg: float
    leg_mass_kg: float
    upper_body_com_from_hip_m: FloatArray
    standing_pelvis_m: FloatArray
    standing_torso_pitch_rad: float
    standing_torso_roll_rad: float
    support_polygon_m: FloatArray
    sole_x_m: tuple[float, float]
    sole_y_m: tuple[float, float]
    ft_height_m: float
    com_per_pelvis: FloatArray
    ts: float
    joint_torque_limits_nm: FloatArray


class Stabilizer(ABC):
    """A balance controller: RobotState in, BodyReference out, every ``info.ts`` seconds.

    Subclasses implement :meth:`_start` and :meth:`_step`. The base class
    keeps the last reference and, when a sample's readings are faulty
    (``state.fault``), holds it instead of computing a new one, so that a NaN
    or a glitch never reaches the actuators; it counts such samples and the
    subclass's infeasible QP samples.
    """

    #: The name the command line knows the controller by.
    name: ClassVar[str]

    def __init__(self) -> None:
        self.info: RobotInfo | None = None
        self.infeasible_samples = 0
        self.fault_samples = 0
        self._last: BodyReference | None = None
        self._box: FloatArray | None = None  # the ZMP box, computed once per run
        #: The CoM reference's plan (x, y); a subclass sets its time constant in ``_start``.
        self.com_plan = ReferencePlan(0.0, 0.005, math.inf)

    @classmethod
    def with_robust_strength(cls, strength: float, via: RobustVia = "svd") -> "Stabilizer":
        """A default instance whose EPSAC loops use this SVD-extension strength.

        ``via = "penalty"`` realises the strength as the move penalty that gives
        each loop the same first move instead (:func:`poise.epsac.matched_weight`).
        Controllers without EPSAC have nothing to set and return their default.
        """
        return cls()

    def reset(self, state: RobotState, info: RobotInfo) -> BodyReference:
        """Start from the current state; returns the first reference."""
        self.info = info
        self.infeasible_samples = 0
        self.fault_samples = 0
        self.com_plan = ReferencePlan(0.0, info.ts, math.inf)
        self._box = None
        self._start(state, info)
        self._last = self._step(state)
        return self._last

    def step(self, state: RobotState) -> BodyReference:
        """The reference for this control period."""
        if self._last is None:
            raise RuntimeError(f"{type(self).__name__}.step called before reset")
        if state.fault is not None:
            self.fault_samples += 1
            return self._last
        self._last = self._step(state)
        return self._last

    @abstractmethod
    def _start(self, state: RobotState, info: RobotInfo) -> None:
        """Initialise from the first state."""

    @abstractmethod
    def _step(self, state: RobotState) -> BodyReference:
        """Compute the reference from a good state."""

    def zmp_box(self, margin_m: float) -> FloatArray:
        """[[x_min, y_min], [x_max, y_max]] the ZMP may use: the standing support polygon's box less a margin.

        The standing double-support polygon, not the estimator's polygon of
        the feet loaded now: the feet stay where they stand, and a foot that
        unloads for a moment (a push held sideways) would otherwise halve the
        box at once, leave the CoM outside it and make the bound infeasible
        (measured on the G1: a 50 N push held sideways at the pelvis, which the
        standing posture survives, then threw the robot over). A polygon
        narrower than twice the margin gives its centre.
        """
        assert self.info is not None
        if self._box is None:
            polygon = self.info.support_polygon_m
            low, high = polygon.min(axis=0) + margin_m, polygon.max(axis=0) - margin_m
            centre = 0.5 * (low + high)
            self._box = np.array([np.minimum(low, centre), np.maximum(high, centre)])
        return self._box

    def com_reference(self, state: RobotState, acceleration: FloatArray) -> BodyReference:
        """The pelvis reference that moves the CoM at ``acceleration`` (x, y) from its measured state.

        The next CoM reference is one double-integrator step of the CoM plan
        (:meth:`com_step`); the pelvis makes that step at its standing height,
        the torso upright (:meth:`pelvis_motion`).
        """
        assert self.info is not None
        step, velocity = self.com_step(state, acceleration)
        pelvis, pelvis_velocity, pelvis_acceleration = self.pelvis_motion(state, step, velocity, acceleration)
        return BodyReference(
            pelvis, self.info.standing_torso_pitch_rad, self.info.standing_torso_roll_rad,
            pelvis_velocity_m_s=pelvis_velocity, pelvis_acceleration_m_s2=pelvis_acceleration,
        )

    def com_step(self, state: RobotState, acceleration: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(c_ref − c, ċ_ref) in x and y: the CoM plan's next step under ``acceleration`` (m, m/s)."""
        position, velocity = self.com_plan.step(state.com_m[:2], state.com_velocity_m_s[:2], acceleration)
        return position - state.com_m[:2], velocity

    def pelvis_motion(self, state: RobotState, com_step_m: FloatArray, com_velocity_m_s: FloatArray,
                      com_acceleration_m_s2: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """The pelvis (position, velocity, acceleration), (3,) each, that move the CoM as asked.

        The paper places the CoM at the hip; the legs, whose feet stay put,
        follow the hips only in part, so the pelvis moves by the CoM's step
        over ``info.com_per_pelvis`` (κ = ∂c/∂p_pelvis), at its standing height:
        p_ref = p + Δc/κ, ṗ_ref = ċ_ref/κ, p̈_ref = c̈/κ.
        """
        assert self.info is not None
        kappa = self.info.com_per_pelvis
        pelvis = state.pelvis_position_m.copy()
        pelvis[:2] += com_step_m / kappa
        pelvis[2] = self.info.standing_pelvis_m[2]
        velocity = np.zeros(3)
        velocity[:2] = com_velocity_m_s / kappa
        acceleration = np.zeros(3)
        acceleration[:2] = np.asarray(com_acceleration_m_s2, dtype=float) / kappa
        return pelvis, velocity, acceleration

    def standing_reference(self) -> BodyReference:
        """The standing posture's reference."""
        assert self.info is not None
        return BodyReference(
            pelvis_position_m=self.info.standing_pelvis_m.copy(),
            torso_pitch_rad=self.info.standing_torso_pitch_rad,
            torso_roll_rad=self.info.standing_torso_roll_rad,
        )

