"""Does the robust SVD extension do anything a move penalty does not? The study's tables and figure.

The extension (:mod:`poise.epsac.robust`) and a move penalty λ both lower
an EPSAC loop's first move (:mod:`poise.epsac.gain`). A sweep over the
scenario key ``robust_mode`` (``poise sweep robust-vs-penalty``) runs every
EPSAC controller *robust* (the extension), *nominal* and *matched* (the
nominal G with the λ that gives each loop the robust first move), beside the
open loop on the same push and condition. Two parts:

- :func:`loop_table`: for each EPSAC loop of the shipped controllers, what
  the modes make of its unconstrained law (λ, the first-move gain γ and the
  move per unit of position and rate error from rest), and the paper's two
  readings of N1 (0 and 1) for the cart-table and the double integrator: σ,
  cond(G), γ with and without the extension, and the matched λ;
- :func:`analyse`: the study's rows: per variant (controller, mode) the
  runs it stood, rescues (stood where the open loop fell) and harms (fell
  where it stood), by condition; the medians of the torso pitch, CoM
  excursion and settling time over the runs all three modes of a controller
  stood; and robust against matched (and nominal) run by run.

:func:`robust_vs_penalty_report` writes ``robust_vs_penalty.json``,
``robust_vs_penalty.md`` and ``robust_vs_penalty.png``.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from poise.config import Scenario
from poise.control.attitude import ATTITUDE_PITCH, ATTITUDE_ROLL, AttitudeAxis, AttitudeParams
from poise.control.integrated import INTEGRATED_ATTITUDE, INTEGRATED_ROLL
from poise.control.registry import ROBUST_MODES
from poise.control.zmp import ZmpAxis, ZmpParams
from poise.epsac import first_move_gain, matched_weight, robustify
from poise.epsac.gain import nominal_g
from poise.errors import ConfigError
from poise.experiments.columns import PARAMETER_COLUMNS
from poise.experiments.no_harm import read_rows
from poise.experiments.plots import _pyplot, save_figure
from poise.io import write_study
from poise.models import cart_table_model, double_integrator_model
from poise.robot.info import robot_info
from poise.robot.model import RobotModel
from poise.robot.registry import load_robot

OPEN_LOOP = "open-loop"
#: Metrics compared between modes (name → (column, unit, format)).
METRICS = {"pitch": ("torso_pitch_max_deg", "°", ".1f"), "CoM": ("com_dev_max_m", "m", ".3f"),
           "settling": ("com_settling_time_s", "s", ".2f")}
#: Columns a variant's run and the open loop's differ in on the same push and condition.
_VARIANT_COLUMNS = ("controller", "robust_mode", "robust_strength")
#: Scenario columns that name sensor noise (``delay_s`` is a condition of its own).
_NOISE_PREFIX = "sensors_"


class RobustStudyError(ConfigError):
    """The rows cannot be read as a robust-vs-penalty study (one line)."""


# --------------------------------------------------------------------------- the loops


def _modes(base: object) -> dict[str, object]:
    """A loop's parameters in each mode: robust (strength 1), nominal, matched (strength 1 as λ)."""
    return {"robust": replace(base, robust=1.0, robust_via="svd"), "nominal": replace(base, robust=0.0),
            "matched": replace(base, robust=1.0, robust_via="penalty")}


def _law(make_axis, params: object, probe: float) -> dict[str, float]:  # type: ignore[no-untyped-def]
    """λ, γ and the first move per unit of position and of rate error, from rest (by stepping the loop)."""
    moves = []
    for position, rate in ((probe, 0.0), (0.0, probe)):
        axis, step = make_axis(params)
        moves.append(-step(axis, position, rate) / probe)
    return {"weight": axis.mpc.weight, "gamma": axis.mpc.first_move_gain, "per_position": moves[0],
            "per_rate": moves[1]}


