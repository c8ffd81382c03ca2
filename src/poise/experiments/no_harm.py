"""The no-harm study: every controller beside the open loop on the same pushes.

A stabilizer exists to do better than standing still. Over a sweep's rows
(``poise sweep no-harm``), a *case* is one push (point, shape, duration,
direction, peak); a controller *harms* in a case when it fell there and the
open loop stood (the cases of :mod:`poise.experiments.versus_open_loop`).
For each push point, shape and direction the grid capacity of a run set is
the largest peak below which every tried peak was survived; a controller's
*margin* there is its grid capacity over the open loop's. Beside them, what physics allows (:mod:`poise.physics`): the
capture-point bound for the push's duration at its height, or the force
held with the CoM over the ankles. And the settling: of the impulsive
(half-sine) cases where both stood, those where the controller's CoM
settled more than :data:`SETTLING_TOLERANCE_S` later than the open loop's
(``com_settling_time_s``: within 5 % of each run's own peak deviation).

:func:`no_harm_report` writes ``no_harm.json`` (cases, harms, margins,
bounds), ``no_harm.md`` (the tables) and ``no_harm.png`` (a panel per
controller and push kind: survived, fell, harmed, against direction and peak,
with the open loop's grid capacity and the bound drawn over it).
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from poise.experiments.plots import _pyplot, save_figure
from poise.experiments.versus_open_loop import (
    OPEN_LOOP,
    Case,
    OpenLoopComparisonError,
    pair_with_open_loop,
    push_bounds_n,
    read_rows,
    single_robot,
)
from poise.io import write_study

__all__ = ["NoHarmError", "OPEN_LOOP", "PushKind", "SETTLING_TOLERANCE_S", "analyse", "grid_capacity",
           "no_harm_report", "read_rows"]

#: A controller settles "slower" than the open loop when its settling time is longer by more than this (s):
#: ten control periods, above the metric's one-period resolution.
SETTLING_TOLERANCE_S = 0.05


class NoHarmError(OpenLoopComparisonError):
    """The rows cannot be read as a no-harm study (one line)."""


@dataclass(frozen=True)
class PushKind:
    """A family of pushes that differ only in direction and peak."""

    body: str
    shape: str
    duration_s: float

    @property
    def label(self) -> str:
        """``neck, half-sine 0.1 s``."""
        return f"{self.body}, {self.shape} {self.duration_s:g} s"


def grid_capacity(outcomes: Mapping[float, bool]) -> float:
    """The largest peak below which every tried peak was survived (0 if the smallest fell).

    Args:
        outcomes: peak (N) → fell.
    """
    capacity = 0.0
    for peak in sorted(outcomes):
        if outcomes[peak]:
            break
        capacity = peak
    return capacity


def _kind(row: Mapping[str, object]) -> PushKind:
    return PushKind(str(row["push_body"]), str(row["push_shape"]), float(row["push_duration_s"]))


def _push_case(row: Mapping[str, object]) -> dict[str, object]:
    """A run's controller and push (kind, direction, peak): the fields of a harm or a late settler."""
    kind = _kind(row)
    return {"controller": str(row["controller"]), "push": kind.label, "body": kind.body, "shape": kind.shape,
            "duration_s": kind.duration_s, "direction_deg": float(row["push_direction_deg"]),
            "peak_n": float(row["push_peak_n"])}


