"""The measured causes the report gives: each built from the run, and true of it."""

from __future__ import annotations

import math
import re
from dataclasses import replace

import mujoco
import numpy as np
import pytest

import poise
from poise.config import build_scenario
from poise.control.attitude import ATTITUDE_PITCH, ATTITUDE_ROLL, AttitudeController
from poise.control.zmp import ZMP_CONTROLLER, ZmpController
from poise.experiments.why import ball_transfer, fall_story, late_rocking, rocking_share, why
from poise.physics import inelastic_landing_share
from poise.sim.simulator import build_models
from sim_helpers import PAPER_PUSH, run


def test_the_stiff_open_loop_rocks_onto_its_toes_and_keeps_too_much_energy_for_its_heels() -> None:
    """A rigid COMAN after the paper's push: forward onto the toes, back, and over the heels (push-bounds.md)."""
    outcome = run("open-loop", 3.5, actuation="stiff", push={**PAPER_PUSH, "body": "neck"})
    assert outcome.result.fell
    story = fall_story(outcome)
    assert story.startswith("fell backward") and "forward first" in story
    left, barrier = (float(x) for x in re.search(r"left ([\d.]+) J, against the ([\d.]+) J", story).groups())
    assert left > barrier > 1.0  # what the heel impact left is more than tipping over the heel costs
    share, brought, kept = (float(x) for x in re.search(
        r"keeps (\d+) % of the ([\d.]+) J it brings, ([\d.]+) J", story).groups())
    # The share from COMAN's inertia about its CoM in pitch, summed body by body (Steiner) in the run's first,
    # standing configuration, the toe 13 cm ahead of the CoM and the heel 7 cm behind it, 0.49 m below it.
    model = build_models(outcome.result.scenario)[0].model
    data = mujoco.MjData(model)
    data.qpos[:] = outcome.result.log["qpos"][0]
    mujoco.mj_forward(model, data)
    pitch_inertia = 0.0
    for body in range(1, model.nbody):  # the rotated principal inertia's yy, and m·(x² + z²) from the CoM
        rotation, offset = data.ximat[body].reshape(3, 3), data.xipos[body] - data.subtree_com[1]
        pitch_inertia += float((rotation @ np.diag(model.body_inertia[body]) @ rotation.T)[1, 1]
                               + model.body_mass[body] * (offset[0] ** 2 + offset[2] ** 2))
    info = outcome.result.info
    expected = inelastic_landing_share(pitch_inertia, info.mass_kg, info.com_height_m, 0.13, 0.07)
    assert abs(share - 100 * expected) < 0.6 and abs(kept - expected * brought) < 0.02
    # The simulated landing is no bouncier than a rigid body's plastic impact (what it left is at most what that
    # keeps, 3.13 J against 3.18 J measured), and even that keeps more than the heels' barrier: no contact model
    # of rigid soles stands this rigid posture, which a landing as lossy as possible still tips over.
    assert left <= kept + 0.02 and kept > barrier


def test_the_inelastic_landing_is_the_rocking_blocks_impact() -> None:
    """A uniform block of width 2b and height 2z landing on its other edge keeps (1 − 3/2·sin²α)² of its kinetic
    energy, sin α = b/√(b² + z²) (the rocking block's coefficient of restitution); landing on the edge it turns
    about it keeps all of it."""
    mass, half_width, half_height = 3.0, 0.1, 0.4
    inertia = mass * (half_width ** 2 + half_height ** 2) / 3.0  # (w² + h²)/12 of the full 2b × 2z block
    sin_squared = half_width ** 2 / (half_width ** 2 + half_height ** 2)
    assert math.isclose(inelastic_landing_share(inertia, mass, half_height, half_width, half_width),
                        (1.0 - 1.5 * sin_squared) ** 2, rel_tol=1e-12)


def test_the_inelastic_landing_keeps_the_angular_momentum_about_the_landing_edge() -> None:
    """Uneven feet (toe a ahead of the CoM, heel b behind): the energy kept equals what conserving the angular
    momentum about the heel gives, computed with vectors; a body too low and wide to turn on about it is refused."""
    mass, inertia, height, toe, heel = 31.0, 2.2, 0.5, 0.13, 0.07
    omega = np.array([0.0, -1.0, 0.0])  # rad/s, turning back about the toe's edge (y across the push)
    com = np.array([0.0, 0.0, height])
    velocity = np.cross(omega, com - np.array([toe, 0.0, 0.0]))  # the CoM's, about the toe
    momentum = inertia * omega + mass * np.cross(com - np.array([-heel, 0.0, 0.0]), velocity)  # about the heel
    omega_after = momentum[1] / (inertia + mass * (height ** 2 + heel ** 2))
    energy_before = 0.5 * (inertia + mass * (height ** 2 + toe ** 2)) * omega[1] ** 2
    energy_after = 0.5 * (inertia + mass * (height ** 2 + heel ** 2)) * omega_after ** 2
    assert math.isclose(inelastic_landing_share(inertia, mass, height, toe, heel), energy_after / energy_before,
                        rel_tol=1e-12)
    with pytest.raises(ValueError, match="does not turn on"):
        inelastic_landing_share(0.01, mass, 0.05, 0.3, 0.3)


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


def test_late_rocking_tells_rocking_feet_from_still_ones() -> None:
    """After the paper's push a stiff ZMP controller whose sagittal reference starts from the ZMP throughout
    (no ``rocking_window_s``) rocks heel to toe to the end of the run (its CoM never settles); the shipped one's
    feet, and those of series-elastic joints, are still long before the end."""
    scenario = build_scenario({"controller": "zmp", "duration_s": 4.0, "actuation": "stiff",
                               "push": {**PAPER_PUSH, "body": "neck"}}, "test")
    rocking = poise.run(scenario, ZmpController(replace(ZMP_CONTROLLER, rocking_window_s=(None, None))))
    assert not rocking.result.fell
    pitch, hz = (float(x) for x in re.search(r"rocked ±([\d.]+)° in pitch .* at ([\d.]+) Hz",
                                            late_rocking(rocking)).groups())
    assert pitch >= 0.5 and 1.0 <= hz <= 6.0
    assert rocking.metrics["com_settling_time_s"] > 2.0
    for still in (run("zmp", 4.0, actuation="stiff", push={**PAPER_PUSH, "body": "neck"}),
                  run("zmp", 4.0, push={**PAPER_PUSH, "body": "neck"})):
        assert "soles were still" in late_rocking(still)
        assert still.metrics["com_settling_time_s"] < 2.0


def test_a_fall_the_landing_left_too_little_energy_for_names_the_joints_energy() -> None:
    """The stiff attitude controller after the paper's push, its pitch loop holding its acceleration at a ZMP edge
    as it did before 2026-12-25: the landing on its soles leaves less than tipping over the heels costs, yet it
    goes over them, its trunk driven at the edges; the story says how much its joints put back in. (The shipped
    loop eases that acceleration and falls on the rebound as the open loop does.)"""
    held = AttitudeController(replace(ATTITUDE_PITCH, edge_release_time_s=None), ATTITUDE_ROLL)
    scenario = build_scenario({"controller": "attitude", "duration_s": 4.0, "actuation": "stiff",
                               "push": {**PAPER_PUSH, "body": "neck"}}, "test")
    outcome = poise.run(scenario, held)
    assert outcome.result.fell
    story = fall_story(outcome)
    left, barrier, raised = (float(x) for x in re.search(
        r"left ([\d.]+) J, against the ([\d.]+) J .* raised the energy to ([\d.]+) J", story).groups())
    assert left < barrier < raised
