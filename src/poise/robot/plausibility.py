"""Plausibility of sensor readings: every reading checked against what the robot can physically do.

A reading is implausible when it is not finite, when an encoder reads outside
its joint's range (with a tolerance) or moved faster than a joint can since
the last good sample, when a joint velocity, the gyro or the accelerometer
exceed their bounds, when an ankle force exceeds a multiple of the robot's
weight (or a torque that force at the sole's far corner), or when the IMU
quaternion is not of unit norm. Bounds: :class:`poise.robot.limits.Limits`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from poise.physics import GRAVITY_M_S2
from poise.robot.limits import Limits
from poise.robot.model import RobotModel
from poise.types import SensorReadings

FloatArray = NDArray[np.float64]


_NOT_UNIT = "imu_quat is not a unit quaternion"


class Plausibility:
    """The bounds of one robot's readings.

    Args:
        robot: the controller's model (joint ranges, mass, feet).
        limits: the physical bounds (default: the robot spec's).
    """

    def __init__(self, robot: RobotModel, limits: Limits | None = None) -> None:
        self.limits = limits = limits or robot.spec.limits
        tolerance = limits.joint_range_tolerance_rad
        self.joint_low = robot.joint_range[:, 0] - tolerance
        self.joint_high = robot.joint_range[:, 1] + tolerance
        #: the largest ankle force component (N) and torque component (N·m) a sensor may read.
        self.max_force_n = limits.max_foot_force_weights * robot.mass_kg * GRAVITY_M_S2
        lever = max(float(np.linalg.norm(foot.sole_corners[:, :2], axis=1).max()) + foot.spec.ft_height_m
                    for foot in robot.feet)
        self.max_torque_nm = self.max_force_n * lever
        # Every range and bound as one interval per entry of the readings in SensorReadings.values order
        # (|x| ≤ b as −b ≤ x ≤ b): one comparison finds whether anything is out (the common case: nothing).
        joints = len(self.joint_low)
        bounds = np.concatenate((np.full(joints, limits.max_joint_speed_rad_s),
                                 np.full(4, 1.0 + limits.quat_norm_tolerance), np.full(3, limits.max_gyro_rad_s),
                                 np.full(3, limits.max_acc_m_s2), np.full(6, self.max_force_n),
                                 np.full(6, self.max_torque_nm)))
        self._low = np.concatenate((self.joint_low, -bounds))
        self._high = np.concatenate((self.joint_high, bounds))

    def fault(self, readings: SensorReadings, last_positions_rad: FloatArray | None = None,
              elapsed_s: float = 0.0) -> str | None:
        """What is implausible about ``readings``, or None.

        ``last_positions_rad`` are the encoders of the last good sample,
        ``elapsed_s`` seconds ago: no joint may have moved further than
        ``max_joint_speed_rad_s`` allows in that time.

        Raises:
            ConfigError: a field of ``readings`` that is no array of numbers of its shape
                (:meth:`~poise.types.SensorReadings.check_shapes`).
        """
        lim = self.limits
        try:
            values = readings.values()
            well_formed = values.shape == self._low.shape and values.dtype.kind in "fiu"
        except (TypeError, ValueError):  # ragged, or something that is no array
            well_formed = False
        if not well_formed:
            readings.check_shapes(len(self.joint_low))  # a program's mistake: named (ConfigError)
            values = readings.values()
        q = readings.joint_positions_rad
        jumped = False
        if last_positions_rad is not None:
            jump = float(np.abs(q - last_positions_rad).max())
            jumped = jump > lim.max_joint_speed_rad_s * elapsed_s
        if (jumped or not np.isfinite(values).all()
                or ((values < self._low) | (values > self._high)).any()):
            return self._first_fault(readings, jump if jumped else 0.0, elapsed_s)
        return None if self._unit_norm(readings.imu_quat) else _NOT_UNIT  # its entries are in the intervals

    def _first_fault(self, readings: SensorReadings, jump: float, elapsed_s: float) -> str | None:
        """What :meth:`fault` reports, the checks one by one in order (``jump``: the encoders' jump, rad,
        if it is too large, else 0)."""
        lim = self.limits
        fault = readings.first_non_finite()
        if fault is not None:
            return fault
        q = readings.joint_positions_rad
        if ((q < self.joint_low) | (q > self.joint_high)).any():
            return "joint_positions_rad outside the joint range"
        if jump > 0.0:
            return f"joint_positions_rad jumped {jump:.3g} rad in {elapsed_s:.3g} s"
        bounds = (("joint_velocities_rad_s", lim.max_joint_speed_rad_s), ("imu_gyro_rad_s", lim.max_gyro_rad_s),
                  ("imu_acc_m_s2", lim.max_acc_m_s2), ("foot_forces_n", self.max_force_n),
                  ("foot_torques_nm", self.max_torque_nm))
        for name, bound in bounds:
            largest = float(np.abs(getattr(readings, name)).max())
            if largest > bound:
                return f"{name} reads {largest:.3g}, beyond {bound:.3g}"
        quat = readings.imu_quat
        if np.abs(quat).max() > 1.0 + lim.quat_norm_tolerance or not self._unit_norm(quat):
            return _NOT_UNIT
        return None

    def _unit_norm(self, quat: FloatArray) -> bool:
        """Whether the IMU quaternion's norm is 1 within the tolerance (‖q‖ = √(q·q), as ``np.linalg.norm``)."""
        return not abs(math.sqrt(float(quat @ quat)) - 1.0) > self.limits.quat_norm_tolerance