def analyse(rows: Sequence[Mapping[str, object]]) -> dict[str, object]:
    """Harms, margins and counts of a no-harm study's rows (see the module docstring).

    The cases and harms are :func:`~poise.experiments.versus_open_loop.pair_with_open_loop`'s.
    """
    rows = [r for r in rows if r.get("push_peak_n") is not None]
    table: dict[tuple[PushKind, float], dict[str, dict[float, bool]]] = defaultdict(lambda: defaultdict(dict))
    for row in rows:
        table[(_kind(row), float(row["push_direction_deg"]))][str(row["controller"])][float(row["push_peak_n"])] = \
            bool(row["fell"])
    if not table:
        raise NoHarmError("no push runs in the rows")
    controllers = sorted({c for per in table.values() for c in per} - {OPEN_LOOP})
    if not any(OPEN_LOOP in per for per in table.values()):
        raise NoHarmError("the study has no open-loop runs to compare with")
    paired, _ = pair_with_open_loop(rows)
    harms = [_push_case(c.row) for c in paired if c.harm]
    harms.sort(key=lambda h: (h["push"], h["direction_deg"], h["controller"], h["peak_n"]))
    cases = len(paired)
    margins: dict[str, dict[str, list[float]]] = {c: defaultdict(list) for c in controllers}
    capacities: dict[str, dict[str, dict[str, float]]] = defaultdict(lambda: defaultdict(dict))
    for (kind, direction), per in sorted(table.items(), key=lambda item: (item[0][0].label, item[0][1])):
        reference = per.get(OPEN_LOOP)
        if reference is None:
            continue
        open_capacity = grid_capacity(reference)
        capacities[kind.label][OPEN_LOOP][f"{direction:g}"] = open_capacity
        for controller in controllers:
            outcomes = per.get(controller, {})
            capacity = grid_capacity(outcomes)
            capacities[kind.label][controller][f"{direction:g}"] = capacity
            if open_capacity > 0.0:
                margins[controller][kind.label].append(capacity / open_capacity)
    settling, later = _settling(paired)
    summary = {c: {"harms": sum(h["controller"] == c for h in harms), **settling[c],
                   "margin_min": {k: min(v) for k, v in margins[c].items()},
                   "margin_median": {k: float(np.median(v)) for k, v in margins[c].items()}}
               for c in controllers}
    return {"controllers": controllers, "cases": cases, "harms": harms, "summary": summary, "settled_later": later,
            "grid_capacity_n": {k: dict(v) for k, v in capacities.items()},
            "kinds": sorted({kind.label for kind, _ in table})}


def _settling(cases: Sequence[Case]) -> tuple[defaultdict[str, dict[str, int]], list[dict[str, object]]]:
    """Per controller: ``settled_both``, the impulsive cases where both stood and settled, and
    ``settled_slower``, those where it settled more than :data:`SETTLING_TOLERANCE_S` later; and those
    cases themselves (the push, its settling time and the open loop's, s), by controller, push, direction
    and peak."""
    counts: defaultdict[str, dict[str, int]] = defaultdict(lambda: {"settled_both": 0, "settled_slower": 0})
    later: list[dict[str, object]] = []
    for case in cases:
        if case.fell or case.open_loop_fell or case.row["push_shape"] != "half-sine":
            continue
        ours, theirs = case.row.get("com_settling_time_s"), case.open_loop.get("com_settling_time_s")
        if ours is None or theirs is None or not (math.isfinite(float(ours)) and math.isfinite(float(theirs))):
            continue
        tally = counts[str(case.row["controller"])]
        tally["settled_both"] += 1
        if float(ours) > float(theirs) + SETTLING_TOLERANCE_S:
            tally["settled_slower"] += 1
            later.append({**_push_case(case.row), "settling_s": float(ours), "open_loop_settling_s": float(theirs)})
    later.sort(key=lambda c: (c["controller"], c["push"], c["direction_deg"], c["peak_n"]))
    return counts, later


def physical_bounds(robot: str, analysis: Mapping[str, object],
                    rows: Sequence[Mapping[str, object]]) -> dict[str, dict[str, float]]:
    """Per push kind and direction, the bound in the peak's unit (N): capture point or held force."""
    kinds = {_kind(r) for r in rows if r.get("push_peak_n") is not None}
    pushes = [(kind.body, kind.shape, kind.duration_s, float(d)) for kind in kinds
              for d in analysis["grid_capacity_n"][kind.label][OPEN_LOOP]]
    bounds: dict[str, dict[str, float]] = defaultdict(dict)
    for (body, shape, duration, direction), bound in push_bounds_n(robot, pushes).items():
        bounds[PushKind(body, shape, duration).label][f"{direction:g}"] = bound
    return dict(bounds)


