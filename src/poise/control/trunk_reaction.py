"""The trunk's reaction on the feet: how far a hip-driven angular acceleration moves the ZMP.

Turning the upper body U_B about the hips with angular acceleration α, the
pelvis held by the legs, accelerates U_B's CoM (a height r_z above the hip
centre, the hips at z_h) horizontally by α·r_z; the floor carries the moment
of that motion, so the ZMP moves by (the sagittal plane; the ZMP equation
p = c − Σ mᵢ zᵢ ẍᵢ / (m g))

.. math::

    \\Delta p_x = -k\\,\\Delta\\alpha_\\text{pitch},\\qquad
    \\Delta p_y = +k\\,\\Delta\\alpha_\\text{roll},\\qquad
    k = \\frac{m_{UB}\\, r_z\\, (z_h + r_z)}{m\\, g}

(pitch positive turns the top toward +x, roll positive toward −y; U_B's own
rotational inertia is left out: it adds to k, so the bound below is a little
loose). COMAN: k = 8.2 mm per rad/s², so the attitude loop's 20 rad/s² bound
alone lets the trunk move the ZMP 16 cm, more than the distance from the ankle
to either edge of the soles (13 cm ahead, 7 cm behind). :func:`acceleration_bounds` keeps the change of
α from one period to the next within what the measured ZMP's distance to the
soles' edges allows. On one foot the bound yields (:class:`poise.control.attitude.AttitudeController`):
the standing soles are not the support there.
"""

from __future__ import annotations

import math

from poise.physics import GRAVITY_M_S2
from poise.types import RobotInfo


def reaction_lever_m(info: RobotInfo) -> float:
    """k (m of ZMP shift per rad/s² of trunk angular acceleration about the hips), from the three-mass model."""
    rise = float(info.upper_body_com_from_hip_m[2])
    hip_height = float(info.standing_pelvis_m[2])
    return info.upper_body_mass_kg * rise * (hip_height + rise) / (info.mass_kg * GRAVITY_M_S2)


def acceleration_bounds(zmp_m: float, low_m: float, high_m: float, last_rad_s2: float, lever_m: float,
                        sign: float, relax: float = 0.0) -> tuple[float, float]:
    """The angular accelerations (rad/s², low, high) whose change from ``last_rad_s2`` keeps the ZMP in [low, high].

    Δp = sign·k·Δα along the axis (sign −1 for pitch and x, +1 for roll and y);
    a ZMP already beyond an edge leaves no room toward it (and no push back
    either: the bound only forbids making it worse). At an edge that holds
    the last acceleration α for as long as the ZMP stays there; ``relax``
    (0 ≤ r ≤ 1, per period) lets it ease toward zero all the same, to
    (1 − r)·α: a first-order release with time constant T_s/r. A NaN ZMP
    (no foot loaded) bounds nothing.
    """
    if not math.isfinite(zmp_m):
        return -math.inf, math.inf
    room_high, room_low = max(high_m - zmp_m, 0.0) / lever_m, max(zmp_m - low_m, 0.0) / lever_m
    if sign > 0:
        low, high = last_rad_s2 - room_low, last_rad_s2 + room_high
    else:
        low, high = last_rad_s2 - room_high, last_rad_s2 + room_low
    eased = (1.0 - relax) * last_rad_s2  # between the last acceleration and zero
    return min(low, eased), max(high, eased)


#: A foot bearing less than this share of the robot's weight leaves it on one foot (single support).
SINGLE_SUPPORT_LOAD_FRACTION = 0.1
