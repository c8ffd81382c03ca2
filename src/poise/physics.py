"""What physics allows a standing biped with its feet flat: the bounds every result is set against.

Linear inverted pendulum of mass m and CoM height z, ω = √(g/z), the ZMP p
inside the support polygon. The capture point ξ = c + ċ/ω obeys
ξ̇ = ω(ξ − p) + F/(mω) under a horizontal force F at the CoM's height, so
with the ZMP held at the polygon's edge, a distance d ahead of the CoM,

- an impulsive push is recoverable while ∫F(t)·e^{−ωt} dt ≤ m·ω·d (t from
  its onset): a push of impulse J and time profile with weight
  w = ∫F e^{−ωt} dt / J is recoverable while J ≤ m·ω·d / w;
- a push at height h above the floor turns the robot about its ankles as a
  push h/z times larger at the CoM: the bound is that at the CoM times z/h;
- a constant force F at height h is held while F·h ≤ m·g·d (the ZMP inside
  the foot, the CoM still).

reference/coman/push-bounds.md works these out for COMAN.
"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

#: g (m/s²).
GRAVITY_M_S2 = 9.81

#: A position or velocity: one number, or an array of them (a time series, a vector).
Length = TypeVar("Length", float, NDArray[np.float64])


def pendulum_rate(com_height_m: float) -> float:
    """ω = √(g/z) (1/s) of a linear inverted pendulum of CoM height z (m)."""
    if not com_height_m > 0.0:
        raise ValueError(f"com_height_m must be > 0; got {com_height_m!r}")
    return math.sqrt(GRAVITY_M_S2 / com_height_m)


def capture_point(com_m: Length, com_velocity_m_s: Length, omega: float) -> Length:
    """ξ = c + ċ/ω (m): where the ZMP must go for the pendulum to come to rest over it.

    Args:
        com_m: c, the CoM's horizontal position (m), along an axis or as vectors.
        com_velocity_m_s: ċ (m/s), shaped as ``com_m``.
        omega: ω = √(g/z) (1/s), :func:`pendulum_rate`.
    """
    return com_m + com_velocity_m_s / omega


def half_sine_weight(duration_s: float, omega: float) -> float:
    """w = ∫₀ᵀ sin(πt/T)·e^{−ωt} dt / ∫₀ᵀ sin(πt/T) dt = π²(1 + e^{−ωT}) / (2(ω²T² + π²)).

    0.80 for T = 0.1 s on COMAN (ω = 4.47 1/s): a short push counts as most of its impulse.
    """
    if not (duration_s > 0.0 and omega > 0.0):
        raise ValueError(f"duration_s and omega must be > 0; got {duration_s!r}, {omega!r}")
    wt = omega * duration_s
    return math.pi**2 * (1.0 + math.exp(-wt)) / (2.0 * (wt * wt + math.pi**2))


def impulse_bound_ns(mass_kg: float, com_height_m: float, edge_distance_m: float, push_height_m: float,
                     weight: float = 1.0) -> float:
    """The largest recoverable push impulse (N·s): m·ω·d/w at the CoM's height, times z/h at height h.

    Args:
        mass_kg: m.
        com_height_m: z.
        edge_distance_m: d, from the CoM's ground projection to the polygon's edge along the push.
        push_height_m: h, the push point's height above the floor.
        weight: w of the push's time profile (1: an instantaneous push; :func:`half_sine_weight`).
    """
    omega = pendulum_rate(com_height_m)
    return mass_kg * omega * edge_distance_m / weight * com_height_m / push_height_m


def held_force_bound_n(mass_kg: float, edge_distance_m: float, push_height_m: float) -> float:
    """The largest constant horizontal force (N) held with the feet flat and the CoM still: m·g·d/h."""
    return mass_kg * GRAVITY_M_S2 * edge_distance_m / push_height_m
