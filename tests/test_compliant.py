"""Tests of poise.control.compliant: the admittance law on synthetic F/T data, and on COMAN under a push."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from poise.config import build_scenario
from poise.physics import GRAVITY_M_S2
from poise.types import RobotState
from poise.control.compliant import CompliantParams, CompliantStabilizer, held_force_share, standing_load_factor
from poise.loop import run
from sim_helpers import coman_info, coman_state

TS = 0.005
#: A support polygon far wider than any ZMP here, so the clipping to the soles stays out of the way (m).
WIDE = np.array([[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]])


def synthetic_state(t: float, zmp: tuple[float, float], loads: tuple[float, float],
                    polygon: np.ndarray = WIDE) -> RobotState:
    """A standing robot (CoM at the origin) whose F/T sensors read this ZMP and these loads."""
    return coman_state(time_s=t, com_m=np.array([0.0, 0.0, 0.49]), zmp_m=np.array(zmp, dtype=float),
                       support_polygon_m=polygon, torso_pitch_rad=0.0, torso_roll_rad=0.0,
                       foot_loads_n=np.array(loads, dtype=float),
                       sole_positions_m=np.array([[0.0, 0.0726, 0.0], [0.0, -0.0726, 0.0]]))


def standing_loads() -> tuple[float, float]:
    """Half the weight on each foot: the load filter's starting point, so n₁ stays constant."""
    half = 0.5 * coman_info().mass_kg * GRAVITY_M_S2
    return half, half


def steady_load_factor() -> float:
    """n₁ of the robot standing on both feet: (m·g − 2·10 N)/(0.9·m·g)."""
    weight = coman_info().mass_kg * GRAVITY_M_S2
    return (weight - 20.0) / (0.9 * weight)


def started(params: CompliantParams | None = None) -> CompliantStabilizer:
    """A stabilizer reset on the robot standing with its ZMP under its CoM."""
    controller = CompliantStabilizer(params)
    controller.reset(synthetic_state(0.0, (0.0, 0.0), standing_loads()), coman_info())
    return controller


def test_constant_zmp_error_gives_the_documented_correction() -> None:
    """A held ZMP offset e: once filtered, Δ = n₁·(Kx·e_x, Ky·e_y) and the hip is the standing one plus Δ."""
    controller = started()
    error = (0.01, -0.02)
    for k in range(1, 401):
        reference = controller.step(synthetic_state(k * TS, error, standing_loads()))
    n1 = steady_load_factor()
    assert controller.load_factor == pytest.approx(n1, rel=1e-12)
    np.testing.assert_allclose(controller.correction_m, [n1 * 0.1 * 0.01, n1 * 0.2 * -0.02], rtol=1e-9)
    standing = coman_info().standing_pelvis_m
    np.testing.assert_allclose(reference.pelvis_position_m, standing + [*controller.correction_m, 0.0], atol=1e-15)
    assert reference.torso_pitch_rad == coman_info().standing_torso_pitch_rad
    assert reference.torso_roll_rad == coman_info().standing_torso_roll_rad


def test_ramp_gives_the_filtered_error_and_its_rate() -> None:
    """ΔZMP = s·t: the filter lags by Ts·a/(1 − a), the derivative is s, Δx = n₁·(Kx·s·(t − lag) + Cx·s)."""
    controller = started()
    slope = (0.05, -0.03)  # m/s
    for k in range(1, 401):
        t = k * TS
        controller.step(synthetic_state(t, (slope[0] * t, slope[1] * t), standing_loads()))
    a = math.exp(-2.0 * math.pi * 10.0 * TS)
    lag = TS * a / (1.0 - a)
    np.testing.assert_allclose(controller.zmp_error_filtered, np.multiply(slope, t - lag), rtol=1e-9)
    np.testing.assert_allclose(controller.zmp_error_rate, slope, rtol=1e-9)
    n1 = steady_load_factor()
    expected = [n1 * (0.1 * slope[0] * (t - lag) - 0.005 * slope[0]),
                n1 * (0.2 * slope[1] * (t - lag) - 0.01 * slope[1])]
    np.testing.assert_allclose(controller.correction_m, expected, rtol=1e-9)


