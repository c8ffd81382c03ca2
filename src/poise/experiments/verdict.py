"""Whether a number of ours agrees with the paper's: ``matches``, ``close`` or ``differs``.

One tolerance per unit, stated once (:data:`TOLERANCE_TEXT`) and printed in
the report: an angle matches within 30 % of the paper's value or 1°, whichever
is larger; a time within 30 %; a length within 30 % or 5 mm; a yes/no answer
when it is equal. Within twice the tolerance a number is ``close``. A robot
that fell where the paper's stood has no settling, deviation or offset to
compare: that row ``differs``.
"""

from __future__ import annotations

import math

#: (relative, absolute) tolerance per unit: |ours − paper| ≤ max(relative·|paper|, absolute).
TOLERANCE: dict[str, tuple[float, float]] = {"deg": (0.30, 1.0), "s": (0.30, 0.0), "m": (0.30, 0.005)}
#: The tolerance in words, for the report.
TOLERANCE_TEXT = ("an angle matches within 30 % of the paper's value or 1°, whichever is larger; a time within "
                  "30 %; a length within 30 % or 5 mm; a yes/no answer when it is equal. Within twice the "
                  "tolerance a number is close; otherwise, or when the robot fell where the paper's stayed up, "
                  "it differs.")
VERDICTS = ("matches", "close", "differs")


def verdict(paper: float | bool, ours: float | bool | None, unit: str) -> str:
    """The verdict on one number (``ours`` None: the run fell, nothing to compare)."""
    if ours is None:
        return "differs"
    if isinstance(paper, bool):
        return "matches" if bool(ours) == paper else "differs"
    ours = float(ours)
    if not math.isfinite(ours):
        return "differs"
    relative, absolute = TOLERANCE[unit]
    allowed = max(relative * abs(float(paper)), absolute)
    error = abs(ours - float(paper))
    if error <= allowed:
        return "matches"
    return "close" if error <= 2.0 * allowed else "differs"


def tally(verdicts: list[str]) -> dict[str, int]:
    """How many of each verdict."""
    return {name: sum(v == name for v in verdicts) for name in VERDICTS}