def markdown(analysis: Mapping[str, object], bounds: Mapping[str, Mapping[str, float]]) -> str:
    """The harm table and the margin table as Markdown."""
    lines = [f"# No harm: {analysis['cases']} cases against the open loop", "",
             "| controller | harms | settled slower | " + " | ".join(f"margin {k} (min / median)"
                                                           for k in analysis["kinds"]) + " |",
             "|---|---|---|" + "---|" * len(analysis["kinds"])]
    for controller in analysis["controllers"]:
        s = analysis["summary"][controller]
        cells = [f"{s['margin_min'].get(k, math.nan):.2f} / {s['margin_median'].get(k, math.nan):.2f}"
                 for k in analysis["kinds"]]
        lines.append(f"| {controller} | {s['harms']} | {s['settled_slower']} of {s['settled_both']} | "
                     + " | ".join(cells) + " |")
    lines += ["", "Margin: the controller's grid capacity over the open loop's, per direction "
              "(the largest peak below which every tried peak was survived). Settled slower: of the half-sine "
              f"pushes both stood, those where its CoM settled more than {SETTLING_TOLERANCE_S:g} s after the open "
              "loop's (each within 5 % of its own peak deviation).", ""]
    if analysis["harms"]:
        lines += ["## Where a controller fell and the open loop stood", "",
                  "| controller | push | direction (°) | peak (N) | bound (N) |", "|---|---|---|---|---|"]
        for h in analysis["harms"]:
            bound = bounds.get(h["push"], {}).get(f"{h['direction_deg']:g}", math.nan)
            lines.append(f"| {h['controller']} | {h['push']} | {h['direction_deg']:g} | {h['peak_n']:g} | {bound:.0f} |")
    else:
        lines += ["No case where a controller fell and the open loop stood."]
    if analysis["settled_later"]:
        lines += ["", "## Where a controller settled later than the open loop", "",
                  "| controller | push | direction (°) | peak (N) | settling (s) | open loop's (s) |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {c['controller']} | {c['push']} | {c['direction_deg']:g} | {c['peak_n']:g} | "
                  f"{c['settling_s']:.2f} | {c['open_loop_settling_s']:.2f} |" for c in analysis["settled_later"]]
    return "\n".join(lines) + "\n"