def loop_table(robot: str = "coman", ts: float = 0.005) -> dict[str, object]:
    """What the three modes make of each EPSAC loop of the shipped controllers, and the N1 readings.

    Returns:
        ``loops``: name → mode → {weight, gamma, per_position, per_rate} (the
        move, in the input's unit, on a unit error from rest; position and rate
        moves are of the sign that reduces the error when positive);
        ``n1``: model → N1 → σ, σ_c, cond(G), cond(G_c), γ nominal and robust, matched λ.
    """
    spec = load_robot(robot)
    height = robot_info(RobotModel(spec, spec.compile()), ts).com_height_m

    def zmp(params):  # type: ignore[no-untyped-def]
        axis = ZmpAxis(params, height, ts)
        axis.reset()
        return axis, lambda a, c, v: a.acceleration(c, v, a.model_zmp(c), -math.inf, math.inf, 0.0)

    def attitude(params):  # type: ignore[no-untyped-def]
        return AttitudeAxis(params, ts), lambda a, angle, rate: a.acceleration(angle, rate, 0.0)

    loops = {"ZMP x, y (cart-table, N1 0)": (zmp, ZmpParams(), 1e-3),
             "attitude pitch (free-body return, N1 1)": (attitude, ATTITUDE_PITCH, 1e-3),
             "attitude roll (free-body return, N1 1)": (attitude, ATTITUDE_ROLL, 1e-3),
             "I, NI pitch (first order, N1 1)": (attitude, INTEGRATED_ATTITUDE, 1e-3),
             "I, NI roll (free-body return, N1 1)": (attitude, INTEGRATED_ROLL, 1e-3)}
    table = {name: {mode: _law(make, p, probe) for mode, p in _modes(base).items()}
             for name, (make, base, probe) in loops.items()}
    readings: dict[str, dict[str, dict[str, object]]] = {}
    zmp_p, att_p = ZmpParams(), AttitudeParams()
    for model, plant, n2, nu, alpha in ((f"cart-table (z_c {height:.3f} m, N2 {zmp_p.n2}, Nu {zmp_p.nu}, α {zmp_p.alpha:g})",
                                         cart_table_model(height, ts), zmp_p.n2, zmp_p.nu, zmp_p.alpha),
                                        (f"double integrator (N2 {att_p.n2}, Nu {att_p.nu}, α 0)",
                                         double_integrator_model(ts), att_p.n2, att_p.nu, 0.0)):
        readings[model] = {}
        for n1 in (0, 1):
            g = nominal_g(plant, n1, n2, nu)
            out = robustify(g, 1.0)
            gammas = [first_move_gain(plant, n1, n2, nu, robust=s, alpha=alpha) for s in (0.0, 1.0)]
            readings[model][str(n1)] = {
                "sigma": out.sigma.tolist(), "sigma_c": out.sigma_c.tolist(), "ratios": out.ratios.tolist(),
                "cond": float(out.sigma[0] / out.sigma[-1]), "cond_c": float(out.sigma_c[0] / out.sigma_c[-1]),
                "gamma_nominal": gammas[0], "gamma_robust": gammas[1],
                "matched_weight": matched_weight(plant, n1, n2, nu, robust=1.0, alpha=alpha)}
    return {"robot": robot, "com_height_m": height, "ts": ts, "loops": table, "n1": readings}


# --------------------------------------------------------------------------- the runs


def _condition(row: Mapping[str, object], varying: Sequence[str]) -> str:
    """``nominal``, ``mass_scale 0.8``, ``delay_s 0.02``, ``noise`` …: what differs from the defaults."""
    defaults = {}
    for section in ("mismatch", "sensors"):
        defaults |= {f"{section}_{k}": v for k, v in Scenario.model_fields[section].default_factory().model_dump().items()}
    parts, noisy = [], False
    for column in varying:
        value = row.get(column)
        if column not in defaults or value == defaults[column]:
            continue
        if column.startswith(_NOISE_PREFIX) and column != "sensors_delay_s":
            noisy = True
        else:
            parts.append(f"{column.split('_', 1)[1]} {value:g}")
    return ", ".join(parts + (["noise"] if noisy else [])) or "nominal"


def _variant(row: Mapping[str, object]) -> str:
    mode = row.get("robust_mode")
    return str(row["controller"]) if mode is None else f"{row['controller']} {mode}"


