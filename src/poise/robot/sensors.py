"""What a real humanoid measures: joint encoders, a pelvis IMU, ankle F/T sensors."""

from __future__ import annotations

import mujoco
import numpy as np

from poise.robot.model import RobotModel
from poise.types import SensorReadings

class SensorReader:
    """Reads a RobotModel's sensors out of a MuJoCo state.

    The encoders read the actuated joints' positions and velocities (what
    MuJoCo's jointpos/jointvel sensors return, without needing one per joint);
    IMU and F/T come from the spec's sensors in ``data.sensordata``.
    """

    def __init__(self, robot: RobotModel) -> None:
        self._robot = robot
        self._force = np.concatenate([np.arange(f.force_adr, f.force_adr + 3) for f in robot.feet])
        self._torque = np.concatenate([np.arange(f.torque_adr, f.torque_adr + 3) for f in robot.feet])

    def read(self, data: mujoco.MjData) -> SensorReadings:
        """The current sample (copies)."""
        s = data.sensordata
        r = self._robot
        return SensorReadings(
            time_s=float(data.time),
            joint_positions_rad=data.qpos[r.joint_qpos],
            joint_velocities_rad_s=data.qvel[r.joint_dof],
            imu_quat=s[r.imu_quat_adr : r.imu_quat_adr + 4].copy(),
            imu_gyro_rad_s=s[r.imu_gyro_adr : r.imu_gyro_adr + 3].copy(),
            imu_acc_m_s2=s[r.imu_acc_adr : r.imu_acc_adr + 3].copy(),
            foot_forces_n=s[self._force].reshape(2, 3),
            foot_torques_nm=s[self._torque].reshape(2, 3),
        )
