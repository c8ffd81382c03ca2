"""Tests of poise.experiments.no_harm, and of the shipped no-harm study's plan."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from poise.experiments.no_harm import NoHarmError, analyse, grid_capacity, no_harm_report
from poise.experiments.sweep import load_sweep, plan_sweep, run_sweep


def rows(outcomes: dict[str, dict[float, bool]], direction: float = 0.0, body: str = "neck") -> list[dict]:
    """Rows of a runs table: controller → peak → fell, one push kind and direction."""
    return [{"controller": c, "push_body": body, "push_shape": "half-sine", "push_duration_s": 0.1,
             "push_direction_deg": direction, "push_peak_n": peak, "fell": int(fell), "robot": "coman"}
            for c, per in outcomes.items() for peak, fell in per.items()]


def test_grid_capacity_stops_at_the_first_fall() -> None:
    """The largest peak below which every tried peak stood: a survival above a fall does not count."""
    assert grid_capacity({60: False, 90: False, 120: True, 150: False}) == 90
    assert grid_capacity({60: True, 90: False}) == 0.0
    assert grid_capacity({60: False, 90: False}) == 90


def test_a_fall_where_the_open_loop_stood_is_a_harm_and_margins_compare_capacities() -> None:
    """zmp falls at 90 N where the open loop stands: one harm; dcm outlasts the open loop: margin 150/120."""
    analysis = analyse(rows({"open-loop": {60: False, 90: False, 120: False, 150: True},
                             "zmp": {60: False, 90: True, 120: False, 150: True},
                             "dcm": {60: False, 90: False, 120: False, 150: False}}))
    assert analysis["harms"] == [{"controller": "zmp", "push": "neck, half-sine 0.1 s", "body": "neck",
                                  "shape": "half-sine", "duration_s": 0.1, "direction_deg": 0.0, "peak_n": 90.0}]
    summary = analysis["summary"]
    assert summary["zmp"]["harms"] == 1 and summary["dcm"]["harms"] == 0
    assert summary["zmp"]["margin_min"]["neck, half-sine 0.1 s"] == pytest.approx(60 / 120)
    assert summary["dcm"]["margin_min"]["neck, half-sine 0.1 s"] == pytest.approx(150 / 120)
    assert analysis["cases"] == 8


def test_settling_counts_the_half_sine_pushes_both_stood_where_the_controller_settled_later() -> None:
    """Of the pushes both stood, zmp settled 0.2 s after the open loop once and 0.04 s after it once (within the
    0.05 s tolerance); where either fell, or the push was held, nothing is counted."""
    settling = {("open-loop", 60): 0.5, ("open-loop", 90): 0.6, ("zmp", 60): 0.7, ("zmp", 90): 0.64}
    table = rows({"open-loop": {60: False, 90: False, 120: True}, "zmp": {60: False, 90: False, 120: False}})
    for row in table:
        row["com_settling_time_s"] = settling.get((row["controller"], row["push_peak_n"]))
    held = [{**row, "push_shape": "constant", "push_duration_s": 2.0, "com_settling_time_s": 9.0 if
             row["controller"] == "zmp" else 0.1} for row in table]
    analysis = analyse(table + held)
    summary = analysis["summary"]["zmp"]
    assert (summary["settled_slower"], summary["settled_both"]) == (1, 2)
    (late,) = analysis["settled_later"]  # the one case counted, with both times
    assert (late["controller"], late["peak_n"], late["settling_s"], late["open_loop_settling_s"]) == ("zmp", 60.0, 0.7, 0.5)


def test_a_study_without_the_open_loop_is_refused() -> None:
    """Nothing to compare with: one line saying so."""
    with pytest.raises(NoHarmError, match="open-loop"):
        analyse(rows({"zmp": {60: False}}))


def test_the_shipped_study_covers_three_points_eight_directions_and_both_push_kinds() -> None:
    """poise sweep no-harm: every controller, the open loop among them, at neck, torso and pelvis, half-sine and
    constant, with peaks beyond the open loop's capacity at each point (14.4, 16.9 and 29.1 N·s at most)."""
    plan = load_sweep("no-harm")
    scenarios = [r.scenario for r in plan.runs]
    assert {s.controller for s in scenarios} >= {"open-loop", "zmp", "attitude", "integrated", "integrated-ni",
                                                 "compliant", "dcm", "lqr"}
    assert {s.push.body for s in scenarios} == {"neck", "torso", "pelvis"}
    assert {s.push.shape for s in scenarios} == {"half-sine", "constant"}
    assert len({s.push.direction_deg for s in scenarios if s.push.shape == "half-sine"}) == 8
    for body, open_loop_most_ns in (("neck", 14.4), ("torso", 16.9), ("pelvis", 29.1)):
        most = max(s.push.impulse_ns for s in scenarios if s.push.body == body and s.push.shape == "half-sine")
        assert most > open_loop_most_ns