def test_derivative_weights_the_newest_difference_most() -> None:
    """One ZMP step: the rate right after it is its finite difference times the newest weight, 50/1275."""
    controller = started()
    controller.step(synthetic_state(TS, (0.01, 0.0), standing_loads()))
    a = math.exp(-2.0 * math.pi * 10.0 * TS)
    first_difference = (1.0 - a) * 0.01 / TS
    assert controller.zmp_error_rate[0] == pytest.approx(first_difference * 50.0 / 1275.0, rel=1e-12)
    controller.step(synthetic_state(2 * TS, (0.01, 0.0), standing_loads()))
    second_difference = a * (1.0 - a) * 0.01 / TS
    expected = (50.0 * second_difference + 49.0 * first_difference) / 1275.0
    assert controller.zmp_error_rate[0] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(("error", "clipped"), [((5.0, 5.0), (0.3, 0.15)), ((-5.0, -5.0), (-0.2, -0.15))])
def test_corrections_clip_at_the_limits(error: tuple[float, float], clipped: tuple[float, float]) -> None:
    """A ZMP error far beyond the gains' reach: Δx clips to [−0.2, 0.3] m and Δy to [−0.15, 0.15] m."""
    controller = started()
    for k in range(1, 401):
        reference = controller.step(synthetic_state(k * TS, error, standing_loads()))
    np.testing.assert_allclose(controller.correction_m, clipped, rtol=0, atol=1e-15)
    np.testing.assert_allclose(reference.pelvis_position_m[:2] - coman_info().standing_pelvis_m[:2], clipped,
                               atol=1e-15)


def test_zmp_is_clipped_to_the_soles() -> None:
    """A ZMP measured beyond the loaded soles' box enters the law at the box's edge."""
    box = np.array([[-0.07, -0.12], [0.13, -0.12], [0.13, 0.12], [-0.07, 0.12]])
    controller = started()
    error = controller.zmp_error(synthetic_state(TS, (0.5, -0.3), standing_loads(), polygon=box))
    np.testing.assert_allclose(error, [0.13, -0.12], atol=1e-15)


def test_load_factor_ramps_with_the_filtered_loads() -> None:
    """FzF_i ← FzF_i + (Fz_i − 10 − FzF_i)·Ts: lifted, n₁ falls to 0; set down, it ramps back with τ = 1 s."""
    weight = coman_info().mass_kg * GRAVITY_M_S2
    controller = started()
    fzf = np.full(2, 0.5 * weight - 10.0)
    factors = []
    for k in range(1, 1201):
        loads = (0.0, 0.0) if k <= 600 else standing_loads()
        controller.step(synthetic_state(k * TS, (0.0, 0.0), loads))
        fzf = fzf + (np.array(loads) - 10.0 - fzf) * TS
        expected = float(np.clip(fzf.sum() / (0.9 * weight), 0.0, 1.2))
        assert controller.load_factor == pytest.approx(expected, rel=1e-12, abs=1e-15)
        factors.append(controller.load_factor)
    assert factors[599] == 0.0  # lifted for 3 s: Σ FzF < 0, clipped
    ramp = np.array(factors[600:])
    assert np.all(np.diff(ramp[ramp > 0.0]) > 0.0)
    gap = steady_load_factor() - ramp
    assert gap[-1] / gap[-201] == pytest.approx(math.exp(-1.0), rel=5e-3)  # 1 s later, e⁻¹ of the gap left


def test_load_factor_clips_at_its_maximum() -> None:
    """Loads of twice the weight: n₁ = Σ FzF/(0.9·m·g) would pass 2; it is clipped to 1.2."""
    weight = coman_info().mass_kg * GRAVITY_M_S2
    controller = started()
    for k in range(1, 2001):
        controller.step(synthetic_state(k * TS, (0.0, 0.0), (weight, weight)))
    assert controller.load_factor == 1.2


def test_unloaded_foot_counts_with_the_floor_load_at_its_sole_centre() -> None:
    """Right foot at 4 N: ΔZMP = ((ZMP − ZMP_d)·F_l + (sole centre_r − ZMP_d)·10 N)/(F_l + 10 N)."""
    info = coman_info()
    controller = started()
    state = synthetic_state(TS, (0.02, 0.06), (200.0, 4.0))
    centre = state.sole_positions_m[1, :2] + [0.5 * sum(info.sole_x_m), 0.5 * sum(info.sole_y_m)]
    expected = (np.array([0.02, 0.06]) * 200.0 + centre * 10.0) / 210.0
    np.testing.assert_allclose(controller.zmp_error(state), expected, rtol=1e-12)


