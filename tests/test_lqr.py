"""Tests of poise.control.lqr: the Riccati solution, the closed loop, the ZMP clipping, and COMAN under a push."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from poise.config import build_scenario
from poise.physics import GRAVITY_M_S2
from poise.types import RobotState
from poise.control.lqr import LqrParams, LqrStabilizer, RiccatiNotConverged, discrete_lqr
from poise.experiments.metrics import compute_metrics
from poise.experiments.no_harm import SETTLING_TOLERANCE_S
from poise.models import next_reference
from poise.loop import run
import sim_helpers
from sim_helpers import coman_info, coman_state

TS = 0.005


def com_state(com: tuple[float, float], velocity: tuple[float, float]) -> RobotState:
    """A state with this CoM position and velocity (x, y), on COMAN's standing polygon."""
    info = coman_info()
    pelvis = info.standing_pelvis_m.copy()
    pelvis[:2] += com
    return coman_state(com_m=np.array([com[0], com[1], info.com_height_m]),
                       com_velocity_m_s=np.array([velocity[0], velocity[1], 0.0]), zmp_m=np.array(com, dtype=float),
                       torso_pitch_rad=0.0, torso_roll_rad=0.0, pelvis_position_m=pelvis)


def started(params: LqrParams | None = None) -> LqrStabilizer:
    """An LQR stabilizer reset at rest with the CoM at the origin, its reference made from the measured state."""
    controller = LqrStabilizer(params or LqrParams(reference_time_constant_s=0.0))
    controller.reset(com_state((0.0, 0.0), (0.0, 0.0)), coman_info())
    return controller


def test_scalar_riccati_is_the_golden_ratio() -> None:
    """x⁺ = x + u, cost x² + u²: P² = P + 1, so P = φ = (1 + √5)/2 and K = 1/φ."""
    p, k, _ = discrete_lqr(np.array([[1.0]]), np.array([1.0]), np.array([[1.0]]), 1.0)
    phi = 0.5 * (1.0 + math.sqrt(5.0))
    assert p[0, 0] == pytest.approx(phi, rel=1e-12)
    assert k[0] == pytest.approx(1.0 / phi, rel=1e-12)


@pytest.mark.parametrize("params", [LqrParams(), LqrParams(input_weight=1e-3, com_weight=0.1),
                                    LqrParams(com_weight=0.0)])
def test_riccati_solves_the_dare_and_stabilises(params: LqrParams) -> None:
    """P meets the DARE to 1e-9 and equals SciPy's, K is its gain, and A − BK is stable (|λ| < 1)."""
    controller = started(params)
    a, b = controller.model.a, controller.model.b.reshape(-1, 1)
    q, n, r = controller.state_weight, controller.cross_weight.reshape(-1, 1), controller.input_weight
    p = controller.riccati
    cross = a.T @ p @ b + n
    residual = a.T @ p @ a + q - cross @ cross.T / (r + (b.T @ p @ b).item()) - p
    assert np.abs(residual).max() < 1e-9
    np.testing.assert_allclose(p, solve_discrete_are(a, b, q, np.array([[r]]), s=n), rtol=1e-9)
    np.testing.assert_allclose(controller.gain, (cross.T / (r + (b.T @ p @ b).item())).ravel(), rtol=1e-12)
    eigenvalues = np.linalg.eigvals(a - b @ controller.gain.reshape(1, -1))
    assert np.abs(eigenvalues).max() < 1.0


def test_cheap_control_poles_sit_near_the_mirror_of_the_zmp_zero() -> None:
    """With R ≪ Q·(z_c/g)² and q_c ≪ Q, the poles approach −ω, the mirror image of the ZMP output's zero at +ω."""
    controller = started(LqrParams(com_weight=0.01, reference_time_constant_s=0.0))
    a, b = controller.model.a, controller.model.b.reshape(-1, 1)
    poles = np.log(np.linalg.eigvals(a - b @ controller.gain.reshape(1, -1)).astype(complex)) / TS
    omega = math.sqrt(GRAVITY_M_S2 / coman_info().com_height_m)
    np.testing.assert_allclose(poles.real, -omega, rtol=0.03)
    assert np.abs(poles.imag).max() < 0.15 * omega


