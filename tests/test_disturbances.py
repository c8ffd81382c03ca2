"""Tests of poise.sim.disturbances: push profiles and a ball that collides."""

from __future__ import annotations

import numpy as np
import pytest

from sim_helpers import run

from poise.config import PushConfig
from poise.sim.disturbances import Push, PointOnBody


@pytest.mark.parametrize("config", [
    PushConfig(peak_n=180.0, duration_s=0.1),
    PushConfig(peak_n=73.0, duration_s=1.0, shape="constant", ramp_s=0.05),
    PushConfig(peak_n=100.0, duration_s=0.3, shape="profile", profile=[(0.0, 0.0), (0.05, 1.0), (0.3, 0.0)]),
])
def test_profile_integrates_to_the_impulse(config: PushConfig) -> None:
    """∫|F| dt of the profile equals the configured impulse; zero outside the interval."""
    push = Push(config, PointOnBody(1, np.zeros(3)))
    t = np.arange(0.0, 3.0, 1e-5)
    magnitude = np.array([push.magnitude(x) for x in t])
    assert magnitude.sum() * 1e-5 == pytest.approx(config.impulse_ns, rel=1e-3)
    assert push.magnitude(config.at_s - 1e-6) == 0.0 and push.magnitude(config.at_s + config.duration_s) == 0.0
    assert magnitude.max() == pytest.approx(config.peak_n, rel=1e-4)


def test_ball_really_collides() -> None:
    """A 2 kg ball at 5 m/s hits the torso: it loses momentum, the robot's CoM gains velocity forward."""
    outcome = run(duration_s=1.6, ball={"mass_kg": 2.0, "speed_m_s": 5.0, "at_s": 1.0})
    log = outcome.result.log
    t = log["time_s"]
    before = np.searchsorted(t, 0.95)
    after = np.searchsorted(t, 1.15)
    p_ball = log["ball_momentum_ns"]
    assert p_ball[before, 0] == pytest.approx(10.0, rel=1e-6)  # flying at 5 m/s, before the impact
    transferred = p_ball[before, 0] - p_ball[after, 0]
    assert 5.0 < transferred < 20.0  # between a soft catch and an elastic bounce
    assert log["com_velocity_true_m_s"][after, 0] > 0.05


def test_profile_follows_its_points() -> None:
    """A triangular profile: zero at the onset, the peak at its apex, linear in between."""
    push = Push(PushConfig(peak_n=100.0, duration_s=0.3, shape="profile", at_s=1.0,
                           profile=[(0.0, 0.0), (0.05, 1.0), (0.3, 0.0)]), PointOnBody(1, np.zeros(3)))
    assert push.magnitude(1.05) == pytest.approx(100.0)
    assert push.magnitude(1.025) == pytest.approx(50.0)
    assert push.magnitude(1.175) == pytest.approx(50.0)
    assert push.config.impulse_ns == pytest.approx(15.0)


@pytest.mark.parametrize("profile", [None, [(0.0, 0.5)], [(0.1, 0.0), (0.05, 1.0)], [(0.0, 0.0), (0.1, 2.0)]])
def test_bad_profiles_are_refused(profile) -> None:  # type: ignore[no-untyped-def]
    """Too few points, decreasing times or fractions above 1 are one-line errors naming the field."""
    from poise.errors import ConfigError

    with pytest.raises(ConfigError, match="^PushConfig: profile"):
        PushConfig(peak_n=100.0, duration_s=0.3, shape="profile", profile=profile)
