"""Tests of the ZMP-based CoM controller: on its own model, then on COMAN."""

from __future__ import annotations

import numpy as np

from sim_helpers import PAPER_PUSH, run

from poise.control.zmp import ZmpAxis, ZmpParams
from poise.epsac import QpStatus
from poise.models import cart_table_model

PELVIS_PUSH = {**PAPER_PUSH, "body": "pelvis", "at_s": 1.5}


def test_keeps_the_zmp_in_bounds_on_a_cart_table() -> None:
    """A cart-table at 0.3 m/s: the ZMP never leaves [−0.06, 0.12] m and the CoM comes back."""
    ts, zc = 0.005, 0.49
    plant = cart_table_model(zc, ts)
    axis = ZmpAxis(ZmpParams(), zc, ts)
    axis.reset()
    x, zmps, statuses = np.array([0.0, 0.3]), [], []
    for _ in range(800):
        measured = float(plant.c @ x + plant.d * axis.mpc.u_last)
        a = axis.acceleration(x[0], x[1], measured, -0.06, 0.12, 0.0)
        statuses.append(axis.mpc.last.status)
        assert np.all(axis.mpc.last.y_model <= 0.12 + 1e-9) and np.all(axis.mpc.last.y_model >= -0.06 - 1e-9)
        zmps.append(float(plant.c @ x + plant.d * a))
        x = plant.a @ x + plant.b * a
    assert max(zmps) <= 0.12 + 1e-9 and min(zmps) >= -0.06 - 1e-9
    assert QpStatus.CONSTRAINED in statuses and QpStatus.INFEASIBLE not in statuses
    assert abs(x[0]) < 1e-3 and abs(x[1]) < 1e-3


def test_moves_the_com_to_the_zmp_reference_without_a_push() -> None:
    """Standing: the controller holds the CoM where it stands (within 1 mm) for 3 s."""
    log = run("zmp", duration_s=3.0).result.log
    assert np.abs(log["com_true_m"][:, :2] - log["com_true_m"][0, :2]).max() < 1e-3


def test_stays_up_under_the_paper_push_at_the_pelvis_and_moves_the_com_less() -> None:
    """180 N half sine at the pelvis: it stays up, its CoM strays less than the open loop's and settles sooner."""
    zmp = run("zmp", duration_s=5.0, push=PELVIS_PUSH)
    open_loop = run("open-loop", duration_s=5.0, push=PELVIS_PUSH)
    assert not zmp.result.fell
    assert zmp.metrics["com_dev_max_m"] < open_loop.metrics["com_dev_max_m"]
    assert zmp.metrics["com_settling_time_s"] < open_loop.metrics["com_settling_time_s"]
    assert abs(zmp.metrics["com_final_offset_m"]) < 0.005


def test_sideways_push_is_rejected_by_the_y_axis() -> None:
    """A push to the left at the pelvis moves the CoM left, then back; it stays up."""
    outcome = run("zmp", duration_s=5.0, push={**PELVIS_PUSH, "direction_deg": 90.0})
    log = outcome.result.log
    assert not outcome.result.fell
    assert np.abs(log["com_true_m"][:, 1]).max() > 0.005
    assert abs(outcome.metrics["com_final_offset_m"]) < 0.005
