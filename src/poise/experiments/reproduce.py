"""`poise reproduce`: the seed paper's experiments on poise's COMAN, beside the paper's numbers.

The plan is the list of figures of :mod:`poise.experiments.paper`; each
figure runs one shipped scenario with a set of controllers. Runs are independent and spread over processes; the
results are deterministic (the same command gives the same results.json,
apart from timings: the runs' are kept out of it; a full run's
``cost_per_tick``, measured on runs of its own by :func:`tick_cost`, is the one
part that varies).

A full run also maps the push-recovery capacity of :data:`CAPACITY_CONTROLLERS`
(with ``baselines``, of :data:`BASELINE_CONTROLLERS` too): the impulse in
:data:`CAPACITY_DIRECTIONS` directions at the neck and the force held at each
of :data:`HELD_PUSH_POINTS`, then each controller's cost per tick.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from poise.config import Scenario, build_scenario
from poise.validation import load_yaml
from poise.control.registry import CONTROLLERS
from poise.experiments.capacity import CapacitySettings, capacity_maps
from poise.experiments.figures import figure_files
from poise.experiments.metrics import TIMING_METRICS
from poise.experiments.paper import FIGURES, OFFSET_THRESHOLD_M, PAPER_NUMBERS, STIFF_SUFFIX, PaperNumber
from poise.experiments.report import write_report
from poise.experiments.run import json_ready
from poise.loop import RunOutcome, run
from poise.experiments.summary import summary_markdown
from poise.experiments.verdict import TOLERANCE_TEXT, tally, verdict
from poise.experiments.why import ball_transfer, why

SCENARIOS = resources.files("poise.experiments") / "scenarios"


def scenario_file(name: str) -> Path:
    """The path of a shipped scenario."""
    return Path(str(SCENARIOS / f"{name}.yaml"))


def load_scenario(name: str, **overrides: object) -> Scenario:
    """A shipped scenario with some fields replaced."""
    path = scenario_file(name)
    return build_scenario({**load_yaml(path), **overrides}, str(path))


#: The capacity map of the full reproduction: these controllers, this many directions.
CAPACITY_CONTROLLERS = ("integrated", "zmp", "open-loop")
#: What ``baselines`` adds to the capacity map and the held pushes: the DCM stabilizer and the whole-body
#: planner, an offline baseline at ~0.1× real time on 2 cores (about half an hour more).
BASELINE_CONTROLLERS = ("dcm", "predictive-sampling")
CAPACITY_DIRECTIONS = 8
#: The held pushes of the full reproduction: the largest constant force held 2 s forward at these points.
HELD_PUSH_POINTS = ("neck", "pelvis")
#: Simulated time of the unpushed standing run that measures each capacity controller's cost per tick (s).
TICK_COST_RUN_S = 1.0


@dataclass
class Reproduction:
    """Every run of the reproduction, by (figure, controller), and the capacity map (full runs only)."""

    outcomes: dict[tuple[str, str], RunOutcome] = field(default_factory=dict)
    wall_time_s: float = 0.0
    capacity: dict | None = None
    held: dict[str, dict] = field(default_factory=dict)
    tick_cost: dict[str, dict[str, float]] = field(default_factory=dict)

    def metric(self, figure: str, controller: str, name: str) -> object:
        """A metric of one run."""
        return self.outcomes[(figure, controller)].metrics[name]


def plan(quick: bool) -> list[tuple[str, str, Scenario]]:
    """(figure, controller, scenario) of every run; --quick keeps the paper's figures, 3.5 s each."""
    runs = []
    for figure in FIGURES:
        if quick and not figure.paper:
            continue
        for controller in figure.controllers:
            if controller not in CONTROLLERS:
                continue
            overrides: dict[str, object] = {"controller": controller, "actuation": figure.actuation}
            if quick:
                overrides["duration_s"] = 3.5
            runs.append((figure.key, controller, load_scenario(figure.scenario, **overrides)))
    return runs


def capacity_controllers(baselines: bool) -> tuple[str, ...]:
    """The controllers of a full run's capacity map, held pushes and cost per tick."""
    return CAPACITY_CONTROLLERS + (BASELINE_CONTROLLERS if baselines else ())


def capacity_requests() -> list[tuple[int, CapacitySettings]]:
    """A full run's capacity maps: the impulse at the neck, then a held push at each of :data:`HELD_PUSH_POINTS`."""
    return [(CAPACITY_DIRECTIONS, CapacitySettings())] + [
        (1, CapacitySettings(profile="constant", body=body)) for body in HELD_PUSH_POINTS]


