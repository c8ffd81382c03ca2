"""Tests of poise.control.plan: the reference plan a stabilizer hands the servos."""

from __future__ import annotations

import math

import numpy as np
import pytest

from poise.control.plan import ReferencePlan
from poise.models import next_reference

TS = 0.005


def test_zero_time_constant_is_the_papers_rule() -> None:
    """τ = 0: every reference is one double-integrator step from the measured state, whatever came before."""
    plan = ReferencePlan(0.0, TS, math.inf)
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, v, a = rng.normal(size=(3, 2))
        position, velocity = plan.step(x, v, a)
        expected = [next_reference(float(x[k]), float(v[k]), float(a[k]), TS) for k in range(2)]
        np.testing.assert_allclose(position, [e[0] for e in expected], rtol=0, atol=1e-15)
        np.testing.assert_allclose(velocity, [e[1] for e in expected], rtol=0, atol=1e-15)


def held_offset_gaps(plan: ReferencePlan, saturated: bool = False) -> list[float]:
    """The gaps between the plan and a robot held 1 cm from where the plan started, over 0.3 s."""
    zero = np.zeros(1)
    plan.step(zero, zero, zero)  # the plan starts at 0
    measured = np.array([0.01])
    gaps = []
    for _ in range(60):  # 0.3 s
        position, _ = plan.step(measured, zero, zero, saturated)
        gaps.append(float(measured[0] - position[0]))
    return gaps


def test_a_held_offset_decays_with_the_time_constant() -> None:
    """The robot held 1 cm from where the plan started: the plan relaxes toward it as e^{−t/τ}."""
    gaps = held_offset_gaps(ReferencePlan(0.1, TS, math.inf))
    assert gaps[-1] == pytest.approx(0.01 * math.exp(-60 * TS / 0.1), rel=1e-9)
    assert all(later < earlier for earlier, later in zip(gaps, gaps[1:]))


def test_saturated_steps_relax_with_the_saturated_time_constant() -> None:
    """Marked saturated, the plan relaxes with its saturated τ (0.5 s), otherwise with τ (0.1 s)."""
    plan = ReferencePlan(0.1, TS, math.inf, saturated_time_constant_s=0.5)
    assert held_offset_gaps(plan, saturated=True)[-1] == pytest.approx(0.01 * math.exp(-60 * TS / 0.5), rel=1e-9)
    plan.reset()
    assert held_offset_gaps(plan)[-1] == pytest.approx(0.01 * math.exp(-60 * TS / 0.1), rel=1e-9)


def test_the_plan_never_leads_by_more_than_its_bound() -> None:
    """A joint that cannot follow: the measured state stays put while the plan is pushed away; the gap stops at max_lead."""
    plan = ReferencePlan(1.0, TS, 0.02)
    zero = np.zeros(2)
    for _ in range(400):
        position, _ = plan.step(zero, zero, np.array([5.0, -5.0]))
    step = 0.5 * 5.0 * TS * TS  # the measured state's own step under the acceleration
    np.testing.assert_allclose(np.abs(position), 0.02 + step, rtol=1e-12)


def test_bad_settings_are_refused() -> None:
    """A negative or infinite time constant and a non-positive lead are errors naming the parameter."""
    with pytest.raises(ValueError, match="time_constant_s"):
        ReferencePlan(-0.1, TS, 1.0)
    with pytest.raises(ValueError, match="time_constant_s"):
        ReferencePlan(math.inf, TS, 1.0)
    with pytest.raises(ValueError, match="max_lead"):
        ReferencePlan(0.1, TS, 0.0)
    with pytest.raises(ValueError, match="saturated_time_constant_s"):
        ReferencePlan(0.1, TS, 1.0, saturated_time_constant_s=math.nan)
