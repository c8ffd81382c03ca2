"""Tests of poise.experiments.versus_open_loop, and of the shipped studies set against the open loop."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from poise.experiments.columns import scenario_columns
from poise.experiments.sweep import load_sweep, main
from poise.experiments.versus_open_loop import (
    OpenLoopComparisonError,
    analyse,
    figure,
    markdown,
    pair_with_open_loop,
    tally,
)

#: The open loop's impulse capacity at the neck (N·s, 0.1 s half sine, series-elastic COMAN, measured
#: 2026-12-15 by `poise capacity --controller open-loop --directions 2 --tolerance 0.1`): a study's push
#: must need a controller.
OPEN_LOOP_CAPACITY_NS = {0.0: 10.5, 180.0: 5.7}
#: Every push of a shipped study is near that capacity (the 62 % pelvis push they had measured nothing),
#: and each study has pushes beyond it, scaled with the simulated mass (the capacity is about proportional).
NEAR, BEYOND = 0.95, 1.05


def row(controller: str, fell: bool, *, mass: float = 1.0, peak: float = 180.0, direction: float = 0.0,
        strength: float | None = None) -> dict[str, object]:
    """A row of a runs table: a neck push and a mass mismatch."""
    return {"controller": controller, "robust_strength": strength, "robot": "coman", "push_body": "neck",
            "push_shape": "half-sine", "push_duration_s": 0.1, "push_direction_deg": direction, "push_peak_n": peak,
            "mismatch_mass_scale": mass, "fell": int(fell)}


#: The open loop stands at mass 1.3 and falls at 1.0; zmp falls at 1.3 (a harm) and stands at 1.0 (a rescue);
#: dcm, with two robust strengths, stands at 1.0 with one and falls with the other.
TABLE = [row("open-loop", False, mass=1.3), row("open-loop", True, mass=1.0),
         row("zmp", True, mass=1.3), row("zmp", False, mass=1.0),
         row("dcm", False, mass=1.0, strength=0.0), row("dcm", True, mass=1.0, strength=1.0),
         row("dcm", False, mass=1.3, strength=1.0)]


def test_cases_pair_each_run_with_the_open_loop_on_the_same_push_and_condition() -> None:
    """zmp: one harm (fell at 1.3 where the open loop stood), one rescue; robust strength does not split a case."""
    cases, unmatched = pair_with_open_loop(TABLE)
    assert unmatched == 0 and len(cases) == 5
    zmp = tally(c for c in cases if c.row["controller"] == "zmp")
    assert zmp == {"cases": 2, "survived": 1, "open_loop_survived": 1, "harms": 1, "rescues": 1}
    dcm = tally(c for c in cases if c.row["controller"] == "dcm")
    assert dcm == {"cases": 3, "survived": 2, "open_loop_survived": 1, "harms": 0, "rescues": 1}


def test_a_run_without_its_open_loop_run_is_counted_not_paired() -> None:
    """A condition the open loop was not run under (mass 0.7, another push) is no case; no open loop at all is an error."""
    cases, unmatched = pair_with_open_loop([*TABLE, row("zmp", True, mass=0.7), row("zmp", True, peak=100.0)])
    assert len(cases) == 5 and unmatched == 2
    with pytest.raises(OpenLoopComparisonError, match="open-loop"):
        pair_with_open_loop([row("zmp", False)])


def test_analysis_counts_per_controller_push_and_factor_level_and_lists_the_harms(tmp_path: Path) -> None:
    """The summary per series and level; the Markdown names the harm's condition; the figure is a PNG."""
    analysis = analyse(TABLE)
    assert analysis["series"] == ["dcm, robust 0", "dcm, robust 1", "zmp"]
    assert analysis["factors"] == ["mismatch_mass_scale"]
    label = "neck 0°, half-sine 0.1 s, 180 N"
    assert analysis["open_loop"] == {label: {"runs": 2, "survived": 1}}
    assert analysis["summary"]["zmp"]["all"] == {"cases": 2, "survived": 1, "open_loop_survived": 1,
                                                 "harms": 1, "rescues": 1}
    assert analysis["by_factor"]["dcm, robust 1"]["mismatch_mass_scale"]["1.3"]["survived"] == 1
    assert analysis["pushes"][0]["impulse_ns"] == pytest.approx(2 * 180.0 * 0.1 / math.pi)
    text = markdown(analysis, "coman")
    assert "| zmp | neck 0°, half-sine 0.1 s, 180 N | mass_scale 1.3 |" in text
    figure(analysis, tmp_path / "v.png")
    assert (tmp_path / "v.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"



def test_the_analysis_does_not_depend_on_the_order_the_runs_were_stored_in() -> None:
    """A selective re-run stores its rows last: the report, its list of cases included, is the same."""
    assert json.dumps(analyse(TABLE)) == json.dumps(analyse(TABLE[::-1]))
    series = [case["series"] for case in analyse(TABLE[::-1])["cases"]]
    assert series == sorted(series)

def test_factors_switched_together_are_named_once() -> None:
    """Friction that changes with the mass (the same split of the runs) is reported as switched with it."""
    table = [r | {"mismatch_friction_scale": 2.0 if r["mismatch_mass_scale"] == 1.3 else 1.0} for r in TABLE]
    analysis = analyse(table)
    assert analysis["together"] == {"mismatch_friction_scale": "mismatch_mass_scale"}
    assert "friction scale was switched with mass scale" in markdown(analysis, "coman")


@pytest.mark.parametrize("name, factors", [
    ("robustness", {"mismatch_mass_scale", "mismatch_com_height_scale", "mismatch_friction_scale"}),
    ("sensing", {"sensors_delay_s", "sensors_encoder_rad", "sensors_force_n", "seed"}),
])
def test_shipped_studies_push_at_the_neck_near_and_beyond_the_open_loops_capacity_with_the_open_loop_as_a_row(
        name: str, factors: set[str]) -> None:
    """Every push at the neck, at least 0.95× the open loop's capacity there (× the simulated mass), pushes
    beyond 1.05× in both directions; the open loop run once per push and condition (no robust strength), and
    every controller run has its open-loop run."""
    plan = load_sweep(name)
    scenarios = [r.scenario for r in plan.runs]
    assert {s.controller for s in scenarios} == {"open-loop", "zmp", "attitude", "integrated", "integrated-ni"}
    beyond = set()
    for s in scenarios:
        assert s.push.body == "neck" and s.push.shape == "half-sine"
        fraction = s.push.impulse_ns / (OPEN_LOOP_CAPACITY_NS[s.push.direction_deg] * s.mismatch.mass_scale)
        assert fraction >= NEAR, s.push
        if fraction > BEYOND:
            beyond.add(s.push.direction_deg)
    assert beyond == {0.0, 180.0}
    columns = [scenario_columns(s) | {"fell": 0} for s in scenarios]
    open_loop = [c for c in columns if c["controller"] == "open-loop"]
    assert all(c["robust_strength"] is None for c in open_loop)
    cases = {(c["push_peak_n"], c["push_direction_deg"], *(c[f] for f in sorted(factors))) for c in columns}
    assert len(open_loop) == len(cases)
    cases, unmatched = pair_with_open_loop(columns)
    assert unmatched == 0 and len(cases) == len(columns) - len(open_loop)


def test_figures_of_a_study_against_the_open_loop(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`poise sweep … --figures` on a mismatch study with the open loop: robustness.png and the versus report."""
    sweep = tmp_path / "study.yaml"
    sweep.write_text("name: versus-tiny\nrobot: coman\ncontrollers: [open-loop, zmp]\nduration_s: 1.0\n"
                     "push: {peak_n: 150.0, duration_s: 0.1, body: neck, at_s: 0.5}\n"
                     "grid:\n  mismatch.mass_scale: [0.8, 1.2]\n")
    out = tmp_path / "out"
    assert main([str(sweep), "--out", str(out), "--workers", "1", "--figures"]) == 0
    assert "versus_open_loop.json" in capsys.readouterr().out
    report = json.loads((out / "versus_open_loop.json").read_text())
    assert report["robot"] == "coman" and len(report["cases"]) == 2 and report["unmatched"] == 0
    assert report["pushes"][0]["bound_ns"] == pytest.approx(12.1, abs=0.2)  # the capture-point bound at the neck
    assert (out / "robustness.png").exists() and (out / "versus_open_loop.md").exists()