def figure(rows: Sequence[Mapping[str, object]], analysis: Mapping[str, object],
           bounds: Mapping[str, Mapping[str, float]], path: Path) -> None:
    """A panel per controller (rows) and push kind (columns): survived, fell, harmed."""
    plt = _pyplot()
    controllers, kinds = analysis["controllers"], analysis["kinds"]
    fig, axes = plt.subplots(len(controllers), len(kinds), figsize=(3.0 * len(kinds), 1.9 * len(controllers)),
                             squeeze=False, sharex="col", sharey="col")
    fell: dict[tuple[str, str, float, float], bool] = {}
    for r in rows:
        if r.get("push_peak_n") is not None:
            kind = _kind(r)
            fell[(str(r["controller"]), kind.label, float(r["push_direction_deg"]), float(r["push_peak_n"]))] = \
                bool(r["fell"])
    harmed = {(h["controller"], h["push"], h["direction_deg"], h["peak_n"]) for h in analysis["harms"]}
    for i, controller in enumerate(controllers):
        for j, kind in enumerate(kinds):
            ax = axes[i, j]
            points = [(d, p, f) for (c, k, d, p), f in fell.items() if c == controller and k == kind]
            for marker, color, pick in (("o", "tab:green", lambda d, p, f: not f),
                                        ("x", "0.6", lambda d, p, f: f and (controller, kind, d, p) not in harmed),
                                        ("X", "tab:red", lambda d, p, f: (controller, kind, d, p) in harmed)):
                chosen = [(d, p) for d, p, f in points if pick(d, p, f)]
                if chosen:
                    ax.scatter(*zip(*chosen), marker=marker, s=14 if marker != "X" else 40, color=color)
            opened = analysis["grid_capacity_n"][kind][OPEN_LOOP]
            directions = sorted(float(d) for d in opened)
            ax.step(directions, [opened[f"{d:g}"] for d in directions], where="mid", color="k", lw=1.0)
            ax.plot(directions, [bounds[kind][f"{d:g}"] for d in directions], "k:", lw=1.0)
            if i == 0:
                ax.set_title(kind, fontsize=8)
            if j == 0:
                ax.set_ylabel(f"{controller}\npeak (N)", fontsize=8)
            if i == len(controllers) - 1:
                ax.set_xlabel("direction (°)", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle("Green: stood; grey ×: fell (so did the open loop); red X: fell where the open loop stood. "
                 "Line: the open loop's grid capacity; dotted: the physical bound", fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def no_harm_report(db_path: str | Path, out_dir: str | Path) -> list[Path]:
    """Write ``no_harm.png``, ``no_harm.md`` and ``no_harm.json`` (last: complete) from a sweep's rows."""
    rows = read_rows(db_path)
    analysis = analyse(rows)
    robot = single_robot(rows, NoHarmError)
    actuations = sorted({str(r["actuation"]) for r in rows})
    bounds = physical_bounds(robot, analysis, rows)
    return write_study(out_dir, "no_harm", lambda png: figure(rows, analysis, bounds, png), markdown(analysis, bounds),
                       {"robot": robot, "actuation": ", ".join(actuations), **analysis, "bound_n": bounds})


#: The README's block of the no-harm studies' findings (docs/no-harm/<robot>.json, a test checks it).
README_BEGIN = "<!-- no-harm:begin (generated from docs/no-harm/*.json by poise.experiments.no_harm.readme_lines) -->"
README_END = "<!-- no-harm:end -->"


def _bound(document: Mapping[str, object], harm: Mapping[str, object]) -> float:
    """The physical bound (N) of a harm's push kind and direction in a no_harm.json document."""
    return float(document["bound_n"][harm["push"]][f"{harm['direction_deg']:g}"])


def readme_lines(documents: Sequence[Mapping[str, object]]) -> list[str]:
    """One sentence per robot: every controller's harms among the cases where the open loop stood, and each harm."""
    lines = []
    for document in documents:
        summary = document["summary"]
        counts = ", ".join(f"{c} {summary[c]['harms']}" for c in sorted(summary, key=lambda c: summary[c]["harms"]))
        harms = "; ".join(f"{h['controller']} at {h['push']} {h['direction_deg']:g}° {h['peak_n']:g} N "
                          f"({h['peak_n'] / _bound(document, h):.0%} of the bound)"
                          for h in sorted(document["harms"], key=lambda h: (h["controller"], h["peak_n"]))
                          if h["controller"] != "compliant")
        slower = ", ".join(f"{c} {summary[c]['settled_slower']} of {summary[c]['settled_both']}"
                           for c in sorted(summary, key=lambda c: (summary[c]["settled_slower"], c)))
        joints = " with stiff joints" if document.get("actuation") == "stiff" else ""
        lines.append(f"On {document['robot']}{joints}, in {document['cases']} runs set against the open loop's on the "
                     f"same push, controllers fell where the open loop stood: {counts} times"
                     + (f"; besides the compliant stabilizer's: {harms}" if harms else "") + ". After the half-sine "
                     f"pushes both stood, the CoM settled more than {SETTLING_TOLERANCE_S:g} s later than the open "
                     f"loop's: {slower}.")
    return lines
