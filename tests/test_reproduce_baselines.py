"""`poise reproduce --baselines`: the planner and dcm in the capacity map, and every controller's cost per tick."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from poise.experiments import reproduce
from poise.experiments.capacity import capacity_maps
from poise.experiments.report import write_report
from poise.experiments.reproduce import (BASELINE_CONTROLLERS, CAPACITY_CONTROLLERS, CAPACITY_DIRECTIONS,
                                         HELD_PUSH_POINTS, Reproduction, capacity_controllers, results_document,
                                         run_all, task_count)
from poise.loop import run

COST = {"mean_us": 51000.0, "median_us": 17000.0, "max_us": 99000.0, "real_time_factor": 0.1}


def test_baselines_add_dcm_and_the_planner_to_the_capacity_controllers_and_the_count() -> None:
    assert capacity_controllers(False) == CAPACITY_CONTROLLERS
    assert capacity_controllers(True) == CAPACITY_CONTROLLERS + ("dcm", "predictive-sampling")
    per_controller = CAPACITY_DIRECTIONS + len(HELD_PUSH_POINTS) + 1  # the searches and the cost-per-tick run
    assert task_count(False, True) - task_count(False) == len(BASELINE_CONTROLLERS) * per_controller
    assert task_count(True) == len({s.model_dump_json() for _, _, s in reproduce.plan(True)})


def test_progress_counts_every_task_of_a_full_run_with_the_baselines(monkeypatch: pytest.MonkeyPatch) -> None:
    """run_all counts to task_count, once each, whatever the controllers (the runs themselves stubbed out)."""
    seen: list[str] = []

    def maps(robot, controllers, requests, workers, progress):  # type: ignore[no-untyped-def]
        seen.extend(controllers)
        tasks = sum(len(controllers) * directions for directions, _ in requests)
        for done in range(1, tasks + 1):
            progress(done, tasks)
        return [{"controllers": {c: [0.0] * n for c in controllers}} for n, _ in requests]

    monkeypatch.setattr(reproduce, "_run", lambda scenario: scenario)
    monkeypatch.setattr(reproduce, "capacity_maps", maps)
    monkeypatch.setattr(reproduce, "tick_cost", lambda controller: dict(COST))
    counts: list[tuple[int, int]] = []
    result = run_all(workers=1, progress=lambda done, total: counts.append((done, total)), baselines=True)
    total = task_count(False, True)
    assert counts == [(i, total) for i in range(1, total + 1)]
    assert seen == list(capacity_controllers(True))
    assert set(result.held) == set(HELD_PUSH_POINTS) and list(result.tick_cost) == seen
    with pytest.raises(ValueError, match="baselines"):
        run_all(quick=True, baselines=True)


def test_pooled_maps_are_the_maps_one_at_a_time(monkeypatch: pytest.MonkeyPatch) -> None:
    """capacity_maps splits its searches back into one map per request, in order."""
    from poise.experiments import capacity
    from poise.experiments.capacity import CapacitySettings, capacity_map

    monkeypatch.setattr(capacity, "_task", lambda task: len(task[1]) + task[2])
    requests = [(2, CapacitySettings()), (1, CapacitySettings(profile="constant", body="pelvis"))]
    pooled = capacity_maps("coman", ["dcm", "zmp"], requests, workers=1)
    assert pooled == [capacity_map("coman", ["dcm", "zmp"], n, settings, workers=1) for n, settings in requests]
    assert pooled[0]["controllers"] == {"dcm": [3.0, 183.0], "zmp": [3.0, 183.0]}


def _synthetic(tmp_path: Path) -> Reproduction:
    """One short real run (the report's model section reads it), synthetic capacities and costs."""
    outcome = run({"robot": "coman", "controller": "open-loop", "duration_s": 0.2})
    controllers = capacity_controllers(True)
    capacity = {"controllers": {c: [10.0, 12.0] for c in controllers}, "directions_deg": [0.0, 180.0],
                "ankle_bound_at_push_height_ns": [12.1, 6.5], "finite_push_bound_ns": [12.1, 6.5], "tolerance_ns": 0.5,
                "push": {"duration_s": 0.1}}
    held = {"controllers": {c: [30.0] for c in controllers}, "held_force_bound_n": [43.6],
            "held_force_bound_far_edge_n": [60.0], "held_force_onset_bound_n": [44.6], "tolerance_n": 2.0,
            "push": {"duration_s": 2.0, "ramp_s": 0.02}}
    costs = {c: {"mean_us": 200.0, "median_us": 190.0, "max_us": 400.0, "real_time_factor": 4.0}
             for c in controllers}
    costs["predictive-sampling"] = dict(COST)
    (tmp_path / "figures").mkdir()
    (tmp_path / "figures" / "capacity.png").write_bytes(b"\x89PNG")
    return Reproduction(outcomes={("standing", "open-loop"): outcome}, capacity=capacity,
                        held={"neck": held, "pelvis": held}, tick_cost=costs)


def test_report_and_results_carry_the_cost_per_tick(tmp_path: Path) -> None:
    reproduction = _synthetic(tmp_path)
    document = results_document(reproduction, quick=False)
    assert document["cost_per_tick"]["controllers"]["predictive-sampling"] == COST
    assert set(document["cost_per_tick"]["controllers"]) == set(capacity_controllers(True))
    json.dumps(document)  # serialisable
    report = write_report(reproduction, document, tmp_path, quick=False, files=[]).read_text()
    section = report[report.index("the cost per tick</h2>"):]
    assert "<tr><td>predictive-sampling</td><td class=num>51</td><td class=num>17</td><td class=num>99</td>" in section
    assert "<tr><td>dcm</td><td class=num>0.2</td>" in section
    assert "predictive-sampling: more than the 5 ms control period" in section and "offline baseline" in section
    assert "<td>predictive-sampling</td><td class=num>10.0</td>" in report  # its capacity beside the others'
    assert "reproduce --baselines</code> adds" not in report


def test_a_quick_run_has_no_cost_per_tick() -> None:
    assert "cost_per_tick" not in results_document(Reproduction(), quick=True)


def test_baselines_with_quick_is_one_line(tmp_path: Path) -> None:
    result = subprocess.run([sys.executable, "-m", "poise.cli", "reproduce", "--quick", "--baselines",
                             "--out", str(tmp_path)], capture_output=True, text=True)
    assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "--baselines" in result.stderr


def test_a_report_without_the_baselines_names_the_flag(tmp_path: Path) -> None:
    reproduction = _synthetic(tmp_path)
    for name in BASELINE_CONTROLLERS:
        del reproduction.capacity["controllers"][name]
    report = write_report(reproduction, results_document(reproduction, quick=False), tmp_path, quick=False,
                          files=[]).read_text()
    assert "<code>poise reproduce --baselines</code> adds dcm" in report