def task_count(quick: bool, baselines: bool = False) -> int:
    """What ``progress`` of :func:`run_all` counts to: the distinct runs, then (full runs) per capacity
    controller its threshold searches (a direction of a map each) and its cost-per-tick run."""
    runs = len({scenario.model_dump_json() for _, _, scenario in plan(quick)})
    if quick:
        return runs
    per_controller = sum(directions for directions, _ in capacity_requests()) + 1
    return runs + len(capacity_controllers(baselines)) * per_controller


def tick_cost(controller: str) -> dict[str, float]:
    """``controller``'s wall time per control period on COMAN standing unpushed :data:`TICK_COST_RUN_S`.

    The mean, the median and the longest (µs) of the log's ``controller_us``,
    and the run's speed (× real time). The mean is what a period costs on
    average; for a planner that plans every second period the median falls
    between the periods that plan and those that do not, and the longest is a plan's.
    """
    outcome = run(build_scenario({"robot": "coman", "controller": controller, "duration_s": TICK_COST_RUN_S},
                                 "cost per tick"))
    return {"mean_us": float(np.mean(outcome.log["controller_us"])),
            "median_us": float(outcome.metrics["controller_time_median_us"]),
            "max_us": float(outcome.metrics["controller_time_max_us"]),
            "real_time_factor": float(outcome.metrics["real_time_factor"])}


def _run(scenario: Scenario) -> RunOutcome:
    return run(scenario)


def run_all(quick: bool = False, workers: int | None = None,
            progress: Callable[[int, int], None] | None = None, baselines: bool = False) -> Reproduction:
    """Run the plan, the same scenario only once whatever the figures that share it.

    ``progress(done, total)`` counts the runs, then (full runs) the capacity
    maps' searches and the cost-per-tick runs after them: one count from 1
    to :func:`task_count`. ``baselines`` adds :data:`BASELINE_CONTROLLERS` to a
    full run's capacity controllers (a quick run has none: ValueError).
    """
    if quick and baselines:
        raise ValueError("baselines: only a full run maps the capacity (not a quick one)")
    runs = plan(quick)
    unique: dict[str, Scenario] = {}
    for _, _, scenario in runs:
        unique.setdefault(scenario.model_dump_json(), scenario)
    keys = list(unique)
    total = task_count(quick, baselines)
    workers = workers or min(len(keys), os.cpu_count() or 1)
    started = time.perf_counter()
    results: dict[str, RunOutcome] = {}
    if workers <= 1:
        for i, key in enumerate(keys):
            results[key] = _run(unique[key])
            if progress:
                progress(i + 1, total)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(_run, unique[key]): key for key in keys}
            from concurrent.futures import as_completed

            for done, future in enumerate(as_completed(futures), start=1):
                results[futures[future]] = future.result()
                if progress:
                    progress(done, total)
    reproduction = Reproduction()
    for figure, controller, scenario in runs:
        reproduction.outcomes[(figure, controller)] = results[scenario.model_dump_json()]
    if not quick:
        finished = len(keys)

        def after(done: int, _: int) -> None:
            if progress:
                progress(finished + done, total)

        controllers = list(capacity_controllers(baselines))
        impulse, *held = capacity_maps("coman", controllers, capacity_requests(), workers, after)
        reproduction.capacity = impulse
        reproduction.held = dict(zip(HELD_PUSH_POINTS, held))
        finished = total - len(controllers)
        for i, controller in enumerate(controllers):  # one at a time: no other run competes for the cores
            reproduction.tick_cost[controller] = tick_cost(controller)
            after(i + 1, total)
    reproduction.wall_time_s = time.perf_counter() - started
    return reproduction


def _ours(number: PaperNumber, outcome: RunOutcome) -> float | bool | None:
    """Our value of ``number`` in ``outcome`` (None: the robot fell, a settling or deviation says nothing)."""
    ours = outcome.metrics[number.metric]
    if number.metric not in ("fell", "torso_pitch_max_deg") and outcome.result.fell:
        return None
    if number.metric == "com_final_offset_m":
        return abs(float(ours)) > OFFSET_THRESHOLD_M
    return ours


def _judged(number: PaperNumber, outcome: RunOutcome) -> tuple[float | bool | None, str, str | None]:
    """(ours, verdict, why): a pitch of a robot that fell is shown but cannot match."""
    ours = _ours(number, outcome)
    judged = None if outcome.result.fell and number.metric != "fell" else ours
    result = verdict(number.paper, judged, number.unit)
    return ours, result, why(number.metric, number.paper, outcome) if result == "differs" else None


