"""Tests of the attitude controller: on the double integrator, then on COMAN."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sim_helpers import PAPER_PUSH, coman_info, coman_state, run

from poise.control.attitude import (
    ATTITUDE_PITCH,
    ATTITUDE_ROLL,
    FIRST_ORDER_ATTITUDE,
    AttitudeAxis,
    AttitudeController,
    AttitudeParams,
)
from poise.control.integrated import INTEGRATED_PITCH
from poise.models import double_integrator_model
from poise.types import RobotState


def test_returns_a_double_integrator_to_zero_without_overshoot() -> None:
    """From 2 rad/s (a push's angular velocity) the angle rises as a free body's would, returns, never crosses 0."""
    ts = 0.005
    plant = double_integrator_model(ts)
    axis = AttitudeAxis(AttitudeParams(), ts)
    x, angles = np.array([0.0, 2.0]), []
    for _ in range(2000):
        a = axis.acceleration(x[0], x[1], 0.0)
        x = plant.a @ x + plant.b * a
        angles.append(x[0])
    angles = np.array(angles)
    # The free-body reference from (0, 2 rad/s) peaks at 2·τ_r/e (critically damped, τ_r = 0.3 s):
    # the trunk carries on turning and is brought back; the seed's first-order reference stopped it near 2°.
    peak = 2.0 * AttitudeParams().return_time_s / np.e
    assert abs(angles.max() - peak) < 0.2 * peak
    assert angles.min() > -1e-3 * angles.max()  # no overshoot through upright
    assert abs(angles[-1]) < 1e-3


def test_stays_up_under_the_paper_push_at_the_neck() -> None:
    """180 N half sine at the neck: the trunk turns forward, then comes back upright, the CoM settled within
    1.5 s (issue 9; 2.1 s with the unbounded trunk's slower return, which the faster one's braking toppled)."""
    outcome = run("attitude", duration_s=5.0, push={**PAPER_PUSH, "at_s": 1.5})
    log = outcome.result.log
    assert not outcome.result.fell
    assert outcome.metrics["torso_pitch_max_deg"] > 2.0
    assert abs(np.degrees(log["torso_pitch_true_rad"][-1] - log["torso_pitch_true_rad"][0])) < 1.0
    assert outcome.metrics["com_settling_time_s"] < 1.5


def braking_at_the_toes(params: AttitudeParams, side_m: float = 0.0,
                        loads: tuple[float, float] = (150.0, 150.0)) -> float:
    """The pitch acceleration (rad/s²) of a loop started standing, one period later with the trunk 10° forward
    and still turning forward at 2 rad/s, the measured ZMP at the toes' edge and ``side_m`` to the side, the
    feet bearing ``loads``: negative is braking."""
    info = coman_info()
    toes = float(info.support_polygon_m[:, 0].max())
    controller = AttitudeController(params, ATTITUDE_ROLL)
    controller.reset(coman_state(), info)
    state = coman_state(time_s=0.005, zmp_m=np.array([toes, side_m]), foot_loads_n=np.array(loads),
                        torso_pitch_rad=info.standing_torso_pitch_rad + np.radians(10.0), torso_pitch_rate_rad_s=2.0)
    return controller.step(state).torso_pitch_acceleration_rad_s2


def test_the_trunk_is_not_braked_over_the_toes_unless_the_feet_rock_sideways() -> None:
    """The trunk 10° forward of the soles and still turning forward at 2 rad/s, the measured ZMP at the toes'
    edge: braking it (a backward angular acceleration) would push the ZMP over the edge, so the shipped pitch
    loop does not brake, while the same loop without the ZMP bound does; with the ZMP also at a side edge
    (a foot rocking sideways) the bound is lifted and it brakes."""
    side = float(coman_info().support_polygon_m[:, 1].max())
    assert ATTITUDE_PITCH.zmp_bound
    unbounded = replace(ATTITUDE_PITCH, zmp_bound=False)
    assert braking_at_the_toes(unbounded) < -1.0  # braking
    assert braking_at_the_toes(ATTITUDE_PITCH) >= -1e-9
    assert braking_at_the_toes(ATTITUDE_PITCH, side - 0.005) == braking_at_the_toes(unbounded, side - 0.005)


def test_the_bound_yields_on_one_foot() -> None:
    """The ZMP at the toes' edge, the trunk 10° forward and turning forward at 2 rad/s: bounded (not braking)
    with both feet loaded, released (braking as the unbounded loop does) with one foot bearing 20 N of
    COMAN's 300 N, where the standing soles are not its support."""
    unbounded = replace(ATTITUDE_PITCH, zmp_bound=False)
    both, one = (150.0, 150.0), (280.0, 20.0)
    assert braking_at_the_toes(ATTITUDE_PITCH, loads=both) >= -1e-9 > braking_at_the_toes(unbounded, loads=both)
    assert braking_at_the_toes(ATTITUDE_PITCH, loads=one) == braking_at_the_toes(unbounded, loads=one) < -1.0


def test_at_an_edge_the_bound_eases_a_held_acceleration_toward_zero_in_its_release_time() -> None:
    """I's pitch loop drives the trunk forward (a positive acceleration: it was behind upright and turning back),
    then the measured ZMP sits at the toes' edge while the trunk, now 10° forward and turning forward, wants
    braking: with the acceleration held at the edge (release time None) the loop keeps driving it, period after
    period; with 0.1 s it eases toward zero, to e⁻¹ of itself in 0.1 s (20 periods: 0.95²⁰ = 0.36), never past it."""
    info = coman_info()
    toes = float(info.support_polygon_m[:, 0].max())

    def accelerations(params: AttitudeParams) -> np.ndarray:
        controller = AttitudeController(params, ATTITUDE_ROLL)
        controller.reset(coman_state(), info)
        behind = coman_state(time_s=0.005, torso_pitch_rad=info.standing_torso_pitch_rad - np.radians(10.0),
                             torso_pitch_rate_rad_s=-2.0)
        out = [controller.step(behind).torso_pitch_acceleration_rad_s2]
        for k in range(2, 22):
            ahead = coman_state(time_s=0.005 * k, zmp_m=np.array([toes, 0.0]),
                                torso_pitch_rad=info.standing_torso_pitch_rad + np.radians(10.0),
                                torso_pitch_rate_rad_s=2.0)
            out.append(controller.step(ahead).torso_pitch_acceleration_rad_s2)
        return np.array(out)

    assert INTEGRATED_PITCH.zmp_bound and INTEGRATED_PITCH.edge_release_time_s == 0.1
    held = accelerations(replace(INTEGRATED_PITCH, edge_release_time_s=None))
    eased = accelerations(INTEGRATED_PITCH)
    assert held[0] == eased[0] > 1.0
    np.testing.assert_allclose(held, held[0])
    np.testing.assert_allclose(eased[1:] / eased[0], 0.95 ** np.arange(1, 21), rtol=1e-9)


def test_i_and_nis_bound_holds_between_the_soles_centre_lines() -> None:
    """I's and NI's pitch loop at the toes' edge, the trunk 10° forward and turning forward at 2 rad/s: with the
    measured ZMP 7.0 cm to the side (inside the outer sole's centre line, 7.26 cm on COMAN: the release is a sole's
    half-width, 5 cm, from the spec) the bound holds and the trunk is not braked; at 7.5 cm the bound is lifted and
    the loop brakes as the unbounded one does."""
    info = coman_info()
    assert 0.5 * (info.sole_y_m[1] - info.sole_y_m[0]) == 0.05
    unbounded = replace(INTEGRATED_PITCH, zmp_bound=False)
    assert INTEGRATED_PITCH.side_release_m is None
    assert braking_at_the_toes(INTEGRATED_PITCH, 0.070) >= -1e-9 > braking_at_the_toes(unbounded, 0.070)
    assert braking_at_the_toes(INTEGRATED_PITCH, 0.075) == braking_at_the_toes(unbounded, 0.075) < -1.0


def test_a_release_time_that_is_not_positive_is_refused() -> None:
    """0 s or a negative time constant would ease past zero or divide by nothing: a ValueError naming it."""
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(ValueError, match="edge_release_time_s"):
            AttitudeAxis(replace(INTEGRATED_PITCH, edge_release_time_s=bad), 0.005)


def test_from_soles_a_body_rocking_as_one_piece_is_no_error_and_the_roll_loop_feeds_nothing_forward() -> None:
    """COMAN rocked 3° forward on its toes as one rigid piece (torso and soles tilted alike, at rest): the
    attitude controller's loops (from the soles) ask for no turn, the seed's (from the vertical) turn the
    trunk back; its roll loop sends the servos no rate or acceleration, its pitch loop does."""
    info = coman_info()

    def state(t: float, pitch: float, roll_rate: float) -> RobotState:
        return coman_state(time_s=t, torso_pitch_rad=info.standing_torso_pitch_rad + pitch,
                           torso_roll_rate_rad_s=roll_rate, support_tilt_rad=np.array([pitch, 0.0]))

    rock = np.radians(3.0)
    shipped, seed = AttitudeController(), AttitudeController(AttitudeParams(), FIRST_ORDER_ATTITUDE)
    assert shipped.params == ATTITUDE_PITCH and shipped.roll_params == ATTITUDE_ROLL
    for controller in (shipped, seed):
        controller.reset(state(0.0, 0.0, 0.0), info)
    assert abs(shipped.step(state(0.005, rock, 0.0)).torso_pitch_acceleration_rad_s2) < 1e-9
    assert seed.step(state(0.005, rock, 0.0)).torso_pitch_acceleration_rad_s2 < -0.1  # turning the trunk back
    turning = shipped.step(state(0.010, 0.0, 0.5))  # the trunk rolling at 0.5 rad/s
    assert turning.torso_roll_rate_rad_s == 0.0 and turning.torso_roll_acceleration_rad_s2 == 0.0


def test_the_roll_loop_without_its_integral_action_settles_a_sideways_push_sooner() -> None:
    """60 N for 0.1 s to the left at the neck: with a 0.5 Hz input-disturbance estimate in the roll loop the attitude
    controller's CoM settles later than without it (shipped): measured 0.52 against 0.48 s, the standing posture
    0.47 s (along the first-order reference the roll loop had then: 1.06 against 0.78 s)."""
    import poise
    from poise.config import build_scenario

    push = {"peak_n": 60.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0}
    shipped = run("attitude", duration_s=4.0, push=push)
    scenario = build_scenario({"robot": "coman", "controller": "attitude", "duration_s": 4.0, "push": push}, "test")
    integral = poise.run(scenario, AttitudeController(ATTITUDE_PITCH, replace(ATTITUDE_ROLL, input_disturbance_hz=0.5)))
    assert ATTITUDE_ROLL.input_disturbance_hz is None
    assert not shipped.result.fell and not integral.result.fell
    assert shipped.metrics["com_settling_time_s"] < integral.metrics["com_settling_time_s"] - 0.02


def test_the_estimate_is_held_while_the_torso_is_held_at_its_limit() -> None:
    """A plan past ±max_angle_rad is held at the limit, and the next step keeps d̂: the trunk's unexplained motion
    there is the clamp's (an anti-windup); the same motion away from the limit is learned; a torso measured past
    the limit holds d̂ too."""
    ts, limit = 0.005, ATTITUDE_PITCH.max_angle_rad
    estimates = []
    for planned in (limit + 0.1, limit - 0.1):
        axis = AttitudeAxis(ATTITUDE_PITCH, ts)
        axis.acceleration(0.3, 0.0, 0.0)
        assert axis.held_within_limit(planned, 0.3, 0.0) == min(planned, limit)
        axis.acceleration(0.3, 0.5, 0.0)  # a rate the applied acceleration does not explain
        estimates.append(axis.mpc.input_disturbance)
    assert estimates[0] == 0.0 < abs(estimates[1])
    past = AttitudeAxis(ATTITUDE_PITCH, ts)  # a plan inside the limit, the torso measured past it
    past.acceleration(0.3, 0.0, 0.0)
    assert past.held_within_limit(limit - 0.1, limit + 0.05, 0.0) == limit - 0.1 and past.at_limit is True
    past.acceleration(0.3, 0.5, 0.0)
    assert past.mpc.input_disturbance == 0.0
