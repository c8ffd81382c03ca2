"""The verdict on a number: the tolerance the report states, applied as stated."""

from __future__ import annotations

import pytest

from poise.experiments.verdict import tally, verdict


@pytest.mark.parametrize(("paper", "ours", "unit", "expected"), [
    (18.6, 15.1, "deg", "matches"),   # 19 % off: inside 30 %
    (1.3, 2.2, "deg", "matches"),     # 0.9° off: inside the 1° floor
    (1.3, 3.2, "deg", "close"),       # 1.9°: inside twice the floor
    (1.3, 6.0, "deg", "differs"),
    (0.8, 1.0, "s", "matches"),
    (0.8, 1.2, "s", "close"),
    (0.8, 1.5, "s", "differs"),
    (0.0177, 0.0049, "m", "differs"),  # 12.8 mm off: 5.3 mm allowed, 10.6 mm is twice
    (0.0177, 0.009, "m", "close"),
    (0.0177, 0.02, "m", "matches"),
    (True, True, "", "matches"),
    (True, False, "", "differs"),
    (5.2, None, "deg", "differs"),    # the robot fell: nothing to compare
    (5.2, float("nan"), "deg", "differs"),
])
def test_verdicts_follow_the_stated_tolerance(paper, ours, unit, expected) -> None:  # type: ignore[no-untyped-def]
    assert verdict(paper, ours, unit) == expected


def test_tally_counts_every_verdict() -> None:
    assert tally(["matches", "differs", "differs", "close"]) == {"matches": 1, "close": 1, "differs": 2}
