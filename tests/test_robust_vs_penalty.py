"""Tests of the robust-vs-penalty study: the scenario key robust_mode, what it builds, short runs, the report."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from sim_helpers import run
from test_cli import assert_one_line_refusal, poise_main

from poise.config import build_scenario
from poise.control.registry import make_controller
from poise.epsac import Epsac
from poise.epsac.gain import gain_row
from poise.errors import ConfigError
from poise.experiments.robust_vs_penalty import OPEN_LOOP, analyse, loop_table, markdown
from poise.experiments.columns import scenario_columns
from poise.experiments.sweep import load_sweep, plan_sweep

SMALL_PUSH = {"peak_n": 80.0, "duration_s": 0.1, "body": "neck", "at_s": 0.2}


@pytest.mark.parametrize(("fields", "expected"), [
    ({"robust_mode": "lambda"}, "robust_mode: Input should be 'robust', 'nominal' or 'matched' (got 'lambda')"),
    ({"robust_mode": "nominal", "robust_strength": 0.5}, "robust_strength: is not used with robust_mode 'nominal'"),
    ({"robust_mode": 1}, "robust_mode: Input should be 'robust', 'nominal' or 'matched'"),
])
def test_robust_mode_is_refused_on_one_line(fields: dict, expected: str, tmp_path: Path) -> None:
    """A bad robust_mode (or one that contradicts robust_strength) is one line naming the field, exit 2, no output."""
    with pytest.raises(ConfigError, match=expected.replace("(", r"\(").replace(")", r"\)")):
        build_scenario(fields, "scenario.yaml")
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    status, err = poise_main("run", str(scenario), "--out", str(tmp_path / "out"))
    assert_one_line_refusal(status, err, expected)
    assert not (tmp_path / "out").exists()
    with pytest.raises(ConfigError, match=r"sweep.yaml: run 1 \(robust_mode='lambda'\): robust_mode: Input should be"):
        plan_sweep({"controller": "zmp", "grid": {"robust_mode": ["robust", "lambda"]}}, "sweep.yaml")


def _loops(mode: str | None, strength: float | None = None,
           controller_name: str = "integrated") -> list:  # type: ignore[type-arg]
    """The EPSAC loops of a controller (integrated: ZMP x, y, pitch, roll; attitude: pitch, roll) built for ``mode``,
    started on COMAN, each with the error profile its penalty is matched on (None: the set-point step; a free-body
    loop's own)."""
    from poise.robot.registry import load_robot
    from poise.robot.estimator import Estimator
    from poise.robot.info import robot_info
    from poise.robot.model import RobotModel
    from poise.robot.sensors import SensorReader

    robot = RobotModel(load_robot("coman"), load_robot("coman").compile())
    state = Estimator(robot, 0.005).reset(SensorReader(robot).read(robot.standing_data()))
    controller = make_controller(controller_name, strength, mode)
    controller.reset(state, robot_info(robot, 0.005))
    zmp_axes = controller.zmp.axes if controller_name == "integrated" else []
    attitude_axes = controller.attitude.axes if controller_name == "integrated" else controller.axes
    return [(axis.mpc, None) for axis in zmp_axes] + [(axis.mpc, axis.match_error) for axis in attitude_axes]


def _first_move(loop: Epsac, profile: np.ndarray | None) -> float:
    """The unconstrained move from rest per unit error of ``profile`` (the set-point step's γ if None)."""
    return loop.first_move_gain if profile is None else float(gain_row(loop.G_used, loop.weight) @ profile)


@pytest.mark.parametrize(("controller_name", "free_body_loops"), [("integrated", 1), ("attitude", 2)])
def test_each_mode_reaches_every_epsac_loop(controller_name: str, free_body_loops: int) -> None:
    """robust: G_c, no penalty; nominal: G, no penalty; matched: G with the penalty that moves as robust does.
    I's roll loop returns the trunk as a free body, and both of the attitude controller's loops do."""
    robust, nominal, matched = (_loops(m, controller_name=controller_name) for m in ("robust", "nominal", "matched"))
    assert sum(profile is not None for _, profile in robust) == free_body_loops
    for (r, profile), (n, _), (m, _) in zip(robust, nominal, matched):
        assert not np.allclose(r.G_used, r.G) and r.weight == 0.0
        assert np.allclose(n.G_used, n.G) and n.weight == 0.0
        assert np.allclose(m.G_used, m.G) and m.weight > 0.0
        robust_move, nominal_move = _first_move(r, profile), _first_move(n, profile)
        assert _first_move(m, profile) == pytest.approx(robust_move, rel=1e-6)
        if profile is None:
            assert abs(nominal_move) > 5 * abs(robust_move)
        else:  # the nominal free-body loop moves the trunk away from upright (docs/robust-extension.md)
            assert nominal_move * robust_move < 0.0
    half = _loops("matched", 0.5, controller_name)
    assert all(0.0 < h.weight < m.weight for (h, _), (m, _) in zip(half, matched))  # to strength 0.5: less penalty
    assert make_controller("open-loop", None, "matched").name == "open-loop"  # no EPSAC: nothing to set


@pytest.mark.parametrize(("controller", "peak_n", "metric", "nominal_differs"), [
    # its default is robust: nominal must differ. At 40 N its ZMP stays 5 cm inside the toes, where the pitch
    # loop's ZMP bound does not act; at 80 N that bound holds every mode's trunk alike (5.6–5.8°).
    ("attitude", 40.0, "torso_pitch_max_deg", 2.0),
    ("zmp", 80.0, "com_dev_max_m", 1.3),  # its default is nominal: robust must differ
])
def test_short_closed_loop_run_of_each_mode(controller: str, peak_n: float, metric: str,
                                            nominal_differs: float) -> None:
    """A push at the neck: every mode stands; matched ≈ robust; nominal is another controller."""
    values = {}
    for mode in ("robust", "nominal", "matched"):
        outcome = run(controller, 1.0, push={**SMALL_PUSH, "peak_n": peak_n}, robust_mode=mode)
        assert not outcome.metrics["fell"]
        values[mode] = outcome.metrics[metric]
    assert values["matched"] == pytest.approx(values["robust"], rel=0.05)
    ratio = values["nominal"] / values["robust"]
    assert max(ratio, 1.0 / ratio) > nominal_differs


def test_loop_table_matched_law_equals_the_robust_one() -> None:
    """docs/robust-extension.md: on every shipped loop the matched penalty gives the robust loop's move on a unit
    position error exactly and on a unit rate error within 3 %; the N1 readings are as documented."""
    table = loop_table("coman")
    for modes in table["loops"].values():
        robust, matched = modes["robust"], modes["matched"]
        assert matched["per_position"] == pytest.approx(robust["per_position"], rel=1e-6)
        assert matched["per_rate"] == pytest.approx(robust["per_rate"], rel=0.03)
        assert robust["weight"] == 0.0 < matched["weight"]
    cart, integrator = table["n1"].values()
    assert cart["0"]["cond_c"] < 1.05 and cart["1"]["gamma_nominal"] / cart["1"]["gamma_robust"] < 1.02
    assert integrator["0"]["sigma_c"] == integrator["0"]["sigma"]


def _row(controller: str, mode: str | None, peak: float, fell: bool, pitch: float, **condition: object) -> dict:
    scenario = build_scenario({"controller": controller, "robust_mode": mode, "duration_s": 4.0,
                               "push": {"peak_n": peak, "duration_s": 0.1, "body": "neck"}, **condition}, "row")
    return {**scenario_columns(scenario), "fell": int(fell), "torso_pitch_max_deg": pitch, "com_dev_max_m": 0.05,
            "com_settling_time_s": None if fell else 1.5}


def test_analysis_counts_rescues_harms_and_disagreements() -> None:
    """Against the open loop on the same push and condition, and robust against matched run by run."""
    rows = [_row(OPEN_LOOP, None, 160, False, 10.0), _row(OPEN_LOOP, None, 180, True, 45.0),
            _row(OPEN_LOOP, None, 160, True, 45.0, mismatch={"mass_scale": 0.8})]
    for peak, condition, fell in ((160, {}, (False, True, False)), (180, {}, (False, False, True)),
                                  (160, {"mismatch": {"mass_scale": 0.8}}, (False, False, False))):
        for mode, f in zip(("robust", "nominal", "matched"), fell):
            rows.append(_row("zmp", mode, peak, f, 6.0 + (mode == "matched"), **condition))
    analysis = analyse(rows)
    counts = analysis["counts"]
    assert counts["zmp robust"] == {"runs": 3, "stood": 3, "rescues": 2, "harms": 0}
    assert counts["zmp nominal"] == {"runs": 3, "stood": 2, "rescues": 2, "harms": 1}
    assert counts["zmp matched"] == {"runs": 3, "stood": 2, "rescues": 1, "harms": 0}
    assert analysis["robust_matched_disagreements"] == [
        {"controller": "zmp", "condition": "nominal", "peak_n": 180.0, "robust_fell": False, "nominal_fell": False,
         "matched_fell": True}]
    assert analysis["conditions"] == ["nominal", "mass_scale 0.8"]
    assert analysis["differences_both_stood"]["zmp robust − matched"]["pitch"] == {"runs": 2, "median": -1.0,
                                                                                  "max_abs": 1.0}
    text = markdown({"robot": "coman", "loops": {}, "n1": {}}, analysis)
    assert "| zmp matched | 2 / 3 | 1 | 0 | 1/2 | 1/1 |" in text
    assert "| zmp | nominal | 180 | stood | stood | fell |" in text


def test_shipped_study_sets_every_variant_beside_the_open_loop() -> None:
    """robust-vs-penalty.yaml: 4 controllers × 3 modes + the open loop on 3 pushes × 8 conditions, all paired."""
    plan = load_sweep("robust-vs-penalty")
    assert len(plan.runs) == 13 * 3 * 8
    place = lambda s: (s.push.peak_n, s.mismatch, s.sensors, s.seed)  # noqa: E731
    open_loop = {place(r.scenario) for r in plan.runs if r.scenario.controller == OPEN_LOOP}
    variants = [r.scenario for r in plan.runs if r.scenario.controller != OPEN_LOOP]
    assert {s.robust_mode for s in variants} == {"robust", "nominal", "matched"}
    assert all(place(s) in open_loop for s in variants) and len(open_loop) == 24


def test_sweep_figures_write_the_report(tmp_path: Path) -> None:
    """`poise sweep robust-vs-penalty --figures` draws this study's report (the plan varies robust_mode)."""
    from poise.experiments.sweep import ResultsDB
    from poise.experiments.sweep.figures import sweep_figures

    db = ResultsDB(tmp_path / "results.sqlite")
    db.create()
    rows = [_row(OPEN_LOOP, None, 180, True, 45.0)] + [
        _row(c, m, 180, m == "nominal", 5.0) for c in ("zmp", "attitude") for m in ("robust", "nominal", "matched")]
    for i, row in enumerate(rows):
        db.insert({"run_id": f"r{i}", "status": "ok", **row})
    db.close()
    paths = sweep_figures(load_sweep("robust-vs-penalty"), tmp_path / "results.sqlite", tmp_path)
    assert [p.name for p in paths] == ["robust_vs_penalty.png", "robust_vs_penalty.md", "robust_vs_penalty.json"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert "| attitude robust | 1 / 1 | 1 | 0 |" in paths[1].read_text()
