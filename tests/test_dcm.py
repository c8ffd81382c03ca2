"""Tests of poise.control.dcm: capture-point feedback on a simulated LIPM, and on COMAN under a push."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from poise.config import build_scenario
from poise.physics import GRAVITY_M_S2
from poise.types import RobotState
from poise.control.dcm import DcmParams, DcmStabilizer
from poise.experiments.metrics import compute_metrics
from poise.models import next_reference
from poise.loop import run
from sim_helpers import coman_info, coman_state

TS = 0.005


def lipm_state(t: float, com: np.ndarray, velocity: np.ndarray, zmp: np.ndarray) -> RobotState:
    """The state of a point-mass LIPM at COMAN's CoM height, its pelvis where COMAN's is over its CoM."""
    info = coman_info()
    pelvis = info.standing_pelvis_m.copy()
    pelvis[:2] += com
    return coman_state(time_s=t, com_m=np.array([com[0], com[1], info.com_height_m]),
                       com_velocity_m_s=np.array([velocity[0], velocity[1], 0.0]), zmp_m=zmp.copy(),
                       torso_pitch_rad=0.0, torso_roll_rad=0.0, pelvis_position_m=pelvis)


def law(**fields: float) -> DcmStabilizer:
    """The DCM law alone: its reference made from the measured state (no plan memory)."""
    return DcmStabilizer(replace(DcmParams(), reference_time_constant_s=0.0, **fields))


def run_lipm(controller: DcmStabilizer, velocity: tuple[float, float], seconds: float) -> dict[str, np.ndarray]:
    """Close the loop on the cart-table plant (exact ZOH steps of the commanded c̈) from rest at c = 0."""
    info = coman_info()
    kappa = info.com_per_pelvis
    com, v = np.zeros(2), np.zeros(2)
    controller.reset(lipm_state(0.0, com, v, com.copy()), info)
    v = np.array(velocity, dtype=float)  # the push: a CoM velocity jump
    zmp = com.copy()
    rows: dict[str, list] = {"t": [], "xi": [], "desired": [], "zmp": [], "com": [], "velocity": []}
    for k in range(1, int(round(seconds / TS)) + 1):
        state = lipm_state(k * TS, com, v, zmp)
        reference = controller.step(state)
        a = reference.pelvis_acceleration_m_s2[:2] * kappa  # the CoM's share of the pelvis motion
        nxt = [next_reference(com[i], v[i], a[i], TS) for i in range(2)]
        # The reference is the plant's next state: the pelvis steps as the CoM does, over κ.
        np.testing.assert_allclose(reference.pelvis_position_m[:2] - state.pelvis_position_m[:2],
                                   [(n[0] - com[i]) / kappa[i] for i, n in enumerate(nxt)], atol=1e-15)
        np.testing.assert_allclose(reference.pelvis_velocity_m_s[:2], [n[1] / kappa[i] for i, n in enumerate(nxt)],
                                   atol=1e-15)
        assert reference.pelvis_position_m[2] == info.standing_pelvis_m[2]
        zmp = com - a * info.com_height_m / GRAVITY_M_S2  # the cart-table's ZMP under this acceleration
        for name, value in (("t", k * TS), ("xi", controller.capture_point_m), ("desired", controller.desired_zmp_m),
                            ("zmp", zmp), ("com", com), ("velocity", v)):
            rows[name].append(np.copy(value))
        com = np.array([n[0] for n in nxt])
        v = np.array([n[1] for n in nxt])
    return {name: np.array(values) for name, values in rows.items()}


def test_capture_point_returns_and_the_zmp_stays_inside() -> None:
    """From 0.3 m/s forward, 0.2 m/s sideways: p_d saturates on the polygon's edge, and ξ returns."""
    info = coman_info()
    out = run_lipm(law(), (0.3, 0.2), 3.0)
    low = info.support_polygon_m.min(axis=0)
    high = info.support_polygon_m.max(axis=0)
    for name in ("desired", "zmp"):
        assert np.all(out[name] >= low - 1e-12) and np.all(out[name] <= high + 1e-12)
    np.testing.assert_allclose(out["desired"], out["zmp"], atol=1e-12)  # c̈ = ω²(c − p_d) makes p = p_d
    assert np.isclose(out["desired"][:, 0], high[0]).sum() > 5  # the saturation was exercised …
    assert np.all(out["xi"][:, 0] < info.support_polygon_m[:, 0].max())  # … and ξ stayed capturable
    assert np.abs(out["xi"][-1]).max() < 1e-3
    assert np.abs(out["com"][-1]).max() < 1e-3 and np.abs(out["velocity"][-1]).max() < 1e-3


