"""Tilts and rotations: a body's pitch and roll, their rates, and the rotation of a pitch and roll.

Pitch θ = atan2(z_x, z_z) and roll φ = atan2(−z_y, z_z) of a body's z axis in
the world (pitch positive leaning forward, roll positive about +x, the top
moving to the robot's right). Plain numpy: no simulator involved.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def torso_angles(rotation: FloatArray) -> tuple[float, float]:
    """(pitch, roll) of a body whose world rotation matrix is ``rotation`` (3 × 3)."""
    zx, zy, zz = rotation[0, 2], rotation[1, 2], rotation[2, 2]
    return math.atan2(zx, zz), math.atan2(-zy, zz)


def tilt_rates(z_axis: FloatArray, omega: FloatArray) -> tuple[float, float]:
    """d/dt of (atan2(z_x, z_z), atan2(−z_y, z_z)) for a z axis turning at ω (ż = ω × z)."""
    zx, zy, zz = float(z_axis[0]), float(z_axis[1]), float(z_axis[2])
    wx, wy, wz = float(omega[0]), float(omega[1]), float(omega[2])
    dx, dy, dz = wy * zz - wz * zy, wz * zx - wx * zz, wx * zy - wy * zx
    return (zz * dx - zx * dz) / (zx * zx + zz * zz), -(zz * dy - zy * dz) / (zy * zy + zz * zz)


def rotation_from_pitch_roll(pitch_rad: float, roll_rad: float) -> FloatArray:
    """The heading-free tilt whose z axis has the given pitch and roll.

    With the estimator's definitions pitch = atan2(z_x, z_z) and
    roll = atan2(−z_y, z_z), the z axis is ∝ (tan pitch, −tan roll, 1); the
    x axis is world x made orthogonal to it, and y = z × x.
    """
    # Plain floats: this runs every control tick and numpy's small-array calls cost ~10 µs each.
    zx, zy = math.tan(pitch_rad), -math.tan(roll_rad)
    norm = math.sqrt(zx * zx + zy * zy + 1.0)
    zx, zy, zz = zx / norm, zy / norm, 1.0 / norm
    xx, xy, xz = 1.0 - zx * zx, -zx * zy, -zx * zz  # world x minus its z component
    norm = math.sqrt(xx * xx + xy * xy + xz * xz)
    xx, xy, xz = xx / norm, xy / norm, xz / norm
    yx, yy, yz = zy * xz - zz * xy, zz * xx - zx * xz, zx * xy - zy * xx  # z × x
    return np.array([[xx, yx, zx], [xy, yy, zy], [xz, yz, zz]])


def rotation_error(target: FloatArray, current: FloatArray) -> FloatArray:
    """½·vee(R* Rᵀ − R R*ᵀ): sin(angle)·axis of target·currentᵀ (world frame, rad).

    Exact at zero and first-order accurate near it, which is what Newton needs.
    """
    m = (target @ current.T).tolist()  # plain floats: three differences
    return np.array([0.5 * (m[2][1] - m[1][2]), 0.5 * (m[0][2] - m[2][0]), 0.5 * (m[1][0] - m[0][1])])
