"""report.html: one self-contained page (images inline) a person opens in a browser."""

from __future__ import annotations

import base64
import dataclasses
import html
import math
import os
import platform
import sys
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path

from poise.control.attitude import AttitudeParams
from poise.control.zmp import ZmpParams
from poise.experiments.capacity import support_geometry
from poise.experiments.paper import FIGURES
from poise.experiments.summary import summary_lines
from poise.experiments.why import ball_transfer
from poise.io import atomic_output
from poise.robot.estimator import EstimatorParams
from poise.robot.ik import IkParams
from poise.robot.limits import Limits
from poise.robot.wrench import WrenchLimits

_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; color: #222; line-height: 1.45; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.fell { color: #b00; font-weight: 600; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
code { background: #f5f5f5; padding: 0 0.2em; }
.note { background: #fafae8; border-left: 4px solid #cc8; padding: 0.5em 1em; }
td.matches { color: #070; } td.close { color: #a60; } td.differs { color: #b00; }
"""

#: How poise's simulation differs from the paper's in method (what the outcomes are, the generated
#: sections say: every sentence there comes from results.json).
METHOD_NOTES = """
<ul>
<li><b>Two actuations.</b> <i>Series-elastic</i>: COMAN's leg pitch joints are 300 N·m/rad springs with
25 N·m·s/rad of damping, as its SEAs are, driven by a servo command that carries the commanded
motion's torque (inverse dynamics, contact wrenches shared within the feet's limits). <i>Stiff</i>: the
paper's assumption (its Fig. 1; ODE joint motors): every joint a constraint that tracks the IK's
references, solved with the contacts, with no torque feed-forward; a motor slips at its torque limit, as
ODE's motors with their force bound do (<code>poise.robot.actuation</code>).</li>
<li><b>References from the measured state.</b> The paper makes each reference from the measured state plus
a·Ts²/2. poise's controllers hold their own plan, relaxed toward the measured state
(<code>poise.control.plan</code>); the torso plan moves the trunk relative to the feet, as the IK realises it.</li>
<li><b>The ZMP reference is where the robot stands</b>, the CoM's ground projection at rest (reference/epsac.md
allows "the support-polygon centre (or a ZMP reference)"); the ZMP loop predicts the ZMP from its model
(<code>zmp_feedback</code> in <code>poise.control.zmp</code> says why).</li>
<li><b>The robust extension's reading is poise's own</b> (its paper, ref. [15], is not available);
see reference/epsac.md and <code>poise.epsac.robust</code>.</li>
</ul>
"""


def _image(path: Path) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(Path(path).stem)}">'


def _fmt(value: object, unit: str = "") -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g} {unit}".strip()
    return html.escape(f"{value} {unit}".strip())


def _outcome_cell(ours: object, fell: object, paper: object, unit: str) -> str:
    """Our value, or "fell" (with the pitch reached before the fall when there is one)."""
    if fell and ours is None:
        return "<span class=fell>fell</span>"
    if fell and not isinstance(paper, bool):
        return f"<span class=fell>fell</span> (max {_fmt(ours, unit)} before the fall)"
    return _fmt(ours, unit)


def _placement_notes(reproduction) -> str:  # type: ignore[no-untyped-def]
    """Where the soft push is applied and why, and what the ball passes on: computed, not written."""
    items = []
    soft = reproduction.outcomes.get(("fig4", "integrated"))
    if soft is not None:
        push = soft.result.scenario.push
        limits, within = [], []
        for body in ("pelvis", "torso", "neck"):
            geometry = support_geometry(soft.result.scenario.robot, body)
            held, _ = geometry.held_force_bounds_n(push.direction_deg)
            limits.append(f"{held:.0f} N at the {body} ({geometry.push_height_m:.2f} m)")
            within += [body] if push.peak_n <= held else []
        items.append(f"<li><b>The soft push's place.</b> The paper does not say where its {push.peak_n:g} N acted. "
                     "A constant force at height h is held with the feet flat and the CoM over the ankles while "
                     f"F·h ≤ m·g·d: {', '.join(limits)}; {push.peak_n:g} N is within that limit at: "
                     f"{', '.join(within) or 'none of them'}. poise applies it at the {html.escape(push.body)}.</li>")
    for actuation, key in (("series-elastic", "fig5"), ("stiff", "fig5-stiff")):
        ball = reproduction.outcomes.get((key, "open-loop"))
        if ball is None:
            continue
        config = ball.result.scenario.ball
        transferred, restitution = ball_transfer(ball)
        items.append(f"<li><b>The ball</b> ({actuation}, open loop): {config.mass_kg:g} kg at {config.speed_m_s:g} m/s "
                     f"carries {config.mass_kg * config.speed_m_s:.1f} N·s; it passed {transferred:.1f} N·s to the "
                     f"robot and rebounded with e = −v<sub>after</sub>/v<sub>before</sub> = {restitution:.2f} (its contact: "
                     "solref 5 ms with damping ratio 0.2, partly elastic, like a rubber ball).</li>")
    return "<ul>" + "".join(items) + "</ul>" if items else ""


def _versions() -> str:
    names = ["poise", "mujoco", "numpy", "daqp", "pydantic", "matplotlib"]
    items = []
    for name in names:
        try:
            items.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:
            items.append(f"{name} (not installed)")
    return ", ".join(items) + f"; Python {sys.version.split()[0]}"


def _limits_table(reproduction) -> str:  # type: ignore[no-untyped-def]
    """Each disturbance against the ankle strategy's capture-point bound in its direction.

    The bound m·ω·d and the push point's height h come from
    :class:`~poise.experiments.capacity.SupportGeometry`; a disturbance of
    impulse J at h turns the robot about its ankles as J·h/z would at the CoM's height z.
    """
    rows, seen = [], set()
    for figure in FIGURES:
        outcome = next((o for (f, _), o in reproduction.outcomes.items() if f == figure.key), None)
        if outcome is None or figure.scenario in seen:
            continue
        seen.add(figure.scenario)
        sc = outcome.result.scenario
        if sc.push is not None:
            impulse, body = sc.push.impulse_ns, sc.push.body
            what = f"push {sc.push.peak_n:g} N, {sc.push.shape}, {sc.push.duration_s:g} s at {sc.push.body}"
        else:
            impulse, body = sc.ball.mass_kg * sc.ball.speed_m_s, sc.ball.body
            what = f"ball {sc.ball.mass_kg:g} kg at {sc.ball.speed_m_s:g} m/s at {sc.ball.body}"
        geometry = support_geometry(sc.robot, body)
        height = geometry.push_height_m
        bound = geometry.ankle_bound_ns(sc.disturbance_direction_deg)
        at_com = impulse * height / geometry.com_height_m
        rows.append(f"<tr><td>{html.escape(what)}</td><td class=num>{impulse:.1f}</td><td class=num>{height:.2f}</td>"
                    f"<td class=num>{at_com:.1f}</td><td class=num>{bound:.1f}</td>"
                    f"<td class=num>{100 * at_com / bound:.0f} %</td></tr>")
    return ("<table><tr><th>disturbance</th><th>impulse (N·s)</th><th>height (m)</th>"
            "<th>impulse at CoM height with the same angular impulse (N·s)</th>"
            "<th>ankle bound m·ω·d (N·s)</th><th>share of the bound</th></tr>" + "".join(rows) + "</table>")


def _cost_section(cost: dict, period_s: float) -> str:
    """Each capacity controller's cost per tick (``results.json``'s ``cost_per_tick``), and which of them are
    offline baselines here: those whose mean cost exceeds the control period ``period_s``."""
    controllers = cost["controllers"]
    rows = "".join(f"<tr><td>{html.escape(name)}</td><td class=num>{c['mean_us'] / 1000:.3g}</td>"
                   f"<td class=num>{c['median_us'] / 1000:.3g}</td><td class=num>{c['max_us'] / 1000:.3g}</td>"
                   f"<td class=num>{c['real_time_factor']:.2g}×</td></tr>" for name, c in controllers.items())
    slow = [name for name, c in controllers.items() if c["mean_us"] > period_s * 1e6]
    offline = (f"<p>{html.escape(', '.join(slow))}: more than the {period_s * 1000:g} ms control period per tick, "
               "so the simulator waits for it: an <b>offline baseline</b> at this rate, not a controller this "
               "machine could run on the robot (README, “A whole-body baseline: predictive sampling”).</p>"
               if slow else "")
    return ("<h2>Beyond the paper: the cost per tick</h2>"
            f"<p>The controller's wall time per control period, in ms, measured on {html.escape(cost['run'])}.</p>"
            "<table><tr><th>controller</th><th>mean</th><th>median</th><th>longest</th><th>speed (× real time)</th>"
            f"</tr>{rows}</table>" + offline)


def _parameters() -> str:
    blocks = []
    for cls in (ZmpParams, AttitudeParams, EstimatorParams, IkParams, WrenchLimits, Limits):
        fields = ", ".join(f"{k} = {v!r}" for k, v in dataclasses.asdict(cls()).items())
        blocks.append(f"<li><code>{cls.__name__}</code>: {html.escape(fields)}</li>")
    return "<ul>" + "".join(blocks) + "</ul>"


def write_report(reproduction, document: dict[str, object], out_dir: Path, quick: bool,  # type: ignore[no-untyped-def]
                 files: list[Path]) -> Path:
    """Write ``out_dir/report.html`` atomically and return its path.

    ``document`` is the reproduction's ``results.json``
    (:func:`poise.experiments.reproduce.results_document`): the report says what it says.
    """
    out_dir = Path(out_dir)
    figures = out_dir / "figures"
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>poise: reproduction</title>"
             f"<style>{_STYLE}</style></head><body>"]
    parts.append("<h1>poise: Robust MPC for humanoid standing balance, reproduced on a simulated COMAN</h1>")
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    parts.append(f"<p>Generated {stamp} by <code>poise reproduce{' --quick' if quick else ''}</code> in "
                 f"{reproduction.wall_time_s:.0f} s on {html.escape(platform.node() or 'this machine')} "
                 f"({html.escape(platform.machine())}, {os.cpu_count()} cores, {html.escape(platform.platform())}). "
                 f"Software: {html.escape(_versions())}.</p>")
    if quick:
        parts.append("<p class=note>A <b>quick</b> run: the paper's figures only, 3.5 s of simulation each.</p>")

    parts.append("<h2>What the runs show</h2><ul>" + "".join(
        f"<li>{html.escape(line)}</li>" for line in summary_lines(document)) + "</ul>")
    parts.append("<h2>The paper's numbers beside ours</h2><table><tr><th>quantity</th><th>paper</th>"
                 "<th>series-elastic</th><th>verdict</th><th>stiff</th><th>verdict</th><th>run</th></tr>")
    for row in document["comparison"]:
        unit = str(row["unit"])
        cells = "".join(f"<td class=num>{_outcome_cell(row[ours], row[fell], row['paper'], unit)}</td>"
                        f"<td class={row[verdict]}>{row[verdict]}</td>"
                        for ours, fell, verdict in (("ours", "fell", "verdict"), ("ours_stiff", "fell_stiff", "verdict_stiff")))
        parts.append(f"<tr><td>{html.escape(str(row['quantity']))}</td><td class=num>{_fmt(row['paper'], unit)}</td>"
                     f"{cells}<td>{row['run']['figure']} / {row['run']['controller']}</td></tr>")
    parts.append("</table><p>Verdicts: " + html.escape(document["tolerance"]) + "</p>")
    differs = [(row["quantity"], label, row[key]) for row in document["comparison"]
               for key, label in (("why", "series-elastic"), ("why_stiff", "stiff")) if row[key]]
    parts.append("<h2>Where and why poise differs from the paper, measured</h2><ul>" + "".join(
        f"<li><b>{html.escape(str(q))}</b> ({label}): {html.escape(str(w))}.</li>" for q, label, w in differs) + "</ul>")
    parts.append("<h2>How poise's simulation differs in method</h2>" + METHOD_NOTES + _placement_notes(reproduction))
    parts.append("<h2>The disturbances against the robot's physical limits</h2>"
                 "<p>With the feet flat, the ankle strategy recovers a CoM velocity jump of at most ω·d "
                 "(capture point at the polygon's edge, d from the CoM's projection). A push above the CoM "
                 "also turns the robot: the column in the middle gives the impulse at the CoM's height "
                 "that carries the same angular impulse about the ankles.</p>" + _limits_table(reproduction))

    parts.append("<h2>Figures</h2>")
    for figure in FIGURES:
        path = figures / f"{figure.key}.png"
        if not path.exists():
            continue
        parts.append(f"<h3>{html.escape(figure.title)}</h3>")
        rows = []
        for controller in figure.controllers:
            outcome = reproduction.outcomes.get((figure.key, controller))
            if outcome is None:
                continue
            m = outcome.metrics
            status = f"<span class=fell>fell at {outcome.result.fall_time_s:.2f} s</span>" if m["fell"] else "stayed up"
            rows.append(f"<tr><td>{controller}</td><td>{status}</td><td class=num>{_fmt(m['torso_pitch_max_deg'], '°')}</td>"
                        f"<td class=num>{_fmt(m['torso_roll_max_deg'], '°')}</td><td class=num>{_fmt(m['com_dev_max_m'], 'm')}</td>"
                        f"<td class=num>{_fmt(m['com_settling_time_s'], 's')}</td><td class=num>{_fmt(m['com_final_offset_m'], 'm')}</td>"
                        f"<td class=num>{_fmt(m['zmp_margin_min_m'], 'm')}</td><td class=num>{m['qp_infeasible_samples']}</td></tr>")
        parts.append("<table><tr><th>controller</th><th>outcome</th><th>torso pitch max</th><th>roll max</th>"
                     "<th>CoM deviation max</th><th>settling</th><th>final offset</th><th>ZMP margin min</th>"
                     "<th>infeasible QP samples</th></tr>" + "".join(rows) + "</table>")
        parts.append(_image(path))
        zmp = figures / f"{figure.key}-zmp.png"
        if zmp.exists():
            parts.append(_image(zmp))
    strips = [figures / f"fig5-{c}.png" for c in ("integrated", "open-loop")]
    if any(p.exists() for p in strips):
        parts.append("<h2>Fig. 5: snapshots</h2>")
        for path, label in zip(strips, ("with the integrated stabilizer", "without a stabilizer (open loop)")):
            if path.exists():
                parts.append(f"<h3>{label}</h3>{_image(path)}")
    unavailable = figures / "rendering-unavailable.txt"
    if unavailable.exists():
        parts.append(f"<p class=note>Snapshots not rendered: {html.escape(unavailable.read_text())}</p>")
    videos = [p for p in files if p.suffix == ".mp4"]
    if videos:
        parts.append("<p>Videos beside this report: " + ", ".join(
            f"<a href='{html.escape(str(p.relative_to(out_dir)))}'>{html.escape(p.name)}</a>" for p in videos) + "</p>")

    capacity = figures / "capacity.png"
    if reproduction.capacity is not None and capacity.exists():
        data = reproduction.capacity
        rows = "".join(
            f"<tr><td>{html.escape(name)}</td>" + "".join(f"<td class=num>{v:.1f}</td>" for v in values) + "</tr>"
            for name, values in data["controllers"].items())
        bounds = "".join(f"<td class=num>{v:.1f}</td>" for v in data["ankle_bound_at_push_height_ns"])
        heads = "".join(f"<th>{d:g}°</th>" for d in data["directions_deg"])
        extra = "; <code>poise reproduce --baselines</code> adds dcm and the predictive-sampling planner"
        parts.append("<h2>Beyond the paper: push-recovery capacity</h2>"
                     f"<p>The largest half-sine push of {data['push']['duration_s']:g} s at the neck each controller "
                     f"survives, to {data['tolerance_ns']:g} N·s in {len(data['directions_deg'])} directions "
                     "(0° forward, 90° to the left), in N·s. <code>poise capacity</code> draws finer maps"
                     f"{'' if 'predictive-sampling' in data['controllers'] else extra}.</p>"
                     f"<table><tr><th>controller</th>{heads}</tr>{rows}"
                     f"<tr><td><i>ankle bound at the push's height</i></td>{bounds}</tr></table>" + _image(capacity))
    if reproduction.held:
        heads = "".join(f"<th>{html.escape(body)} (N)</th>" for body in reproduction.held)
        names = list(next(iter(reproduction.held.values()))["controllers"])
        rows = "".join(f"<tr><td>{html.escape(name)}</td>" + "".join(
            f"<td class=num>{data['controllers'][name][0]:.0f}</td>" for data in reproduction.held.values()) + "</tr>"
            for name in names)
        bound_rows = "".join(f"<tr><td><i>{label}</i></td>" + "".join(
            f"<td class=num>{data[key][0]:.0f}</td>" for data in reproduction.held.values()) + "</tr>"
            for key, label in (("held_force_bound_n", "held with the CoM over the ankles"),
                               ("held_force_bound_far_edge_n", "held with the CoM at the heel"),
                               ("held_force_onset_bound_n", "held from a standing start (the ramp; the ZMP at the "
                                                            "toes one control period after the onset)")))
        first = next(iter(reproduction.held.values()))
        parts.append("<h2>Beyond the paper: sustained pushes</h2>"
                     f"<p>The largest constant force held {first['push']['duration_s']:g} s forward "
                     f"({first['push']['ramp_s'] * 1000:g} ms ramps), to {first['tolerance_n']:g} N, beside "
                     "what the feet allow a still CoM (m·g·d/h). <code>poise capacity --profile constant</code> "
                     f"maps every direction.</p><table><tr><th>controller</th>{heads}</tr>{rows}{bound_rows}</table>")
    info = next(iter(reproduction.outcomes.values())).result.info
    if "cost_per_tick" in document:
        parts.append(_cost_section(document["cost_per_tick"], info.ts))
    parts.append("<p>Robustness studies run as sweeps: <code>poise sweep robustness --out DIR --figures</code> "
                 "(model mismatch, the SVD extension on and off) and <code>poise sweep sensing</code> "
                 "(sensor noise and delay).</p>")

    parts.append("<h2>Model and controller parameters</h2>")
    parts.append(f"<p>COMAN: {info.mass_kg:.2f} kg, CoM {info.com_height_m:.3f} m above the soles, three-mass "
                 f"model U_B = {info.upper_body_mass_kg:.2f} kg, L_B = {info.leg_mass_kg:.2f} kg; support polygon "
                 f"x ∈ [{info.support_polygon_m[:, 0].min():.3f}, {info.support_polygon_m[:, 0].max():.3f}] m, "
                 f"y ∈ [{info.support_polygon_m[:, 1].min():.4f}, {info.support_polygon_m[:, 1].max():.4f}] m; "
                 f"control every {info.ts * 1000:g} ms, physics every 1 ms.</p>" + _parameters())
    parts.append("<p>Machine-readable results: <code>results.json</code>; figures: <code>figures/</code>.</p>")
    parts.append("</body></html>")
    path = out_dir / "report.html"
    with atomic_output(path) as tmp:
        tmp.write_text("\n".join(parts))
    return path