def test_unsaturated_capture_point_decays_at_the_gain_times_omega() -> None:
    """Below the bounds the capture point returns as e^{−k_ξ·ω·t}, within the sampling's O(k_ξ·ω·Ts)."""
    info = coman_info()
    omega = math.sqrt(GRAVITY_M_S2 / info.com_height_m)
    for gain in (0.5, 1.0, 2.0):
        out = run_lipm(law(dcm_gain=gain), (0.02, -0.01), 1.0)
        i, j = 20, 120  # 0.1 s and 0.6 s in
        for axis in range(2):
            assert out["xi"][j, axis] / out["xi"][i, axis] == pytest.approx(math.exp(-gain * omega * 0.5), rel=0.05)


def test_stays_up_under_the_paper_push_at_the_pelvis() -> None:
    """180 N half sine for 0.1 s at the pelvis: COMAN stays up, its CoM returns to within 5 mm, its
    trunk turns less than the standing posture's (4.1°).

    At the neck it falls forward, as the ZMP controller does: the capture
    point passes the toes (ξ ≈ 0.14 m against the 0.13 m edge) and no ankle
    strategy can bring it back (measured, see the report of this baseline).
    """
    scenario = build_scenario({"duration_s": 5.0, "push": {"peak_n": 180.0, "duration_s": 0.1, "at_s": 1.5,
                                                           "body": "pelvis"}}, "test")
    result = run(scenario, controller=DcmStabilizer()).result
    assert not result.fell
    metrics = compute_metrics(result.log, direction_deg=0, onset_s=1.5, fell=result.fell,
                              infeasible_samples=result.infeasible_samples, wall_time_s=result.wall_time_s,
                              control_dt_s=0.005)
    assert abs(metrics["com_final_offset_m"]) < 5e-3
    assert result.infeasible_samples == 0
    assert metrics["torso_pitch_max_deg"] < 4.0  # the torso held upright (open loop: 4.1°)


@pytest.mark.parametrize(("zmp_x", "velocity_x", "saturated"), [
    (0.0, 0.0, False),  # ZMP inside, at rest
    ("heel", 0.0, False),  # ZMP on the heel but the capture point over the ankle: the ankles still capture it
    (0.0, -0.5, False),  # capture point behind the heel but the ZMP inside: the ankles still act
    ("heel", -0.5, True),  # ZMP on the heel and the capture point behind it
    (math.nan, -0.5, True),  # no ZMP measured (the feet off the ground), capture point behind the heel
])
def test_ankles_are_saturated_with_the_zmp_at_the_edge_and_the_capture_point_beyond(
        zmp_x: float | str, velocity_x: float, saturated: bool) -> None:
    """Stabilizer.ankles_saturated: the measured ZMP within 5 mm of the standing polygon's edge and the capture
    point ξ = c + ċ/ω within 1 cm of that edge or beyond (−0.5 m/s at COMAN's ω ≈ 4.5/s puts ξ 11 cm back)."""
    info = coman_info()
    controller = DcmStabilizer()
    controller.reset(lipm_state(0.0, np.zeros(2), np.zeros(2), np.zeros(2)), info)
    heel = float(info.support_polygon_m[:, 0].min())
    zmp = np.array([heel + 0.002 if zmp_x == "heel" else zmp_x, 0.0])
    state = lipm_state(TS, np.zeros(2), np.array([velocity_x, 0.0]), zmp)
    assert controller.ankles_saturated(state) is saturated
