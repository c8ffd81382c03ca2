"""Heel-to-toe rocking: the feet rolling from one edge of their support to the other, seen in the measured ZMP.

A body whose joints hold their posture (stiff position control, or a
controller that commands no ankle motion) rocks after a push as one piece on
the edges of its feet: the measured ZMP (the ankle force/torque sensors) sits
at the toe, then at the heel, the feet flat for an instant in between. There
the flat-footed cart-table's ZMP describes nothing of the body, and a loop
that feeds it back can keep the rocking going
(:class:`~poise.control.zmp.ZmpParams`, ``rocking_window_s``).

:class:`EdgeRocking` says, per horizontal axis, whether the feet rock: the
measured ZMP at one edge of the standing box, having been at the opposite
edge within a window. A push held against one edge (the soft push of the
seed's Fig. 4 keeps the ZMP at the toes for a second) is not rocking.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: How near an edge of the standing box the measured ZMP is at that edge (m), here and in
#: :meth:`~poise.control.base.Stabilizer.ankles_saturated`.
EDGE_TOLERANCE_M = 0.005


class EdgeRocking:
    """Whether the feet rock from edge to edge along x (heel to toe) and y (side to side).

    Along an axis the feet rock while the measured ZMP is within ``tolerance_m``
    of one edge of the standing box and was within it of the opposite edge less
    than ``window_s`` ago. An unmeasured ZMP (no foot loaded: the body in the
    air for an instant as it lands on the other edge) is rocking if either edge
    was reached within the window.

    Args:
        low, high: (x, y) of the standing box's corners (m).
        window_s: per axis (x, y), how recently the opposite edge must have been
            reached (s), > 0, or None for an axis that is never said to rock; a rock
            at 2.5–3 Hz (measured on the stiff COMAN) goes edge to edge in 0.2 s.
        ts: the sample period (s).
        tolerance_m: see :data:`EDGE_TOLERANCE_M`.

    Raises:
        ValueError: a window that is neither None nor a finite time > 0 s.
    """

    def __init__(self, low: Sequence[float], high: Sequence[float], window_s: tuple[float | None, float | None],
                 ts: float,
                 tolerance_m: float = EDGE_TOLERANCE_M) -> None:
        for window in window_s:
            if window is not None and not (math.isfinite(window) and window > 0.0):
                raise ValueError(f"rocking window must be None or a finite time > 0 s; got {window!r}")
        self._low = [float(v) + tolerance_m for v in low]
        self._high = [float(v) - tolerance_m for v in high]
        self._window = [0.0 if w is None else w / ts for w in window_s]  # samples; 0: never
        self._sample = 0
        self._last_low = [-math.inf, -math.inf]  # the last sample at the low (heel, right) edge, per axis
        self._last_high = [-math.inf, -math.inf]

    def update(self, zmp_m: FloatArray) -> tuple[bool, bool]:
        """Take this sample's measured ZMP (x, y) in m (NaN: unmeasured); returns whether each axis rocks.

        Plain floats: on two numbers NumPy's per-call overhead was the whole cost (10.7 µs a sample
        with arrays, measured; the ZMP loop's own step is about 40 µs an axis).
        """
        self._sample += 1
        sample = self._sample
        rocks = []
        for k, value in enumerate(zmp_m.tolist()):
            measured = value == value  # False for NaN
            at_low = not value > self._low[k]  # True for an unmeasured ZMP, as at_high
            at_high = not value < self._high[k]
            if measured and at_low:
                self._last_low[k] = sample
            if measured and at_high:
                self._last_high[k] = sample
            window = self._window[k]
            rocks.append((at_low and sample - self._last_high[k] < window)
                         or (at_high and sample - self._last_low[k] < window))
        return rocks[0], rocks[1]
