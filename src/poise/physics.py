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
  the foot, the CoM still);
- the same force reaching F along a ramp of T seconds, from the CoM at rest
  over the ankles, with the ZMP at the edge δ seconds after the onset (a
  controller's reaction), is held while
  F·h ≤ m·g·d·e^{−ωδ}·ωT/(1 − e^{−ωT}) (:func:`held_force_onset_bound_n`):
  the ramp's early part, while the ZMP is already ahead of the force's
  offset, sends ξ back; the delay lets it run forward.

A rigid body rocking on one edge of its feet that lands on the other keeps a
share of its kinetic energy fixed by its inertia and the feet's geometry
(:func:`inelastic_landing_share`): what tipping over that edge then costs,
m·g·(√(z² + d²) − z), it either still has or not.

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


def held_force_onset_bound_n(mass_kg: float, com_height_m: float, edge_distance_m: float, push_height_m: float,
                             ramp_s: float, delay_s: float, opposite_edge_m: float = math.inf) -> float:
    """The largest force (N) an ankle strategy holds from a standing start.

    F·h ≤ m·g·d·e^{−ωδ}·ωT/(1 − e^{−ωT}), and F·h ≤ m·g·(d + b) with the CoM
    at the opposite edge, b behind it.

    The force rises linearly over T = ``ramp_s`` from zero and is then held;
    the CoM starts at rest over the ankles and the ZMP stays under it until
    δ = ``delay_s``, then sits at the edge, d ahead. With e(t) = F(t)·h/(m g)
    the force's offset, ξ̇ = ω(ξ − p + e); ξ(0) = 0, and the push is held iff
    ξ(t*) ≤ d − e at t* = max(T, δ), when e and p have stopped changing:
    ∫₀^{t*} ω(e(s) − p(s)) e^{−ωs} ds ≤ (d − e)·e^{−ωt*}, which is
    e·(1 − e^{−ωT})/(ωT) ≤ d·e^{−ωδ} for every T, δ ≥ 0. T → 0 gives m·g·d·e^{−ωδ}/h,
    the static :func:`held_force_bound_n` at δ = 0 and below it after. A slow ramp
    raises the first bound without limit; the second, the CoM held at the
    opposite edge, caps it.

    Args:
        mass_kg: m.
        com_height_m: z (ω = √(g/z)).
        edge_distance_m: d, from the CoM's ground projection to the polygon's edge along the push.
        push_height_m: h, the push point's height above the floor.
        ramp_s: T ≥ 0.
        delay_s: δ ≥ 0.
        opposite_edge_m: b, from the CoM's ground projection to the polygon's opposite edge (inf: no cap).
    """
    if not (ramp_s >= 0.0 and delay_s >= 0.0):
        raise ValueError(f"ramp_s and delay_s must be >= 0; got {ramp_s!r}, {delay_s!r}")
    omega = pendulum_rate(com_height_m)
    omega_t = omega * ramp_s
    ramp_gain = omega_t / -math.expm1(-omega_t) if omega_t > 0.0 else 1.0
    onset = held_force_bound_n(mass_kg, edge_distance_m, push_height_m) * math.exp(-omega * delay_s) * ramp_gain
    return min(onset, held_force_bound_n(mass_kg, edge_distance_m + opposite_edge_m, push_height_m))


def inelastic_landing_share(inertia_kg_m2: float, mass_kg: float, com_height_m: float, pivot_m: float,
                            landing_m: float) -> float:
    """The share of its kinetic energy a rigid body keeps when, rocking about one edge of its feet, it lands on the
    opposite edge without bouncing or slipping (a rocking block's impact).

    The body turns at ω about the pivot edge, a distance a = ``pivot_m`` ahead of the CoM's ground projection, and
    lands on the edge b = ``landing_m`` behind it, the CoM z = ``com_height_m`` above both. The impulse acts at the
    landing edge, so the angular momentum about that edge is kept: with r₁ = (−a, z) and r₂ = (b, z) from the
    edges to the CoM, (I_c + m·r₂·r₁)·ω⁻ = (I_c + m·|r₂|²)·ω⁺, and the kinetic energy keeps

    .. math::

        \\frac{(I_c + m(z^2 - a b))^2}{(I_c + m(z^2 + a^2))\\,(I_c + m(z^2 + b^2))}

    of itself, I_c the body's moment of inertia about its CoM for the axis of the rocking (kg·m²); symmetric in a and
    b. A plastic impact loses the most a rigid body's landing can: the floor's impulses act upward at or ahead of
    the landing edge (and friction at the floor's height), so none lowers the angular momentum about that edge, and
    keeping all of it, with no rebound, is the least kinetic energy left; a bounce keeps more. Valid while
    I_c + m(z² − ab) > 0, for a body tall for its feet: a low, wide one does not go on turning about the landing
    edge.

    Raises:
        ValueError: the body would not go on turning about the landing edge.
    """
    lever = inertia_kg_m2 + mass_kg * (com_height_m ** 2 - pivot_m * landing_m)
    if not lever > 0.0:
        raise ValueError(f"a body with I_c + m(z² − ab) = {lever!r} kg·m² does not turn on about its landing edge")
    about_pivot = inertia_kg_m2 + mass_kg * (com_height_m ** 2 + pivot_m ** 2)
    about_landing = inertia_kg_m2 + mass_kg * (com_height_m ** 2 + landing_m ** 2)
    return lever * lever / (about_pivot * about_landing)
