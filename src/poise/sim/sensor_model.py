"""What the sensors deliver: the simulated robot's readings with noise, delay and faults.

- Noise: independent Gaussian samples on every reading, from the scenario's
  seed (the same seed, the same noise). The IMU's orientation error is a
  small random rotation, the others additive.
- Delay: every reading arrives ``delay_s`` late (rounded to control periods),
  as through a slow bus; until then the first reading is repeated.
- Faults model what real sensors do now and then: a NaN from a dropped
  packet, a spike from an encoder glitch. The controllers must keep them from
  reaching the actuators (:class:`poise.control.base.Stabilizer` holds its
  last reference on a faulty sample).
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace

import mujoco
import numpy as np

from poise.config import SensorFaultConfig, SensorNoiseConfig
from poise.types import SensorReadings


class SensorModel:
    """Applies a scenario's noise, delay and faults to clean readings.

    Args:
        noise: noise levels and delay.
        fault: an optional glitch.
        control_dt_s: the sampling period (s), for the delay.
        seed: the random seed.
    """

    def __init__(self, noise: SensorNoiseConfig | None = None, fault: SensorFaultConfig | None = None,
                 control_dt_s: float = 0.005, seed: int = 0) -> None:
        self.noise = noise or SensorNoiseConfig()
        self.fault = fault
        self._rng = np.random.default_rng(seed)
        self._queue: deque[SensorReadings] = deque()
        self._delay = int(round(self.noise.delay_s / control_dt_s))

    def deliver(self, readings: SensorReadings) -> SensorReadings:
        """The readings as the controller receives them now."""
        self._queue.append(self._noisy(readings))
        delivered = self._queue[0] if len(self._queue) <= self._delay else self._queue.popleft()
        if delivered.time_s != readings.time_s:  # a delayed sample arrives now
            delivered = replace(delivered, time_s=readings.time_s)
        return self._faulty(delivered)

    def _noisy(self, readings: SensorReadings) -> SensorReadings:
        n = self.noise
        if not any((n.encoder_rad, n.encoder_velocity_rad_s, n.imu_angle_rad, n.gyro_rad_s, n.force_n, n.torque_nm)):
            return readings
        rng = self._rng
        quat = readings.imu_quat.copy()
        if n.imu_angle_rad:
            turn, rotated = np.zeros(4), np.zeros(4)
            error = rng.normal(size=3) * n.imu_angle_rad  # a small rotation vector, rad
            mujoco.mju_axisAngle2Quat(turn, error / max(np.linalg.norm(error), 1e-300), float(np.linalg.norm(error)))
            mujoco.mju_mulQuat(rotated, quat, turn)
            quat = rotated
        # One draw for every reading, split in the order of separate draws (the same numbers: a Generator's
        # normals are one stream), and the readings built directly (dataclasses.replace costs more).
        positions, velocities = readings.joint_positions_rad, readings.joint_velocities_rad_s
        p = positions.size
        v = p + velocities.size  # where each reading's draws end: p, v, v + 3, v + 9, v + 15
        draws = rng.normal(size=v + 15)
        return SensorReadings(
            time_s=readings.time_s,
            joint_positions_rad=positions + draws[:p].reshape(positions.shape) * n.encoder_rad,
            joint_velocities_rad_s=velocities + draws[p:v].reshape(velocities.shape) * n.encoder_velocity_rad_s,
            imu_quat=quat,
            imu_gyro_rad_s=readings.imu_gyro_rad_s + draws[v : v + 3] * n.gyro_rad_s,
            imu_acc_m_s2=readings.imu_acc_m_s2,
            foot_forces_n=readings.foot_forces_n + draws[v + 3 : v + 9].reshape(2, 3) * n.force_n,
            foot_torques_nm=readings.foot_torques_nm + draws[v + 9 :].reshape(2, 3) * n.torque_nm,
        )

    def _faulty(self, readings: SensorReadings) -> SensorReadings:
        fault = self.fault
        if fault is None or not (fault.at_s <= readings.time_s < fault.at_s + fault.duration_s):
            return readings
        clean = getattr(readings, fault.reading)
        faulty = np.full_like(clean, np.nan) if fault.kind == "nan" else clean + fault.magnitude
        return replace(readings, **{fault.reading: faulty})