@pytest.mark.parametrize(("edges", "grid"), [("no-harm-edges", "no-harm"), ("no-harm-g1-edges", "no-harm-g1")])
def test_the_edge_studies_push_between_the_grids_steps(edges: str, grid: str) -> None:
    """poise sweep no-harm-edges (and its G1 twin): every controller of the no-harm study, the open loop among them,
    at peaks the no-harm grid does not run, at points and directions it does."""
    fine, coarse = ([r.scenario for r in load_sweep(name).runs] for name in (edges, grid))
    assert {s.controller for s in fine} == {s.controller for s in coarse}
    assert {s.robot for s in fine} == {s.robot for s in coarse}
    coarse_pushes = {(s.push.body, s.push.direction_deg, s.push.peak_n) for s in coarse if s.push.shape == "half-sine"}
    coarse_points = {(body, direction) for body, direction, _ in coarse_pushes}
    for s in fine:
        assert (s.push.body, s.push.direction_deg) in coarse_points
        assert (s.push.body, s.push.direction_deg, s.push.peak_n) not in coarse_pushes


def test_grids_run_the_union_of_their_products_once() -> None:
    """Two grids sharing a point: the union, the shared run once; giving grid and grids is an error."""
    data = {"robot": "coman", "controller": "open-loop", "duration_s": 1.0,
            "push": {"peak_n": 50.0, "duration_s": 0.1, "at_s": 0.5},
            "grids": [{"push.peak_n": [50, 60]}, {"push.peak_n": [60, 70], "push.body": ["pelvis", "neck"]}]}
    plan = plan_sweep(data, "test")
    assert sorted((r.scenario.push.peak_n, r.scenario.push.body or "default") for r in plan.runs) == [
        (50.0, "default"), (60.0, "default"), (60.0, "neck"), (60.0, "pelvis"), (70.0, "neck"), (70.0, "pelvis")]
    with pytest.raises(ValueError, match="grid or grids"):
        plan_sweep({**data, "grid": {"push.peak_n": [1]}}, "test")


def test_report_from_a_real_sweep(tmp_path: Path) -> None:
    """Four real runs on Dask (open loop and zmp, 60 and 120 N at the pelvis): the report's files, no harm."""
    data = {"name": "no-harm-tiny", "robot": "coman", "controllers": ["open-loop", "zmp"], "duration_s": 1.5,
            "push": {"peak_n": 60.0, "duration_s": 0.1, "at_s": 0.5, "body": "pelvis"},
            "grids": [{"push.peak_n": [60, 120]}]}
    summary = run_sweep(plan_sweep(data, "test"), tmp_path, workers=2, progress=False)
    assert summary.done == 4
    written = no_harm_report(summary.db_path, tmp_path)
    assert [p.name for p in written] == ["no_harm.png", "no_harm.md", "no_harm.json"]
    report = json.loads((tmp_path / "no_harm.json").read_text())
    assert report["harms"] == [] and report["cases"] == 2
    bound = report["bound_n"]["pelvis, half-sine 0.1 s"]["0"]
    assert 250 < bound < 450  # m·ω·d/w at the pelvis: 18.1 N·s / 0.80 ≈ 22 N·s, a 350 N half sine
    assert "No case where a controller fell" in (tmp_path / "no_harm.md").read_text()


def test_the_stiff_study_pushes_the_neck_with_stiff_joints_from_a_push_everyone_should_stand() -> None:
    """poise sweep no-harm-stiff: every controller and the open loop, stiff joints, the neck in 8 directions, from
    30 N (1.9 N·s; the series-elastic open loop survives 5.5 N·s backward, 10.5 forward) to beyond the largest
    it survives there (14.4 N·s, forward-left: 240 N carries 15.3)."""
    plan = load_sweep("no-harm-stiff")
    scenarios = [run.scenario for run in plan.runs]
    assert {s.actuation for s in scenarios} == {"stiff"}
    assert {s.controller for s in scenarios} >= {"open-loop", "zmp", "attitude", "integrated", "integrated-ni"}
    assert {s.push.body for s in scenarios} == {"neck"}
    assert len({s.push.direction_deg for s in scenarios}) == 8
    assert min(s.push.peak_n for s in scenarios) == 30.0 and max(s.push.impulse_ns for s in scenarios) > 14.4
