"""Tests of poise.control.predictive_sampling on COMAN in MuJoCo: it stands, survives what the open loop
survives, and repeats bit for bit whatever its rollouts' thread count."""

from __future__ import annotations

import numpy as np
import pytest

import poise
from poise.control.predictive_sampling import PredictiveSampling
from poise.control.sampling import SamplingParams
from poise.loop import RunOutcome
from poise.sim.log import CHANNELS

#: Channels that hold wall-clock time: the only ones two identical runs may differ in.
TIMING_CHANNELS = {"estimator_us", "controller_us", "ik_us"}
#: 150 N for 0.1 s at the neck (9.5 N·s): the open loop stands it (its capacity there is 10.5 N·s).
PUSH = {"peak_n": 150.0, "duration_s": 0.1, "at_s": 0.3, "body": "neck"}


def planner(threads: int) -> PredictiveSampling:
    """The default planner, its rollouts on ``threads`` threads."""
    controller = PredictiveSampling()
    controller.threads = threads
    return controller


@pytest.fixture(scope="module")
def unpushed() -> RunOutcome:
    """1.5 s of standing, nothing pushing."""
    return poise.run(poise.Scenario(controller="predictive-sampling", duration_s=1.5))


@pytest.fixture(scope="module")
def pushed() -> RunOutcome:
    """The push, 1.2 s after it ends (the open loop falls 1.1 s after the paper's push begins)."""
    return poise.run(poise.Scenario(controller="predictive-sampling", duration_s=1.5, push=PUSH), controller=planner(2))


def test_it_stands_unpushed(unpushed: RunOutcome) -> None:
    """1.5 s unpushed: up, the CoM within 5 mm and the torso within 1° of where they started."""
    log, metrics = unpushed.log, unpushed.metrics
    assert not metrics["fell"]
    assert np.abs(log["com_true_m"][:, :2] - log["com_true_m"][0, :2]).max() < 0.005
    assert np.degrees(np.abs(log["torso_pitch_true_rad"]).max()) < 1.0


def test_it_plans_the_joints_without_the_ik_and_logs_its_planning_time(unpushed: RunOutcome) -> None:
    """No body reference and no IK in the log; a plan every second period, its time in controller_us."""
    log, metrics = unpushed.log, unpushed.metrics
    assert np.isnan(log["pelvis_ref_m"]).all() and np.isnan(log["ik_error_m"]).all()
    # the first period's plan is the reset's (untimed); then one every second period
    plans, follows = log["controller_us"][1::2], log["controller_us"][0::2]
    assert plans.min() > 1000.0 > np.median(follows)  # a plan rolls 16 × 80 model steps out; following one is cheap
    assert metrics["controller_time_max_us"] == log["controller_us"].max()
    assert log["target_guarded"].sum() == 0


def test_it_survives_a_push_the_open_loop_survives(pushed: RunOutcome) -> None:
    """150 N for 0.1 s at the neck: the open loop stands it, and so does the planner, its feet where they stood."""
    open_loop = poise.run(poise.Scenario(controller="open-loop", duration_s=1.5, push=PUSH))
    assert not open_loop.metrics["fell"]
    outcome = pushed
    assert not outcome.metrics["fell"], outcome.result.fall_reason
    assert outcome.metrics["com_dev_max_m"] > 0.03  # the push moved it
    feet = outcome.log["foot_loads_n"]
    assert (feet > 10.0).all(), "a foot left the floor"


def test_two_runs_are_bit_identical_whatever_the_thread_count(pushed: RunOutcome) -> None:
    """The pushed run again, its rollouts on the calling thread instead of two, cut short after the push (0.7 s, and
    on until it is at rest on its feet, :mod:`poise.sim.falls`: 188 periods, measured): every log channel but the
    wall-clock ones is the first run's, row for row."""
    again = poise.run(poise.Scenario(controller="predictive-sampling", duration_s=0.7, push=PUSH), controller=planner(0))
    rows = len(again.log["time_s"])
    assert rows == 188 and set(again.log) == set(CHANNELS)
    for name in set(CHANNELS) - TIMING_CHANNELS:
        np.testing.assert_array_equal(again.log[name], pushed.log[name][:rows], err_msg=name)


def test_the_cheapest_candidate_becomes_the_plan() -> None:
    """argmin of the costs; a tie keeps the first candidate, the unperturbed nominal."""
    candidates = np.arange(24.0).reshape(3, 2, 4)
    assert np.array_equal(PredictiveSampling().update(candidates, np.array([2.0, 1.0, 3.0])), candidates[1])
    assert np.array_equal(PredictiveSampling().update(candidates, np.array([1.0, 1.0, 3.0])), candidates[0])


def test_stiff_joints_and_bad_settings_are_refused_in_one_line() -> None:
    """Its rollouts model the robot's own servos: a stiff-joint scenario names the field."""
    with pytest.raises(poise.ConfigError, match="actuation: controller 'predictive-sampling' drives series-elastic"
                                                " joints only"):
        poise.Scenario(controller="predictive-sampling", actuation="stiff")
    sim = poise.Simulator(poise.Scenario(duration_s=0.1, actuation="stiff"))
    with pytest.raises(poise.ConfigError, match="drives series-elastic joints only"):
        poise.BalancePipeline(sim.robot, PredictiveSampling())
    with pytest.raises(ValueError, match="samples must be at least 3"):
        SamplingParams(samples=2)
