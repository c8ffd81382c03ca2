"""Tests of poise.experiments.video: the camera looks across the push, the push is drawn, the time is printed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from poise.config import build_scenario
import poise
from poise.experiments.video import across_camera, frames


def _line_of_sight(camera) -> np.ndarray:  # type: ignore[no-untyped-def]
    """MuJoCo's free-camera forward vector (cos a·cos e, sin a·cos e, sin e)."""
    a, e = math.radians(camera.azimuth), math.radians(camera.elevation)
    return np.array([math.cos(a) * math.cos(e), math.sin(a) * math.cos(e), math.sin(e)])


@pytest.mark.parametrize("direction_deg", [0.0, 90.0, 180.0, 225.0, -60.0])
def test_camera_looks_across_the_push(direction_deg: float) -> None:
    """The line of sight is perpendicular to the push in the horizontal plane, so the sway is seen side-on."""
    sight = _line_of_sight(across_camera(direction_deg, np.zeros(3)))
    push = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg)), 0.0])
    assert abs(sight @ push) < 1e-9 and np.linalg.norm(sight[:2]) > 0.9


def test_forward_push_is_filmed_from_the_robots_left() -> None:
    """A 0° push keeps the shipped side view: the camera at +y looking along −y."""
    sight = _line_of_sight(across_camera(0.0, np.zeros(3)))
    assert sight[1] < -0.9


def _red(image: np.ndarray) -> int:
    """Pixels of the push arrow's red (no part of the robot or the floor is that red)."""
    r, g, b = (image[..., k].astype(int) for k in range(3))
    return int(((r > 150) & (g < 60) & (b < 60)).sum())


@pytest.fixture(scope="module")
def side_push():  # type: ignore[no-untyped-def]
    """A 90° push from 0.2 s to 0.4 s (the direction the shipped side camera looks along)."""
    scenario = build_scenario({"controller": "zmp", "duration_s": 0.6, "push": {
        "peak_n": 100, "duration_s": 0.2, "at_s": 0.2, "direction_deg": 90}}, "test")
    return poise.run(scenario).result


def test_the_push_is_drawn_while_it_acts(side_push) -> None:  # type: ignore[no-untyped-def]
    """Red arrow pixels at the push's peak, none before it starts or after it ends."""
    before, peak, after = frames(side_push, np.array([0.1, 0.3, 0.55]), width=320, height=240)
    assert _red(peak) > 100
    assert _red(before) == 0 and _red(after) == 0


def test_video_frames_carry_the_simulated_time(side_push) -> None:  # type: ignore[no-untyped-def]
    """With the time stamped, the top-left corner differs between two times and from the plain frame."""
    plain, = frames(side_push, np.array([0.1]), width=320, height=240)
    early, late = frames(side_push, np.array([0.1, 0.5]), width=320, height=240, stamp_time=True)
    corner = (slice(0, 30), slice(0, 120))
    assert not np.array_equal(early[corner], plain[corner])
    assert not np.array_equal(early[corner], late[corner])
