"""The run log: every signal, true and estimated, once per control period."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from poise.io import atomic_output

#: Channel name → (shape of one sample, meaning and unit). "true" is simulator
#: ground truth (for checking only), "est" what the estimator made of the sensors.
CHANNELS: dict[str, tuple[tuple[int | str | None, ...], str]] = {
    "time_s": ((), "time (s)"),
    "com_true_m": ((3,), "whole-body CoM, truth (m)"),
    "com_velocity_true_m_s": ((3,), "CoM velocity, truth (m/s)"),
    "com_est_m": ((3,), "CoM, estimated (m)"),
    "com_velocity_est_m_s": ((3,), "CoM velocity, estimated (m/s)"),
    "zmp_true_m": ((2,), "centre of pressure of the floor contact forces, truth (m)"),
    "zmp_est_m": ((2,), "ZMP from the ankle F/T sensors (m)"),
    "zmp_margin_est_m": ((), "distance of the measured ZMP inside the support polygon (m, < 0 outside)"),
    "torso_pitch_true_rad": ((), "torso pitch, truth (rad, forward +)"),
    "torso_roll_true_rad": ((), "torso roll, truth (rad, + about +x: leaning right)"),
    "torso_pitch_est_rad": ((), "torso pitch, estimated (rad)"),
    "torso_roll_est_rad": ((), "torso roll, estimated (rad)"),
    "torso_pitch_rate_est_rad_s": ((), "torso pitch rate, estimated (rad/s)"),
    "support_tilt_est_rad": ((2,), "soles' (pitch, roll) from the IMU and the leg encoders: the feet rocking (rad)"),
    "torso_roll_rate_est_rad_s": ((), "torso roll rate, estimated (rad/s)"),
    "pelvis_ref_m": ((3,), "pelvis position reference (m; NaN for a whole-body planner: no body reference)"),
    "torso_pitch_ref_rad": ((), "torso pitch reference (rad; NaN for a whole-body planner)"),
    "torso_roll_ref_rad": ((), "torso roll reference (rad; NaN for a whole-body planner)"),
    "joint_positions_rad": ((None,), "joint encoders (rad), actuator order"),
    "joint_targets_rad": ((None,), "joint targets as they reach the joints, after the last guard (rad):"
                                   " series-elastic, the IK solution plus the commanded motion's torques over k_p;"
                                   " stiff, the motors' constraint target at the period's end (the IK reference"
                                   " plus its lead)"),
    "joint_torques_nm": ((None,), "torque each joint's actuator applies (N·m): series-elastic, the servo's;"
                                  " stiff, the joint motor's constraint force"),
    "push_force_n": ((3,), "applied push force (N)"),
    "ball_momentum_ns": ((3,), "ball linear momentum (N s)"),
    "contact_force_z_n": ((), "total vertical floor force on the robot (N)"),
    "foot_loads_n": ((2,), "vertical load on each foot from its F/T sensor, left, right (N)"),
    "ik_error_m": ((), "largest foot position residual of the IK (m; NaN for a whole-body planner: no IK)"),
    "estimator_us": ((), "estimator time (µs)"),
    "controller_us": ((), "stabilizer time, or a whole-body planner's planning time (µs)"),
    "ik_us": ((), "inverse kinematics and servo command time (µs; the servo command alone for a planner)"),
    "sensor_fault": ((), "readings flagged faulty this sample (0/1)"),
    "qp_infeasible": ((), "the stabilizer's QP was infeasible this sample (0/1)"),
    "target_guarded": ((), "the last guard changed a joint target this period: non-finite, out of range"
                           " or too fast (0/1)"),
    "qpos": (("nq",), "the simulator's full configuration, for replay and video"),
}


class RunLog:
    """Preallocated arrays, one row per control period.

    Args:
        samples: the most rows the run can produce.
        joints: number of actuated joints (the size of ``None`` entries).
        nq: size of the simulator's configuration (the size of ``"nq"`` entries).
    """

    def __init__(self, samples: int, joints: int, nq: int) -> None:
        self._arrays: dict[str, NDArray[np.float64]] = {}
        sizes = {None: joints, "nq": nq}
        for name, (shape, _) in CHANNELS.items():
            full = tuple(sizes[s] if s in sizes else s for s in shape)
            self._arrays[name] = np.full((samples, *full), np.nan)
        self.rows = 0

    def record(self, values: Mapping[str, object]) -> None:
        """Append one row; every channel must be given."""
        row = self.rows
        for name, array in self._arrays.items():
            array[row] = values[name]
        self.rows += 1

    def arrays(self) -> dict[str, NDArray[np.float64]]:
        """The recorded rows of every channel."""
        return {name: array[: self.rows] for name, array in self._arrays.items()}


def save_log(path: Path, arrays: Mapping[str, NDArray[np.float64]], metadata: Mapping[str, object]) -> None:
    """Write the log as ``.npz`` (channels plus a JSON ``metadata`` string), atomically."""
    import json

    with atomic_output(Path(path)) as tmp:
        with open(tmp, "wb") as handle:
            np.savez_compressed(handle, metadata=np.array(json.dumps(dict(metadata))), **arrays)
