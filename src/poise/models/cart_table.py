"""The cart-table model of the ZMP (Kajita et al., 2003; the seed's equation 13).

A cart of the robot's mass runs on a massless table of height z_c: with the
CoM at x and its acceleration ẍ as the input, the ZMP is

.. math::

    p = x - \\frac{z_c}{g}\\,\\ddot x,

so ẋ = A x + B u with x = [x, ẋ], A = [[0, 1], [0, 0]], B = [0, 1],
C = [1, 0], D = −z_c/g.
"""

from __future__ import annotations

from poise.epsac import LinearModel
from poise.epsac.validation import require_positive
from poise.physics import GRAVITY_M_S2


def cart_table_model(com_height_m: float, ts: float, gravity_m_s2: float = GRAVITY_M_S2) -> LinearModel:
    """The discrete (ZOH) cart-table model.

    Args:
        com_height_m: CoM height z_c above the ground, m (> 0).
        ts: sample time, s (> 0).
        gravity_m_s2: gravitational acceleration g, m/s².

    Returns:
        The plant with input CoM acceleration (m/s²) and output ZMP (m).
    """
    require_positive("com_height_m", com_height_m)
    return LinearModel.from_state_space([[0, 1], [0, 0]], [0, 1], [1, 0], -com_height_m / gravity_m_s2, ts)