def analyse(rows: Sequence[Mapping[str, object]]) -> dict[str, object]:
    """The study's runs against the open loop, and the modes against each other (module docstring)."""
    if not rows:
        raise RobustStudyError("no finished push runs in the rows")
    columns = [c for c in PARAMETER_COLUMNS.values() if c in rows[0] and c not in _VARIANT_COLUMNS]
    varying = [c for c in columns if len({r.get(c) for r in rows}) > 1 and not c.startswith("push_")]
    place = lambda r: tuple(r.get(c) for c in columns)  # noqa: E731 (one push and condition)
    outcome: dict[tuple, dict[str, Mapping[str, object]]] = defaultdict(dict)
    for row in rows:
        outcome[place(row)][_variant(row)] = row
    if not any(OPEN_LOOP in per for per in outcome.values()):
        raise RobustStudyError("the study has no open-loop runs to compare with")
    controllers = sorted({str(r["controller"]) for r in rows if r.get("robust_mode") is not None})
    variants = [f"{c} {m}" for c in controllers for m in ROBUST_MODES]
    conditions = sorted({_condition(r, varying) for r in rows}, key=lambda c: (c != "nominal", c))
    peaks = sorted({float(r["push_peak_n"]) for r in rows})
    counts = {v: {"runs": 0, "stood": 0, "rescues": 0, "harms": 0} for v in [OPEN_LOOP, *variants]}
    cells: dict[str, dict[str, str]] = {v: {} for v in [OPEN_LOOP, *variants]}
    by_condition = {v: {c: [0, 0] for c in conditions} for v in [OPEN_LOOP, *variants]}
    paired: dict[str, dict[str, list[float]]] = {c: defaultdict(list) for c in controllers}
    both: dict[str, dict[str, list[float]]] = {f"{c} {pair}": defaultdict(list) for c in controllers
                                              for pair in ("robust − matched", "robust − nominal")}
    disagreements: list[dict[str, object]] = []
    for per in outcome.values():
        reference = per.get(OPEN_LOOP)
        if reference is None:
            continue
        any_row = next(iter(per.values()))
        condition, peak = _condition(any_row, varying), float(any_row["push_peak_n"])
        cell = f"{condition} | {peak:g} N"
        for name, row in per.items():
            if name not in counts:
                continue
            fell, open_fell = bool(row["fell"]), bool(reference["fell"])
            tally = counts[name]
            tally["runs"] += 1
            tally["stood"] += not fell
            tally["rescues"] += open_fell and not fell
            tally["harms"] += fell and not open_fell
            by_condition[name][condition][0] += not fell
            by_condition[name][condition][1] += 1
            cells[name][cell] = "harm" if fell and not open_fell else "rescue" if open_fell and not fell \
                else "fell" if fell else "stood"
        for controller in controllers:
            runs = {m: per.get(f"{controller} {m}") for m in ROBUST_MODES}
            if any(r is None for r in runs.values()):
                continue
            if len({bool(r["fell"]) for r in (runs["robust"], runs["matched"])}) > 1:
                disagreements.append({"controller": controller, "condition": condition, "peak_n": peak,
                                      **{f"{m}_fell": bool(r["fell"]) for m, r in runs.items()}})
            for other in ("matched", "nominal"):
                if not runs["robust"]["fell"] and not runs[other]["fell"]:
                    for metric, (column, _, _) in METRICS.items():
                        a, b = runs["robust"][column], runs[other][column]
                        if a is not None and b is not None:
                            both[f"{controller} robust − {other}"][metric].append(float(a) - float(b))
            if all(not r["fell"] for r in runs.values()):
                for mode, r in runs.items():
                    for metric, (column, _, _) in METRICS.items():
                        if r[column] is not None:
                            paired[controller][f"{mode} {metric}"].append(float(r[column]))
    medians = {c: {k: float(np.median(v)) for k, v in paired[c].items()} | {"runs": len(paired[c]["robust pitch"])}
               for c in controllers}
    differences = {k: {m: {"runs": len(v), "median": float(np.median(v)), "max_abs": float(np.max(np.abs(v)))}
                       for m, v in d.items()} for k, d in both.items()}
    return {"controllers": controllers, "variants": [OPEN_LOOP, *variants], "conditions": conditions,
            "peaks_n": peaks, "counts": counts, "by_condition": by_condition, "cells": cells,
            "medians_all_modes_stood": medians, "differences_both_stood": differences,
            "robust_matched_disagreements": disagreements}


