"""Plausibility of sensor readings: every reading checked against what the robot can physically do.

A reading is implausible when it is not finite, when an encoder reads outside
its joint's range (with a tolerance) or moved faster than a joint can since
the last good sample, when a joint velocity, the gyro or the accelerometer
exceed their bounds, when an ankle force exceeds a multiple of the robot's
weight (or a torque that force at the sole's far corner), or when the IMU
quaternion is not of unit norm. Bounds: :class:`poise.robot.limits.Limits`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from poise.physics import GRAVITY_M_S2
from poise.robot.limits import Limits
from poise.robot.model import RobotModel
from poise.types import SensorReadings

FloatArray = NDArray[np.float64]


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

    def fault(self, readings: SensorReadings, last_positions_rad: FloatArray | None = None,
              elapsed_s: float = 0.0) -> str | None:
        """What is implausible about ``readings``, or None.

        ``last_positions_rad`` are the encoders of the last good sample,
        ``elapsed_s`` seconds ago: no joint may have moved further than
        ``max_joint_speed_rad_s`` allows in that time.
        """
        fault = readings.first_non_finite()
        if fault is not None:
            return fault
        lim = self.limits
        q = readings.joint_positions_rad
        if ((q < self.joint_low) | (q > self.joint_high)).any():
            return "joint_positions_rad outside the joint range"
        if last_positions_rad is not None:
            jump = float(np.abs(q - last_positions_rad).max())
            if jump > lim.max_joint_speed_rad_s * elapsed_s:
                return f"joint_positions_rad jumped {jump:.3g} rad in {elapsed_s:.3g} s"
        bounds = (("joint_velocities_rad_s", lim.max_joint_speed_rad_s), ("imu_gyro_rad_s", lim.max_gyro_rad_s),
                  ("imu_acc_m_s2", lim.max_acc_m_s2), ("foot_forces_n", self.max_force_n),
                  ("foot_torques_nm", self.max_torque_nm))
        for name, bound in bounds:
            largest = float(np.abs(getattr(readings, name)).max())
            if largest > bound:
                return f"{name} reads {largest:.3g}, beyond {bound:.3g}"
        quat = readings.imu_quat
        if np.abs(quat).max() > 1.0 + lim.quat_norm_tolerance or \
                abs(float(np.linalg.norm(quat)) - 1.0) > lim.quat_norm_tolerance:
            return "imu_quat is not a unit quaternion"
        return None