def comparison(reproduction: Reproduction) -> list[dict[str, object]]:
    """The paper's numbers beside ours on both actuations, each judged, with the measured cause of a difference."""
    rows = []
    for number in PAPER_NUMBERS:
        elastic = reproduction.outcomes.get((number.figure, number.controller))
        stiff = reproduction.outcomes.get((number.figure + STIFF_SUFFIX, number.controller))
        if elastic is None or stiff is None:
            continue
        ours, verdict_elastic, why_elastic = _judged(number, elastic)
        ours_stiff, verdict_stiff, why_stiff = _judged(number, stiff)
        rows.append({
            "quantity": number.quantity,
            "paper": number.paper,
            "unit": number.unit,
            "ours": ours,
            "ours_stiff": ours_stiff,
            "fell": elastic.result.fell,
            "fell_stiff": stiff.result.fell,
            "verdict": verdict_elastic,
            "verdict_stiff": verdict_stiff,
            "why": why_elastic,
            "why_stiff": why_stiff,
            "run": {"figure": number.figure, "scenario": elastic.result.scenario.name, "controller": number.controller},
        })
    return rows


def comparison_tally(rows: list[dict[str, object]]) -> dict[str, dict[str, int]]:
    """How many rows match, are close or differ, per actuation."""
    return {"series-elastic": tally([str(r["verdict"]) for r in rows]),
            "stiff": tally([str(r["verdict_stiff"]) for r in rows])}


def results_document(reproduction: Reproduction, quick: bool) -> dict[str, object]:
    """``results.json``: the comparison and every run's metrics (timings left out: they vary)."""
    runs = []
    for (figure, controller), outcome in sorted(reproduction.outcomes.items()):
        metrics = {k: v for k, v in outcome.metrics.items() if k not in TIMING_METRICS}
        runs.append({"figure": figure, "controller": controller, "scenario": outcome.result.scenario.name,
                     "actuation": outcome.result.scenario.actuation,
                     "fall_reason": outcome.result.fall_reason, "metrics": metrics})
    rows = comparison(reproduction)
    document = {"quick": quick, "tolerance": TOLERANCE_TEXT, "tally": comparison_tally(rows), "comparison": rows,
                "runs": runs}
    ball = {}
    for key in ("fig5", "fig5" + STIFF_SUFFIX):
        outcome = reproduction.outcomes.get((key, "open-loop"))
        if outcome is not None:
            transferred, restitution = ball_transfer(outcome)
            ball[outcome.result.scenario.actuation] = {"carried_ns": outcome.result.scenario.ball.mass_kg
                                                       * outcome.result.scenario.ball.speed_m_s,
                                                       "transferred_ns": transferred, "restitution": restitution}
    document["ball_open_loop"] = ball
    if reproduction.capacity is not None:
        document["capacity"] = reproduction.capacity
    if reproduction.held:
        document["held_push"] = reproduction.held
    if reproduction.tick_cost:
        document["cost_per_tick"] = {"run": f"COMAN standing unpushed {TICK_COST_RUN_S:g} s, series-elastic, "
                                            "one run at a time; wall time, which varies with the machine and its load",
                                     "controllers": reproduction.tick_cost}
    return json_ready(document)  # type: ignore[return-value]


def write_outputs(reproduction: Reproduction, out_dir: Path, quick: bool, video: bool) -> list[Path]:
    """Figures, snapshots, results.json, then report.html last (its presence means complete)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    report = out_dir / "report.html"
    report.unlink(missing_ok=True)  # no stale report claiming a complete run
    written = figure_files(reproduction, out_dir, video=video)
    document = results_document(reproduction, quick)
    results = out_dir / "results.json"
    results.write_text(json.dumps(document, indent=2) + "\n")
    summary = out_dir / "summary.md"
    summary.write_text(summary_markdown(json.loads(results.read_text())) + "\n")
    written += [results, summary]
    written.append(write_report(reproduction, document, out_dir, quick=quick, files=written))
    return written


def clear_outputs(out_dir: Path) -> None:
    """Remove a previous reproduction's files from ``out_dir`` (only poise's own)."""
    for name in ("report.html", "results.json", "summary.md"):
        (Path(out_dir) / name).unlink(missing_ok=True)
    figures = Path(out_dir) / "figures"
    if figures.is_dir():
        shutil.rmtree(figures)
