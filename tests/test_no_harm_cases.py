"""Representative cases of the no-harm study: pushes the standing posture survives, and so must every
stabilizer (each was a fall before the fixes of issue 9); the paper's soft push; the lateral settling.

The whole study is a command (``poise sweep no-harm``); these few runs guard its findings.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sim_helpers import needs_g1, run

import poise
from poise.config import build_scenario
from poise.control.base import Stabilizer
from poise.control.attitude import ATTITUDE_PITCH, ATTITUDE_ROLL, TRUNK_PLAN, AttitudeController
from poise.control.integrated import INTEGRATED_ROLL, Integrated, IntegratedNoCompensation
from poise.control.zmp import ZMP_CONTROLLER, ZmpController
from poise.experiments.no_harm import SETTLING_TOLERANCE_S

#: (controller, push): the push the open loop survives and the controller once fell under.
CASES = [
    ("zmp", {"peak_n": 160.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}),
    ("zmp", {"peak_n": 90.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 180.0}),
    ("dcm", {"peak_n": 160.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0}),
    # 103 % of the feet-flat bound: the standing posture rocks on its heels; the CoM plan once followed it back
    ("dcm", {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0}),
    ("lqr", {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0}),
    # the ZMP controller's faster CoM plan (τ 0.1 s) fell here until it relaxed with 0.5 s while saturated
    ("zmp", {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0}),
    ("integrated-ni", {"peak_n": 160.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0}),
    # the pitch loop turned forward a trunk that tipped back with the feet, until bounded by its reaction on the ZMP
    ("integrated-ni", {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0}),
    ("integrated", {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0}),
    # bounded, with the acceleration held at the toes' edge, I's trunk was driven forward to 44° (the edge release)
    ("integrated", {"peak_n": 300.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis"}),
    # the attitude controller's trunk braking at a pelvis push's onset (the seed's first-order reference)
    ("attitude", {"peak_n": 340.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis"}),
    # a held push: the free-body trunk drifting forward without the integral action
    ("attitude", {"peak_n": 50.0, "duration_s": 2.0, "shape": "constant", "at_s": 1.0, "body": "pelvis"}),
    # the trunk straightened against a sideways rock (angle from the vertical), the roll loop's feed-forward
    ("attitude", {"peak_n": 300.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 90.0}),
    # the trunk left to turn on (its ZMP bound) while the feet rocked on their outer edges
    ("attitude", {"peak_n": 450.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 45.0}),
    # over a second on one foot, a stance foot rolled on its outer edge: I fell here with its compensation's
    # measured turn from the vertical and the ZMP controller's lateral reference, and with its pitch loop
    # bounded while the ZMP lay beyond a sole's centre line (poise.control.integrated)
    ("integrated", {"peak_n": 450.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 45.0}),
]


@pytest.mark.parametrize(("controller", "push"), CASES, ids=[f"{c}-{p['body']}-{p['peak_n']:g}N-{p.get('direction_deg', 0):g}"
                                                               for c, p in CASES])
def test_a_push_the_standing_posture_survives_is_survived(controller: str, push: dict) -> None:
    """The open loop stays up under this push, and so does the controller."""
    duration = push["at_s"] + push["duration_s"] + 2.0
    assert not run("open-loop", duration_s=duration, push=push).result.fell
    assert not run(controller, duration_s=duration, push=push).result.fell


@pytest.mark.parametrize("push", [
    # 94 % of the feet-flat bound: its trunk, straightened against the rock, once threw it over
    {"peak_n": 350.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 90.0},
    # 92 %: its trunk hangs past its 28.65° limit for a second; with the pitch loop's estimate learning there,
    # and released as shipped, it fell
    {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0},
], ids=["350N-left", "200N-backward"])
@needs_g1
def test_the_g1s_attitude_controller_stands_pelvis_pushes_the_standing_posture_stands(push: dict) -> None:
    """The G1 pushed for 0.1 s at the pelvis near the feet-flat bound: the open loop and the attitude controller
    stay up."""
    for controller in ("open-loop", "attitude"):
        assert not run(controller, duration_s=3.5, robot="g1", push=push).result.fell, controller


@pytest.mark.parametrize(("peak_n", "direction_deg"), [(150.0, 45.0), (165.0, 45.0), (160.0, 315.0)],
                         ids=["150N-forward-left", "165N-forward-left", "160N-forward-right"])
def test_the_attitude_controller_stands_a_stiff_neck_push_the_standing_posture_stands(peak_n: float,
                                                                                      direction_deg: float) -> None:
    """Stiff joints, 0.1 s on the neck's forward diagonals (150 N: 59 % of the feet-flat bound): the open loop and the
    attitude controller stay up. It fell under 150 N forward-left while its pitch loop forgot the push as slowly as
    it learns one, and under 165 N forward-left and 160 N forward-right (between the no-harm grid's 30 N steps)
    while its roll loop returned along the first-order reference."""
    push = {"peak_n": peak_n, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": direction_deg}
    for controller in ("open-loop", "attitude"):
        assert not run(controller, duration_s=3.5, actuation="stiff", push=push).result.fell, controller


@needs_g1
def test_the_g1s_trunk_does_not_roll_it_over_where_it_stands() -> None:
    """The G1 pushed sideways at the neck with 200 N for 0.1 s (12.7 N·s; the standing G1 survives 13.9): I and
    the attitude controller stay up (their trunks once braked or rolled so that they fell)."""
    push = {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0}
    for controller in ("open-loop", "integrated", "attitude"):
        assert not run(controller, duration_s=3.0, robot="g1", push=push).result.fell, controller


@needs_g1
def test_i_and_ni_stand_the_g1s_knife_edge_where_the_standing_posture_stands() -> None:
    """The G1, 360 N for 0.1 s to the right at the pelvis (97 % of the feet-flat bound): the standing posture comes
    to rest on its right sole's edge and comes back; I and NI stand too, their roll loops' plan relaxing in 1 s.
    With the 0.1 s plan of the attitude controller's roll loop (TRUNK_PLAN) their trunks yielded, the CoM rested
    5-10 mm further out, and I fell (measured; NI too)."""
    push = {"peak_n": 360.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 270.0}
    for controller in ("open-loop", "integrated", "integrated-ni"):
        assert not run(controller, duration_s=4.0, robot="g1", push=push).result.fell, controller
    assert INTEGRATED_ROLL.reference_time_constant_s > TRUNK_PLAN.reference_time_constant_s
    yielding = Integrated(roll=replace(INTEGRATED_ROLL, reference_time_constant_s=TRUNK_PLAN.reference_time_constant_s))
    scenario = build_scenario({"robot": "g1", "controller": "integrated", "duration_s": 4.0, "push": push}, "test")
    assert poise.run(scenario, yielding).result.fell


def test_the_attitude_controller_eases_its_held_acceleration_at_the_toes_and_stands_where_the_posture_stands() -> None:
    """COMAN, 370 N for 0.1 s forward at the pelvis (103 % of the feet-flat bound): the standing posture tips onto its
    toes and comes back, and so does the attitude controller, its pitch loop easing at the toes' edge in 0.2 s the
    acceleration its ZMP bound holds there. Held (the loop before 2026-12-25), the trunk was driven on, braked at
    its bound to 33°, and carried the CoM over the toes: it fell (measured)."""
    push = {"peak_n": 370.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis"}
    for controller in ("open-loop", "attitude"):
        assert not run(controller, duration_s=4.0, push=push).result.fell, controller
    assert ATTITUDE_PITCH.edge_release_time_s is not None
    held = AttitudeController(replace(ATTITUDE_PITCH, edge_release_time_s=None), ATTITUDE_ROLL)
    scenario = build_scenario({"controller": "attitude", "duration_s": 4.0, "push": push}, "test")
    assert poise.run(scenario, held).result.fell


@pytest.mark.parametrize("controller", ["integrated", "zmp"])
def test_the_papers_soft_push_is_held_with_the_ankles(controller: str) -> None:
    """73 N for 1 s at the pelvis (Fig. 4): the open loop falls; I and the ZMP controller hold it with the CoM
    within 3 cm of where it stood (the paper: 1.77 cm)."""
    push = {"peak_n": 73.0, "duration_s": 1.0, "shape": "constant", "at_s": 1.0, "body": "pelvis"}
    assert run("open-loop", duration_s=4.0, push=push).result.fell
    outcome = run(controller, duration_s=4.0, push=push)
    assert not outcome.result.fell
    assert outcome.metrics["com_dev_max_m"] < 0.03


def test_lateral_settling_after_a_sideways_push() -> None:
    """120 N for 0.1 s at the neck, to the left: I settles its CoM within 1.5 s (3.5 s before issue 9; the
    stiff lateral joints of the standing posture settle it in 0.9 s)."""
    push = {"peak_n": 120.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0}
    outcome = run("integrated", duration_s=4.5, push=push)
    assert not outcome.result.fell
    assert outcome.metrics["com_settling_time_s"] < 1.5


@pytest.mark.parametrize("push", [{"peak_n": 150.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"},
                                  {"peak_n": 250.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis"}],
                         ids=["neck-150N", "pelvis-250N"])
def test_the_attitude_controller_settles_forward_no_slower_than_standing_still(push: dict) -> None:
    """Forward pushes the standing posture survives: the attitude controller's CoM settles no later than the open
    loop's (the no-harm study's 0.05 s tolerance; measured 1.50 against 1.90 s and 1.42 against 1.55 s); its
    trunk's slower unbounded return (τ_r = 0.3 s) settled 0.2–0.5 s later than the open loop's."""
    ours, theirs = (run(c, duration_s=4.0, push=push) for c in ("attitude", "open-loop"))
    assert not ours.result.fell and not theirs.result.fell
    assert ours.metrics["com_settling_time_s"] <= theirs.metrics["com_settling_time_s"] + SETTLING_TOLERANCE_S


def _settles_in_time_and_undone_later(controller: str, undone: Stabilizer, push: dict, **fields: object) -> None:
    """A 4 s run of this push: ``controller`` as shipped settles the CoM no later than the open loop (the no-harm
    study's tolerance), ``undone`` (the same controller with the mechanism under test undone) later; all stand."""
    shipped, theirs = (run(c, duration_s=4.0, push=push, **fields) for c in (controller, "open-loop"))
    scenario = build_scenario({"robot": "coman", "controller": controller, "duration_s": 4.0, "push": push, **fields},
                              "test")
    variant = poise.run(scenario, undone)
    assert not (shipped.result.fell or theirs.result.fell or variant.result.fell)
    standing_still = theirs.metrics["com_settling_time_s"]
    assert shipped.metrics["com_settling_time_s"] <= standing_still + SETTLING_TOLERANCE_S
    assert variant.metrics["com_settling_time_s"] > standing_still + SETTLING_TOLERANCE_S


def test_the_attitude_controller_forgets_an_ended_push_and_settles_before_standing_still() -> None:
    """60 N for 0.1 s forward at the neck: the pitch loop's estimate released at 1 Hz (shipped) settles the CoM no
    later than the open loop; forgetting the push at the 0.5 Hz it learns one, the trunk overshot upright and
    the CoM settled after it (measured 0.59, 1.51 and 1.155 s)."""
    assert ATTITUDE_PITCH.input_disturbance_release_hz is not None
    symmetric = AttitudeController(replace(ATTITUDE_PITCH, input_disturbance_release_hz=None))
    _settles_in_time_and_undone_later("attitude", symmetric, {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0,
                                                              "body": "neck"})


def test_the_attitude_controllers_free_body_roll_settles_a_sideways_push_no_slower_than_standing_still() -> None:
    """60 N for 0.1 s to the left at the neck: the roll loop returning the trunk as a free body (shipped) settles the
    CoM no later than the open loop; along the first-order reference its plan rang at 3 Hz and the CoM settled
    later (measured 0.48, 0.78 and 0.47 s)."""
    assert ATTITUDE_ROLL.return_time_s is not None
    first_order = AttitudeController(ATTITUDE_PITCH, replace(ATTITUDE_ROLL, return_time_s=None))
    _settles_in_time_and_undone_later("attitude", first_order, {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0,
                                                                "body": "neck", "direction_deg": 90.0})


@pytest.mark.parametrize(("robot", "peak_n"), [pytest.param("coman", 300.0, id="coman-300N"),
                                               pytest.param("g1", 350.0, id="g1-350N", marks=needs_g1)])
def test_nis_free_body_roll_settles_a_sideways_pelvis_push_no_slower_than_standing_still(robot: str,
                                                                                         peak_n: float) -> None:
    """0.1 s to the left at the pelvis (COMAN 300 N, the G1 350 N; the standing posture stands both): NI's roll
    loop as shipped (returning the trunk as a free body, its plan relaxing in 1 s) settles the CoM no later than
    the open loop; the loop it replaced (the first-order reference, the plan of 0.1 s) settled later (measured,
    COMAN: 1.31, 1.47 and 1.39 s; the G1: 1.76, 2.60 and 2.08 s). On COMAN the free body does it (the first-order
    reference with the 1 s plan: 1.47 s); on the G1 either does (2.07 s)."""
    assert INTEGRATED_ROLL.return_time_s is not None
    first_order = IntegratedNoCompensation(roll=replace(INTEGRATED_ROLL, return_time_s=None,
                                                        reference_time_constant_s=TRUNK_PLAN.reference_time_constant_s))
    push = {"peak_n": peak_n, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 90.0}
    _settles_in_time_and_undone_later("integrated-ni", first_order, push, robot=robot)


@pytest.mark.parametrize("push", [{"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0},
                                  {"peak_n": 75.0, "duration_s": 0.1, "at_s": 1.0, "body": "torso", "direction_deg": 90.0},
                                  {"peak_n": 120.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0}],
                         ids=["neck-60N-left", "torso-75N-left", "neck-120N-left"])
def test_the_zmp_controller_settles_sideways_no_slower_than_standing_still(push: dict) -> None:
    """Sideways pushes the standing posture survives: the ZMP controller's CoM settles no later than the open
    loop's (measured 0.36 against 0.47 s, 0.37 against 0.49 s, 0.85 against 0.92 s); with its CoM plan's τ of
    0.25 s the feet rocked edge to edge at 4 Hz and it settled in 1.44 and 1.18 s, and with its lateral
    reference from the ZMP alone (``reference_from_state`` 0) the 120 N push settled in 1.00 s."""
    ours, theirs = (run(c, duration_s=4.0, push=push) for c in ("zmp", "open-loop"))
    assert not ours.result.fell and not theirs.result.fell
    assert ours.metrics["com_settling_time_s"] <= theirs.metrics["com_settling_time_s"] + SETTLING_TOLERANCE_S


#: (controller, push) with stiff joints (the paper's assumption): small neck pushes the open loop stands, under
#: which the rigid body's rocking on its feet, fed by the controller, once grew until it tipped over: I and NI with
#: their ZMP loops' CoM plan at τ = 0.25 s, the LQR with it at 0.25 s and q_c = 5 Q; on the neck's diagonals I and
#: NI with their roll loops measuring the torso from the vertical (the body rolling on its feet read as the torso's),
#: and NI at 150 N forward-right with its roll loop from the soles but its CoM plan at 0.15 s.
STIFF_CASES = [
    ("integrated", {"peak_n": 30.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 180.0}),
    ("integrated", {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}),
    ("integrated-ni", {"peak_n": 30.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 180.0}),
    ("integrated-ni", {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}),
    ("integrated", {"peak_n": 150.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 45.0}),
    ("integrated-ni", {"peak_n": 120.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 135.0}),
    ("integrated-ni", {"peak_n": 150.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 315.0}),
    ("lqr", {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}),
    ("lqr", {"peak_n": 120.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}),
]


@pytest.mark.parametrize(("controller", "push"), STIFF_CASES,
                         ids=[f"{c}-neck-{p['peak_n']:g}N-{p.get('direction_deg', 0):g}" for c, p in STIFF_CASES])
def test_with_stiff_joints_a_push_the_standing_posture_survives_is_survived(controller: str, push: dict) -> None:
    """Stiff joints: the open loop stands this push, and so does the controller."""
    assert not run("open-loop", duration_s=4.0, push=push, actuation="stiff").result.fell
    assert not run(controller, duration_s=4.0, push=push, actuation="stiff").result.fell


def test_the_zmp_loop_ends_the_stiff_rocking_it_kept_going_and_settles_before_the_open_loop() -> None:
    """Stiff joints, 90 N for 0.1 s backward at the neck: with EPSAC's sagittal reference from the ZMP of the last
    acceleration throughout (a 13.5 ms lag; no ``rocking_window_s``) the rigid body still rocks heel to toe
    from 3 s on (measured ±1.1°, the CoM settled in 2.93 s); starting it from the CoM while the measured ZMP
    shows the feet rocking edge to edge (the shipped loop) the soles are still (1e-4°) and the CoM settles in
    0.97 s, the open loop's in 2.75 s (its body still rocking ±0.55° at 3 s)."""
    push = {"peak_n": 90.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 180.0}
    scenario = build_scenario({"controller": "zmp", "duration_s": 4.0, "push": push, "actuation": "stiff"}, "test")
    swings = {}
    unswitched = replace(ZMP_CONTROLLER, rocking_window_s=(None, None))
    for name, params in (("shipped", ZMP_CONTROLLER), ("from the ZMP", unswitched)):
        outcome = poise.run(scenario, ZmpController(params))
        assert not outcome.result.fell, name
        log = outcome.result.log
        late = log["time_s"] >= 3.0
        swings[name] = (np.degrees(np.ptp(log["support_tilt_est_rad"][late], axis=0)).max(),
                        outcome.metrics["com_settling_time_s"])
    open_loop = poise.run(scenario.model_copy(update={"controller": "open-loop"}))
    assert swings["from the ZMP"][0] > 1.0  # still rocking
    assert swings["shipped"][0] < 0.05
    assert swings["shipped"][1] < 1.2 < open_loop.metrics["com_settling_time_s"]