# --------------------------------------------------------------------------- the report


def _fmt(value: float, spec: str) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else format(value, spec)


def markdown(loops: Mapping[str, object], analysis: Mapping[str, object]) -> str:
    """The loop table, the N1 readings and the study's tables as Markdown."""
    lines = [f"# Robust vs nominal vs λ-matched nominal EPSAC on {loops['robot']}", "",
             "## The loops' unconstrained laws", "",
             "Move on a unit error from rest: γ, per unit set-point step (poise.epsac.gain); position and rate, "
             "per unit of the measured error (m or rad, m/s or rad/s; input in m/s² or rad/s²).", "",
             "| loop | mode | λ | γ | per position | per rate |", "|---|---|---|---|---|---|"]
    for name, modes in loops["loops"].items():
        for mode, law in modes.items():
            lines.append(f"| {name} | {mode} | {law['weight']:.3g} | {law['gamma']:.4g} | {law['per_position']:.4g} |"
                         f" {law['per_rate']:.4g} |")
    lines += ["", "## The paper's N1 = 1 reading against N1 = 0", "",
              "| model | N1 | σ (first 3 … last) | σ_c | cond G | cond G_c | γ nominal | γ robust | ratio | matched λ |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    short = lambda v: ", ".join(f"{x:.3g}" for x in v[:3]) + (f" … {v[-1]:.3g}" if len(v) > 3 else "")  # noqa: E731
    for model, by_n1 in loops["n1"].items():
        for n1, r in by_n1.items():
            lines.append(f"| {model} | {n1} | {short(r['sigma'])} | {short(r['sigma_c'])} | {r['cond']:.3g} |"
                         f" {r['cond_c']:.3g} | {r['gamma_nominal']:.4g} | {r['gamma_robust']:.4g} |"
                         f" {r['gamma_nominal'] / r['gamma_robust']:.2f} | {r['matched_weight']:.3g} |")
    counts = analysis["counts"]
    lines += ["", f"## Against the open loop ({len(analysis['conditions'])} conditions × pushes of "
                  f"{', '.join(f'{p:g}' for p in analysis['peaks_n'])} N)", "",
              "Rescue: stood where the open loop fell; harm: fell where it stood.", "",
              "| variant | stood | rescues | harms | " + " | ".join(analysis["conditions"]) + " |",
              "|---|---|---|---|" + "---|" * len(analysis["conditions"])]
    for variant in analysis["variants"]:
        t = counts[variant]
        per = analysis["by_condition"][variant]
        lines.append(f"| {variant} | {t['stood']} / {t['runs']} | {t['rescues']} | {t['harms']} | "
                     + " | ".join(f"{per[c][0]}/{per[c][1]}" for c in analysis["conditions"]) + " |")
    lines += ["", "## Medians over the runs all three modes of a controller stood", "",
              "| controller | runs | " + " | ".join(f"{m} {metric} ({METRICS[metric][1]})" for metric in METRICS
                                                   for m in ROBUST_MODES) + " |",
              "|---|---|" + "---|" * (3 * len(METRICS))]
    for controller, med in analysis["medians_all_modes_stood"].items():
        lines.append(f"| {controller} | {med['runs']} | " + " | ".join(
            _fmt(med.get(f"{m} {metric}", math.nan), METRICS[metric][2]) for metric in METRICS for m in ROBUST_MODES) + " |")
    lines += ["", "## Run by run, where both stood (median and largest |difference|)", "",
              "| pair | runs | " + " | ".join(f"{metric} ({METRICS[metric][1]})" for metric in METRICS) + " |",
              "|---|---|" + "---|" * len(METRICS)]
    for pair, d in analysis["differences_both_stood"].items():
        runs = max((v["runs"] for v in d.values()), default=0)
        lines.append(f"| {pair} | {runs} | " + " | ".join(
            f"{_fmt(d[m]['median'], METRICS[m][2])} / {_fmt(d[m]['max_abs'], METRICS[m][2])}" if m in d else "–"
            for m in METRICS) + " |")
    disagreements = analysis["robust_matched_disagreements"]
    lines += [""]
    if disagreements:
        lines += ["## Where robust and matched differ in the outcome", "",
                  "| controller | condition | peak (N) | robust | nominal | matched |", "|---|---|---|---|---|---|"]
        word = lambda fell: "fell" if fell else "stood"  # noqa: E731
        lines += [f"| {d['controller']} | {d['condition']} | {d['peak_n']:g} | {word(d['robust_fell'])} |"
                  f" {word(d['nominal_fell'])} | {word(d['matched_fell'])} |" for d in disagreements]
    else:
        lines += ["Robust and matched had the same outcome (stood or fell) on every push and condition."]
    return "\n".join(lines) + "\n"


#: Cell colours: stood or fell (as the open loop did), rescue, harm.
_OUTCOMES = {"stood": "#b7e1a1", "fell": "#d9d9d9", "rescue": "#1a9641", "harm": "#d7191c"}


def figure(analysis: Mapping[str, object], path: Path) -> None:
    """Outcome per variant (rows) and condition and push (columns); the modes' medians per controller."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    plt = _pyplot()
    variants = analysis["variants"]
    columns = [f"{c} | {p:g} N" for c in analysis["conditions"] for p in analysis["peaks_n"]]
    kinds = list(_OUTCOMES)
    grid = np.full((len(variants), len(columns)), np.nan)
    for i, variant in enumerate(variants):
        for j, column in enumerate(columns):
            kind = analysis["cells"][variant].get(column)
            if kind is not None:
                grid[i, j] = kinds.index(kind)
    fig = plt.figure(figsize=(max(8.0, 0.32 * len(columns) + 3.0), 8.5))
    top = fig.add_subplot(2, 1, 1)
    top.imshow(grid, cmap=ListedColormap(list(_OUTCOMES.values())), vmin=-0.5, vmax=len(kinds) - 0.5,
               aspect="auto", interpolation="nearest")
    top.set_yticks(range(len(variants)), variants, fontsize=7)
    top.set_xticks(range(len(columns)), columns, rotation=90, fontsize=6)
    top.legend(handles=[Patch(color=c, label=k) for k, c in _OUTCOMES.items()], fontsize=7, ncol=4,
               loc="lower left", bbox_to_anchor=(0.0, 1.0))
    medians = analysis["medians_all_modes_stood"]
    controllers = list(medians)
    for k, (metric, (_, unit, _)) in enumerate(METRICS.items()):
        ax = fig.add_subplot(2, len(METRICS), len(METRICS) + k + 1)
        for m, mode in enumerate(ROBUST_MODES):
            values = [medians[c].get(f"{mode} {metric}", np.nan) for c in controllers]
            ax.bar(np.arange(len(controllers)) + (m - 1) * 0.27, values, width=0.27, label=mode)
        ax.set_xticks(range(len(controllers)), controllers, rotation=30, fontsize=7)
        ax.set_title(f"median {metric} ({unit})", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7)
    fig.suptitle("Robust vs nominal vs λ-matched nominal against the open loop on the same push: outcomes (top), "
                 "medians over runs all three modes stood (bottom)", fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def robust_vs_penalty_report(db_path: str | Path, out_dir: str | Path) -> list[Path]:
    """Write ``robust_vs_penalty.png``, ``.md`` and ``.json`` (last: complete) from a sweep's rows."""
    rows = [r for r in read_rows(db_path) if r.get("push_peak_n") is not None]
    robots = {str(r["robot"]) for r in rows}
    if len(robots) > 1:
        raise RobustStudyError(f"the rows hold {len(robots)} robots; the study is of one")
    analysis = analyse(rows)
    loops = loop_table(robots.pop())
    return write_study(out_dir, "robust_vs_penalty", lambda png: figure(analysis, png), markdown(loops, analysis),
                       {"loops": loops, **analysis})
