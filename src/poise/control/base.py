"""The Stabilizer interface: the balance controllers that command the body, through the IK.

A stabilizer reads the estimated :class:`~poise.types.RobotState` once per
control period and returns a :class:`~poise.types.BodyReference` (pelvis
position, torso pitch and roll) for the inverse kinematics. It knows nothing
of MuJoCo: what it may know of the robot is in :class:`~poise.types.RobotInfo`.

A new stabilizer subclasses :class:`Stabilizer`, names itself, and
implements ``_start`` and ``_step``; ``poise.register_controller`` makes it
known to scenarios and the command line (``examples/custom_stabilizer.py``).
A controller that commands the joints itself, without the IK, is a
:class:`~poise.control.whole_body.WholeBodyPlanner` instead; both are
:class:`~poise.control.controller.Controller` s.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from poise.control.controller import Controller
from poise.control.plan import ReferencePlan
from poise.control.rocking import EDGE_TOLERANCE_M
from poise.physics import capture_point, pendulum_rate
from poise.types import BodyReference, RobotInfo, RobotState

FloatArray = NDArray[np.float64]


class Stabilizer(Controller[BodyReference]):
    """A balance controller: RobotState in, BodyReference out, every ``info.ts`` seconds.

    Subclasses implement :meth:`_start` and :meth:`_step`. The base class
    keeps the last reference and, when a sample's readings are faulty
    (``state.fault``), holds it instead of computing a new one, so that a NaN
    or a glitch never reaches the actuators. A subclass with a QP says after
    each step whether it was infeasible (:meth:`qp_infeasible`); the
    reference carries that flag (``BodyReference.qp_infeasible``).
    """

    def __init__(self) -> None:
        super().__init__()
        self._box: FloatArray | None = None  # the ZMP box, computed once per run
        self._standing_extent: tuple[float, float, float, float] | None = None
        #: The CoM reference's plan (x, y); a subclass sets its time constant in ``_start``.
        self.com_plan = ReferencePlan(0.0, 0.005, math.inf)

    def reset(self, state: RobotState, info: RobotInfo) -> BodyReference:
        """Start from the current state; returns the first reference."""
        self.com_plan = ReferencePlan(0.0, info.ts, math.inf)
        self._box = self._standing_extent = None
        return super().reset(state, info)

    def step(self, state: RobotState) -> BodyReference:
        """The reference for this control period (the last one again if ``state.fault``)."""
        reference = super().step(state)
        if state.fault is None and self.qp_infeasible():
            return replace(reference, qp_infeasible=True)
        return reference

    def qp_infeasible(self) -> bool:
        """Whether the last step's QP had no solution inside its bounds (False for a stabilizer without one)."""
        return False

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
        if self._box is None:
            x_min, y_min, x_max, y_max = self._standing_box()
            low, high = np.array([x_min, y_min]) + margin_m, np.array([x_max, y_max]) - margin_m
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
        """(c_ref − c, ċ_ref) in x and y: the CoM plan's next step under ``acceleration`` (m, m/s).

        A plan with a saturated time constant relaxes with it while the ankles
        are saturated (:meth:`ankles_saturated`).
        """
        plan = self.com_plan
        saturated = plan.saturated_memory != plan.memory and self.ankles_saturated(state)
        position, velocity = plan.step(state.com_m[:2], state.com_velocity_m_s[:2], acceleration, saturated)
        return position - state.com_m[:2], velocity

    def ankles_saturated(self, state: RobotState, zmp_tolerance_m: float = EDGE_TOLERANCE_M,
                         capture_tolerance_m: float = 0.01) -> bool:
        """Whether the ankles can no longer hold the robot: the measured ZMP at the feet's edge (within
        ``zmp_tolerance_m`` of the standing polygon's box, or unmeasured) and the capture point
        ξ = c + ċ/ω within ``capture_tolerance_m`` of that box's edge or beyond it (m).

        There the feet are about to rock, or rock, and only the posture's own
        resistance is left.
        """
        assert self.info is not None
        x_min, y_min, x_max, y_max = self._standing_box()
        zx, zy = float(state.zmp_m[0]), float(state.zmp_m[1])
        inside = (x_min + zmp_tolerance_m < zx < x_max - zmp_tolerance_m
                  and y_min + zmp_tolerance_m < zy < y_max - zmp_tolerance_m)  # False for a NaN
        if inside:
            return False
        omega = pendulum_rate(self.info.com_height_m)
        xi_x, xi_y = (float(capture_point(state.com_m[k], state.com_velocity_m_s[k], omega)) for k in range(2))
        return not (x_min + capture_tolerance_m < xi_x < x_max - capture_tolerance_m
                    and y_min + capture_tolerance_m < xi_y < y_max - capture_tolerance_m)

    def _standing_box(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the standing support polygon (m), computed once per run."""
        assert self.info is not None
        if self._standing_extent is None:
            polygon = self.info.support_polygon_m
            low, high = polygon.min(axis=0), polygon.max(axis=0)
            self._standing_extent = (float(low[0]), float(low[1]), float(high[0]), float(high[1]))
        return self._standing_extent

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

