"""EdgeRocking: the feet rocking edge to edge, told apart from a push held against one edge, from the measured ZMP."""

from __future__ import annotations

import numpy as np
import pytest

from poise.control.rocking import EdgeRocking

#: COMAN's standing box (m): heel 7.2 cm behind the ankles, toes 13.2 cm ahead, 13 cm either side.
LOW, HIGH = np.array([-0.072, -0.13]), np.array([0.132, 0.13])
TS = 0.005


def feed(detector: EdgeRocking, zmp_x: list[float]) -> list[bool]:
    """Whether x rocks at each sample of this ZMP x (y at the centre)."""
    return [detector.update(np.array([x, 0.0]))[0] for x in zmp_x]


def test_a_zmp_going_toe_to_heel_within_the_window_rocks_and_a_push_held_at_the_toes_does_not() -> None:
    detector = EdgeRocking(LOW, HIGH, (0.4, 0.4), TS)
    toe, heel, inside = 0.131, -0.0715, 0.03
    # the soft push: a second at the toes, then the feet flat again
    assert not any(feed(detector, [toe] * 200 + [inside] * 20))
    # toe (0.2 s), heel (0.2 s): rocking from the first heel sample on, toe again rocks too
    rocking = feed(detector, [toe] * 40 + [heel] * 40 + [toe] * 40)
    assert not any(rocking[:40]) and all(rocking[40:])
    # flat for longer than the window: the next edge is not rocking
    assert not any(feed(detector, [inside] * 90 + [heel] * 10))
    # y stays at the centre throughout: no sideways rocking
    assert not any(detector.update(np.array([0.0, 0.0])))


def test_an_unmeasured_zmp_between_edges_rocks_only_if_an_edge_was_just_reached() -> None:
    detector = EdgeRocking(LOW, HIGH, (0.4, 0.4), TS)
    assert not any(feed(detector, [np.nan] * 10))  # in the air from the start: no edge reached yet
    assert feed(detector, [0.131, np.nan]) == [False, True]  # the body leaves the toes for an instant
    assert not any(feed(detector, [0.0] * 100 + [np.nan]))  # an edge long ago


def test_an_axis_without_a_window_never_rocks() -> None:
    detector = EdgeRocking(LOW, HIGH, (None, 0.4), TS)
    rocks = [detector.update(np.array([x, y])) for x, y in [(0.131, 0.129)] * 5 + [(-0.0715, -0.1295)] * 5]
    assert not any(r[0] for r in rocks) and all(r[1] for r in rocks[5:])


@pytest.mark.parametrize("window", [0.0, -0.1, float("nan"), float("inf")])
def test_a_window_that_is_not_a_finite_positive_time_is_refused(window: float) -> None:
    with pytest.raises(ValueError, match="rocking window must be None or a finite time > 0 s"):
        EdgeRocking(LOW, HIGH, (0.4, window), TS)
