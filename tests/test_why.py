"""The measured causes the report gives: each built from the run, and true of it."""

from __future__ import annotations

import re

from poise.experiments.why import ball_transfer, fall_story, rocking_share, why
from sim_helpers import PAPER_PUSH, run


def test_the_stiff_open_loop_rocks_onto_its_toes_and_keeps_too_much_energy_for_its_heels() -> None:
    """A rigid COMAN after the paper's push: forward onto the toes, back, and over the heels (push-bounds.md)."""
    outcome = run("open-loop", 3.5, actuation="stiff", push={**PAPER_PUSH, "body": "neck"})
    assert outcome.result.fell
    story = fall_story(outcome)
    assert story.startswith("fell backward") and "forward first" in story
    left, barrier = (float(x) for x in re.search(r"left ([\d.]+) J, against the ([\d.]+) J", story).groups())
    assert left > barrier > 1.0  # what the heel impact left is more than tipping over the heel costs


def test_rocking_share_is_the_soles_tilt_of_a_robot_that_stands() -> None:
    outcome = run("zmp", 3.0, actuation="stiff", push={**PAPER_PUSH, "body": "neck"})
    assert not outcome.result.fell
    turned, tilt = (float(x) for x in re.search(r"turned ([-+\d.]+)°, of which ([-+\d.]+)°", rocking_share(outcome)).groups())
    assert abs(tilt) <= abs(turned) + 0.1  # stiff joints: the torso turns with the body, the soles carry it


def test_the_ball_passes_between_its_momentum_and_twice_it() -> None:
    outcome = run("open-loop", 2.5, ball={"mass_kg": 2.0, "speed_m_s": 5.0, "at_s": 1.5, "body": "torso"})
    transferred, restitution = ball_transfer(outcome)
    assert 0.0 <= restitution <= 1.0
    assert abs(transferred - 10.0 * (1.0 + restitution)) < 1.5  # a heavy target: J ≈ m·v·(1 + e)
    assert "the ball passed" in why("fell", True, outcome)
