"""End-to-end test of `poise reproduce --quick`, and of the shipped scenario files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from poise.config import build_scenario
from poise.errors import ConfigError
from poise.validation import load_yaml
from poise.experiments.paper import FIGURES, PAPER_NUMBERS
from poise.experiments.reproduce import SCENARIOS, plan, scenario_file

SHIPPED = sorted(Path(str(SCENARIOS)).glob("*.yaml"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.stem)
def test_shipped_scenarios_load_and_validate(path: Path) -> None:
    """Every scenario file in the package is a valid scenario."""
    scenario = build_scenario(load_yaml(path), str(path))
    assert scenario.push is not None or scenario.ball is not None


def test_every_figure_has_its_scenario() -> None:
    """The reproduction plan only names shipped scenarios."""
    for figure in FIGURES:
        assert scenario_file(figure.scenario).exists(), figure.scenario


def test_malformed_scenario_file_is_one_line(tmp_path: Path) -> None:
    """A scenario with a wrong field gets one line naming the file and the field."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("push:\n  peak_n: 180\n  duration_s: 0.1\n  shape: square\n")
    with pytest.raises(ConfigError) as error:
        build_scenario(load_yaml(bad), str(bad))
    assert str(error.value).startswith(f"{bad}: push.shape: ")
    result = subprocess.run([sys.executable, "-m", "poise.cli", "run", str(bad)], capture_output=True, text=True)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1


def test_reproduce_quick_writes_everything(tmp_path: Path) -> None:
    """--quick writes report.html, results.json with the paper's numbers, and the figures."""
    out = tmp_path / "repro"
    (out).mkdir()
    (out / "report.html").write_text("stale")  # an old report must not survive
    result = subprocess.run([sys.executable, "-m", "poise.cli", "reproduce", "--quick", "--out", str(out)],
                            capture_output=True, text=True, timeout=900, env={"MUJOCO_GL": "egl", **__import__("os").environ})
    assert result.returncode == 0, result.stderr
    progress = [line for line in result.stderr.splitlines() if line.startswith("reproduce: ")]
    runs = len({s.model_dump_json() for _, _, s in plan(True)})
    assert len(progress) == runs and progress[-1].startswith(f"reproduce: {runs}/{runs} tasks done")  # not a terminal
    report = (out / "report.html").read_text()
    assert report.startswith("<!doctype html>") and report.rstrip().endswith("</html>")
    assert "http://" not in report and "https://" not in report  # self-contained
    assert "data:image/png;base64," in report
    document = json.loads((out / "results.json").read_text())
    assert document["quick"] is True
    rows = document["comparison"]
    assert {r["quantity"] for r in rows} >= {n.quantity for n in PAPER_NUMBERS if n.controller in ("zmp", "integrated")}
    for row in rows:
        assert set(row) == {"quantity", "paper", "unit", "ours", "ours_stiff", "fell", "fell_stiff", "verdict",
                            "verdict_stiff", "why", "why_stiff", "run"}
        assert set(row["run"]) == {"figure", "scenario", "controller"}
        for verdict, why in (("verdict", "why"), ("verdict_stiff", "why_stiff")):
            assert row[verdict] in ("matches", "close", "differs")
            assert (row[why] is not None) == (row[verdict] == "differs")  # every difference has its measured cause
    assert document["tally"]["stiff"]["matches"] == sum(r["verdict_stiff"] == "matches" for r in rows)
    assert {r["actuation"] for r in document["runs"]} == {"series-elastic", "stiff"}
    assert document["comparison"] and "What the runs show" in report
    for run in document["runs"]:
        assert {"fell", "torso_pitch_max_deg", "com_dev_max_m", "com_settling_time_s"} <= set(run["metrics"])
    for key in ("fig2", "fig3", "fig4", "fig5"):
        assert (out / "figures" / f"{key}.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "figures" / "fig5-integrated.png").exists() or (out / "figures" / "rendering-unavailable.txt").exists()


def test_reproduce_is_deterministic(tmp_path: Path) -> None:
    """Two quick runs give the same results.json."""
    from poise.experiments.reproduce import results_document, run_all

    first = results_document(run_all(quick=True, workers=1), quick=True)
    second = results_document(run_all(quick=True, workers=2), quick=True)
    assert json.dumps(first, sort_keys=True) == json.dumps(second, sort_keys=True)