def test_stays_up_under_the_paper_push_at_the_pelvis() -> None:
    """180 N half sine for 0.1 s at the pelvis: COMAN stays up and the law moves the hip forward with the ZMP.

    At the neck (the paper's push point) it falls forward like the open loop:
    the law's millimetre corrections cannot hold a push the passive
    compliance alone does not (measured, see the report of this baseline).
    """
    scenario = build_scenario({"duration_s": 5.0, "push": {"peak_n": 180.0, "duration_s": 0.1, "at_s": 1.5,
                                                           "body": "pelvis"}}, "test")
    result = run(scenario, controller=CompliantStabilizer()).result
    assert not result.fell
    log = result.log
    shift = log["pelvis_ref_m"][:, 0] - log["pelvis_ref_m"][0, 0]
    after = log["time_s"] >= 1.5
    assert shift[after].max() > 0.003  # the ZMP ran forward, the hip followed it
    assert np.all(log["pelvis_ref_m"][:, 2] == log["pelvis_ref_m"][0, 2])  # no vertical admittance


def test_standing_load_factor_is_the_load_filters_fixed_point() -> None:
    """standing_load_factor is the n₁ the law computes for a robot standing on both feet."""
    controller = started()
    controller.step(synthetic_state(TS, (0.0, 0.0), standing_loads()))
    assert standing_load_factor(CompliantParams(), coman_info().mass_kg) == pytest.approx(steady_load_factor(), rel=1e-12)
    assert controller.load_factor == pytest.approx(steady_load_factor(), rel=1e-12)


@pytest.mark.parametrize("direction_deg, axis", [(0.0, 0), (90.0, 1)])
def test_a_held_push_moves_the_zmp_further_by_the_laws_admittance(direction_deg: float, axis: int) -> None:
    """30 N held 2 s at the pelvis: the steady ZMP offset is the open loop's over (1 − n₁·K·κ).

    The law moves the hip toward the ZMP error, so the ZMP of a held push
    reaches the feet's edge at that share of the open loop's force (0.92
    forward, 0.84 sideways on COMAN). The ZMP is the simulator's, averaged
    over the last 0.5 s of the push, less its value standing.
    """
    offsets = []
    for controller in ("open-loop", "compliant"):
        scenario = build_scenario({"duration_s": 3.0, "controller": controller, "push": {
            "peak_n": 30.0, "duration_s": 2.0, "shape": "constant", "at_s": 1.0, "body": "pelvis",
            "direction_deg": direction_deg}}, "test")
        result = run(scenario).result
        assert not result.fell
        time_s, zmp = result.log["time_s"], result.log["zmp_true_m"][:, axis]
        offsets.append(zmp[time_s > 2.5].mean() - zmp[(time_s > 0.5) & (time_s < 1.0)].mean())
    share = held_force_share(CompliantParams(), coman_info())[axis]
    assert offsets[0] > 0.04  # the push moved the open loop's ZMP by centimetres
    assert offsets[1] / offsets[0] == pytest.approx(1.0 / share, rel=0.02)


@pytest.mark.parametrize("push", [
    {"peak_n": 200.0, "duration_s": 0.1, "at_s": 1.0, "body": "pelvis", "direction_deg": 180.0},
    {"peak_n": 195.0, "duration_s": 0.1, "at_s": 1.0, "body": "torso", "direction_deg": 0.0},
], ids=["pelvis-200N-backward", "torso-195N-forward"])
def test_its_falls_where_the_standing_posture_stands_are_its_gains(push: dict) -> None:
    """Half sines the open loop stands (no-harm grid): the law with its published gains falls, and the same pipeline
    with the gains K and C zeroed stands, so the fall is the law's (the hip moved toward the ZMP error), not the
    baseline's plumbing. With K alone zeroed, 90 N backward at the neck still fell (its C term)."""
    scenario = build_scenario({"duration_s": 4.0, "push": push}, "test")
    assert run(scenario, controller=CompliantStabilizer()).result.fell
    inert = replace(CompliantParams(), kx=0.0, ky=0.0, cx=0.0, cy=0.0)
    assert not run(scenario, controller=CompliantStabilizer(inert)).result.fell