def test_acceleration_is_clipped_to_keep_the_zmp_inside() -> None:
    """A fast CoM: the LQR's c̈ would put the ZMP past the toes; clipped to (c − p_max)·g/z_c, it holds it there."""
    info = coman_info()
    controller = started()
    com, velocity = (0.02, 0.0), (0.8, 0.0)
    state = com_state(com, velocity)
    unclipped = -controller.gain @ np.array([com[0], velocity[0]])
    p_max = info.support_polygon_m[:, 0].max()
    clipped = (com[0] - p_max) * GRAVITY_M_S2 / info.com_height_m
    assert unclipped < clipped  # the bound is active …
    reference = controller.step(state)
    kappa = info.com_per_pelvis[0]  # the pelvis moves by the CoM's motion over κ
    assert reference.pelvis_acceleration_m_s2[0] * kappa == pytest.approx(clipped, rel=1e-12)  # … and holds
    assert controller.zmp_command_m[0] == pytest.approx(p_max, rel=1e-12)
    position, speed = next_reference(com[0], velocity[0], clipped, TS)
    assert (reference.pelvis_position_m[0] - state.pelvis_position_m[0]) * kappa == pytest.approx(
        position - com[0], rel=1e-12)
    assert reference.pelvis_velocity_m_s[0] * kappa == pytest.approx(speed, rel=1e-12)
    inside = controller.step(com_state((0.001, 0.0), (0.0, 0.0))).pelvis_acceleration_m_s2[0] * kappa
    assert inside == pytest.approx(-controller.gain[0] * 0.001, rel=1e-12)  # inside, the plain LQR law


def test_unconverged_recursion_raises() -> None:
    """A Riccati budget too small to converge is an error, not a silently wrong gain."""
    with pytest.raises(RiccatiNotConverged, match="after 3 iterations"):
        started(LqrParams(max_iterations=3))


def test_stays_up_under_a_neck_push_that_topples_the_standing_posture() -> None:
    """170 N half sine for 0.1 s at the neck (10.8 N·s; the standing posture survives 10.3): COMAN stays up, its
    CoM returns to within 5 mm and the measured ZMP stays (nearly) inside the polygon."""
    scenario = build_scenario({"duration_s": 5.0, "push": {"peak_n": 170.0, "duration_s": 0.1, "at_s": 1.5}}, "test")
    assert run(scenario).result.fell  # the open loop
    result = run(scenario, controller=LqrStabilizer()).result
    assert not result.fell
    metrics = compute_metrics(result.log, direction_deg=0, onset_s=1.5, fell=result.fell,
                              infeasible_samples=result.infeasible_samples, wall_time_s=result.wall_time_s,
                              control_dt_s=0.005)
    assert abs(metrics["com_final_offset_m"]) < 5e-3
    assert metrics["zmp_margin_min_m"] > -0.005  # the measured ZMP kept (nearly) inside the polygon


@pytest.mark.parametrize(("push", "settled_s"), [
    ({"peak_n": 180.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}, 1.5),
    ({"peak_n": 120.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck", "direction_deg": 90.0}, None),
], ids=["paper-push", "neck-120N-left"])
def test_the_default_weights_settle_the_com_after_a_push(push: dict, settled_s: float | None) -> None:
    """The CoM weight q_c = 5 Q regulates the CoM, not only its ZMP (the plan at 0.1 s): after the paper's push
    the CoM settles within 1.5 s (measured 1.38; 2.88 with q_c = 0.01 Q, the CoM held near the toes for a
    second), and after 120 N to the left at the neck no later than the open loop's, within the no-harm study's
    0.05 s (0.61 against 0.91 s; 1.27 with q_c = 0.01 Q)."""
    ours = sim_helpers.run("lqr", duration_s=4.0, push=push)
    assert not ours.result.fell
    if settled_s is not None:
        assert ours.metrics["com_settling_time_s"] < settled_s
    else:
        theirs = sim_helpers.run("open-loop", duration_s=4.0, push=push)
        assert not theirs.result.fell
        assert ours.metrics["com_settling_time_s"] <= theirs.metrics["com_settling_time_s"] + SETTLING_TOLERANCE_S

