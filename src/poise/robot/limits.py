"""The robot's physical bounds: what a sensor can plausibly read and how fast a joint may be driven.

One place for both sides of issue 12's guards: the estimator rejects a reading
outside them (:mod:`poise.robot.plausibility`), and the simulator's last guard
keeps every joint target inside them (:mod:`poise.robot.target_guard`). The
defaults are physical bounds with a margin of about two over the largest value
measured in normal runs on COMAN (both actuations, 180 N pushes at the neck and
the pelvis for every controller, including the falls), so that no normal run
ever meets them.
"""

from __future__ import annotations

from dataclasses import dataclass

from poise.physics import GRAVITY_M_S2


@dataclass(frozen=True)
class Limits:
    """Bounds on readings and joint targets (SI units).

    Attributes:
        joint_range_tolerance_rad: an encoder may read this far outside its
            joint's range (MuJoCo's limits are soft; measured overshoot is
            well under 0.01 rad) before the reading is a fault.
        max_joint_speed_rad_s: the fastest any joint can move. A joint
            velocity reading above it is a fault, and so is an encoder that
            moved more than this speed allows since the last good sample; a
            joint target moves at most this fast. 50 rad/s: about twice the
            fastest joint measured in a simulated fall (25.7 rad/s, stiff
            joints), five times the motors' rated speeds.
        max_gyro_rad_s: gyro magnitude bound per axis; 35 rad/s is the
            ±2000 °/s full scale of common MEMS gyros (measured at most
            17 rad/s, in a fall).
        max_acc_m_s2: accelerometer bound per axis; 16 g, a common full
            scale (measured at most 87 m/s², in a fall).
        max_foot_force_weights: an ankle F/T force component above this many
            times the robot's weight is a fault (measured at most 5.7 weights,
            the stiff robot's soles hitting the floor).
        quat_norm_tolerance: the IMU quaternion's norm may differ from 1 by this.
    """

    joint_range_tolerance_rad: float = 0.1
    max_joint_speed_rad_s: float = 50.0
    max_gyro_rad_s: float = 35.0
    max_acc_m_s2: float = 16.0 * GRAVITY_M_S2
    max_foot_force_weights: float = 20.0
    quat_norm_tolerance: float = 0.01
