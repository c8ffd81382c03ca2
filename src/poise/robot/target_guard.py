"""The last guard on joint targets: nothing non-finite, out of range or too fast reaches a joint."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class TargetGuard:
    """Makes every joint target finite, within its joint's range and within a rate of the last one.

    A non-finite target is replaced by the last guarded one (held); then each
    target is clipped to [low, high] and to within ``max_step_rad`` of the last
    guarded target. Each call that changed anything counts one intervention.

    Args:
        low_rad, high_rad: the joints' ranges, (joints,) each (rad).
        max_step_rad: the largest change per call (rad): the maximum joint
            speed times the period between calls.
        initial_rad: the targets before the first call (rad), within the range.
    """

    def __init__(self, low_rad: FloatArray, high_rad: FloatArray, max_step_rad: float,
                 initial_rad: FloatArray) -> None:
        self.low = np.asarray(low_rad, dtype=float)
        self.high = np.asarray(high_rad, dtype=float)
        self.max_step_rad = max_step_rad
        self.last = np.clip(np.asarray(initial_rad, dtype=float), self.low, self.high)
        self.interventions = 0

    def __call__(self, targets_rad: FloatArray) -> FloatArray:
        """The guarded targets (rad), a new array."""
        targets = np.asarray(targets_rad, dtype=float)
        finite = np.isfinite(targets)
        guarded = targets if finite.all() else np.where(finite, targets, self.last)
        # np.clip's bounds as np.maximum then np.minimum: the same values, a fraction of its call overhead
        guarded = np.minimum(np.maximum(guarded, self.low), self.high)
        guarded = np.minimum(np.maximum(guarded, self.last - self.max_step_rad), self.last + self.max_step_rad)
        if not (guarded == targets).all():  # np.array_equal of the same shapes, without its checks
            self.interventions += 1
        self.last = guarded
        return guarded.copy()
