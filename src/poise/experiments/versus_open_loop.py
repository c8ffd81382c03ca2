"""Every controller beside the open loop on the same push and condition: survivals, harms, rescues.

A stabilizer is worth its keep where it keeps up a robot that would fall
without it, and must never fell one that would have stood. Over a sweep's
rows, a *case* pairs one controller run with the open loop's run on the same
push and condition: every scenario column equal but those of
:data:`NOT_SHARED` (the controller, and the EPSAC controllers' robust
strength, which the open loop does not have). In a case the controller

- *harms* when it fell and the open loop stood;
- *rescues* when it stood and the open loop fell.

:func:`pair_with_open_loop` forms the cases (the no-harm study,
:mod:`poise.experiments.no_harm`, counts its harms from them too);
:func:`tally` counts them. :func:`versus_open_loop_report` writes, for a
study whose conditions vary (model mismatch, sensing), ``versus_open_loop.json``
(every case, and the counts per controller, push and factor level, with the
physical bound of each push), ``versus_open_loop.md`` (the tables) and
``versus_open_loop.png`` (a cell per controller and condition, a panel per
push: rescue, stood, fell, harm).
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from poise.errors import ConfigError
from poise.experiments.capacity import peak_for_impulse, support_geometry
from poise.experiments.columns import PARAMETER_COLUMNS
from poise.experiments.plots import _pyplot, save_figure
from poise.io import write_study

OPEN_LOOP = "open-loop"
#: Columns in which a controller's run may differ from the open loop's in one case.
NOT_SHARED = ("controller", "robust_strength")
#: The push's columns: a case's push is read from them, its condition from the other shared columns.
PUSH_COLUMNS = ("push_body", "push_shape", "push_duration_s", "push_direction_deg", "push_peak_n")


class OpenLoopComparisonError(ConfigError):
    """The rows cannot be set against the open loop (one line)."""


def read_rows(db_path: str | Path) -> list[dict[str, object]]:
    """The finished rows of a sweep's ``runs`` table."""
    connection = sqlite3.connect(Path(db_path))
    connection.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in connection.execute("SELECT * FROM runs WHERE status = 'ok'")]
    except sqlite3.OperationalError:
        raise OpenLoopComparisonError(f"{db_path}: no table 'runs'") from None
    finally:
        connection.close()


def shared_columns(rows: Sequence[Mapping[str, object]]) -> list[str]:
    """The scenario columns of ``rows`` a case's two runs agree on (every parameter but :data:`NOT_SHARED`)."""
    present = {column for row in rows for column in row}
    return [c for c in PARAMETER_COLUMNS.values() if c in present and c not in NOT_SHARED]


@dataclass(frozen=True)
class Case:
    """A controller's run and the open loop's outcome on the same push and condition."""

    row: Mapping[str, object]
    open_loop: Mapping[str, object]

    @property
    def fell(self) -> bool:
        return bool(self.row["fell"])

    @property
    def open_loop_fell(self) -> bool:
        return bool(self.open_loop["fell"])

    @property
    def harm(self) -> bool:
        """The controller fell where the open loop stood."""
        return self.fell and not self.open_loop_fell

    @property
    def rescue(self) -> bool:
        """The controller stood where the open loop fell."""
        return self.open_loop_fell and not self.fell


def pair_with_open_loop(rows: Sequence[Mapping[str, object]]) -> tuple[list[Case], int]:
    """Each controller row with the open loop's row on the same push and condition.

    Returns:
        The cases, in the order of ``rows``, and the number of controller rows
        that have no open-loop row to be set against (left out of the cases).

    Raises:
        OpenLoopComparisonError: no open-loop row at all.
    """
    columns = shared_columns(rows)
    key = lambda row: tuple(row.get(c) for c in columns)  # noqa: E731
    reference = {key(r): r for r in rows if r["controller"] == OPEN_LOOP}
    if not reference:
        raise OpenLoopComparisonError("the rows have no open-loop runs to compare with")
    cases, unmatched = [], 0
    for row in rows:
        if row["controller"] == OPEN_LOOP:
            continue
        if key(row) in reference:
            cases.append(Case(row, reference[key(row)]))
        else:
            unmatched += 1
    return cases, unmatched


def tally(cases: Iterable[Case]) -> dict[str, int]:
    """``cases``, ``survived`` (by the controller), ``open_loop_survived``, ``harms``, ``rescues``."""
    counts = {"cases": 0, "survived": 0, "open_loop_survived": 0, "harms": 0, "rescues": 0}
    for case in cases:
        counts["cases"] += 1
        counts["survived"] += not case.fell
        counts["open_loop_survived"] += not case.open_loop_fell
        counts["harms"] += case.harm
        counts["rescues"] += case.rescue
    return counts


def series_label(row: Mapping[str, object]) -> str:
    """``integrated, robust 1`` (a robust strength set) or ``integrated``."""
    strength = row.get("robust_strength")
    return str(row["controller"]) if strength is None else f"{row['controller']}, robust {float(strength):g}"


@dataclass(frozen=True)
class Push:
    """One push of a study, as its rows hold it."""

    body: str
    shape: str
    duration_s: float
    direction_deg: float
    peak_n: float

    @classmethod
    def of(cls, row: Mapping[str, object]) -> Push:
        return cls(str(row["push_body"]), str(row["push_shape"]), float(row["push_duration_s"]),
                   float(row["push_direction_deg"]), float(row["push_peak_n"]))

    @property
    def impulse_ns(self) -> float:
        """∫F dt: 2·F·T/π for a half sine, F·T held."""
        return self.peak_n * self.duration_s * (2.0 / math.pi if self.shape == "half-sine" else 1.0)

    @property
    def label(self) -> str:
        """``neck 0°, half-sine 0.1 s, 180 N``."""
        return f"{self.body} {self.direction_deg:g}°, {self.shape} {self.duration_s:g} s, {self.peak_n:g} N"


def push_bounds_n(robot: str, pushes: Iterable[tuple[str, str, float, float]]) -> dict[tuple[str, str, float, float],
                                                                                       float]:
    """What physics allows each push (body, shape, duration, direction), as a peak force (N).

    The capture-point bound for a half sine of that duration at the body's
    height (:meth:`~poise.experiments.capacity.SupportGeometry.impulse_bounds_ns`,
    as a peak), or the force held with the CoM over the ankles for a constant push.
    """
    geometries: dict[str, object] = {}
    bounds: dict[tuple[str, str, float, float], float] = {}
    for body, shape, duration, direction in sorted(set(pushes)):
        if body not in geometries:
            geometries[body] = support_geometry(robot, body)
        geometry = geometries[body]
        if shape == "constant":
            bounds[(body, shape, duration, direction)] = geometry.held_force_bounds_n(direction)[0]  # type: ignore[attr-defined]
        else:
            impulse = geometry.impulse_bounds_ns(direction, duration)[2]  # type: ignore[attr-defined]
            bounds[(body, shape, duration, direction)] = peak_for_impulse(impulse, duration)
    return bounds


def _level(value: object) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def analyse(rows: Sequence[Mapping[str, object]]) -> dict[str, object]:
    """Every case of a study's rows, and its counts per controller, push and factor level."""
    rows = [r for r in rows if r.get("push_peak_n") is not None]
    if not rows:
        raise OpenLoopComparisonError("no push runs in the rows")
    cases, unmatched = pair_with_open_loop(rows)
    condition_columns = [c for c in shared_columns(rows) if c not in PUSH_COLUMNS]
    factors = [c for c in condition_columns if len({r.get(c) for r in rows}) > 1]
    series = sorted({series_label(c.row) for c in cases})
    pushes = sorted({Push.of(r) for r in rows}, key=lambda p: (p.body, p.direction_deg, p.peak_n))
    by_push: dict[tuple[str, str], list[Case]] = defaultdict(list)
    by_level: dict[tuple[str, str, str], list[Case]] = defaultdict(list)
    for case in cases:
        name = series_label(case.row)
        by_push[(name, Push.of(case.row).label)].append(case)
        by_push[(name, "all")].append(case)
        for factor in factors:
            by_level[(name, factor, _level(case.row.get(factor)))].append(case)
    open_loop = defaultdict(lambda: {"runs": 0, "survived": 0})
    for row in rows:
        if row["controller"] == OPEN_LOOP:
            open_loop[Push.of(row).label]["runs"] += 1
            open_loop[Push.of(row).label]["survived"] += not row["fell"]
    levels = {f: sorted({r.get(f) for r in rows}, key=lambda v: (v is None, v)) for f in factors}
    together = {}  # a factor switched with an earlier one (the same split of the runs) → that one
    for i, factor in enumerate(factors):
        for earlier in factors[:i]:
            pairs = {(r.get(earlier), r.get(factor)) for r in rows}
            if earlier not in together and len(pairs) == len(levels[earlier]) == len(levels[factor]):
                together[factor] = earlier
                break
    return {
        "series": series,
        "factors": factors,
        "together": together,
        "levels": {f: [_level(v) for v in values] for f, values in levels.items()},
        "pushes": [{"label": p.label, "body": p.body, "shape": p.shape, "duration_s": p.duration_s,
                    "direction_deg": p.direction_deg, "peak_n": p.peak_n, "impulse_ns": p.impulse_ns} for p in pushes],
        "open_loop": {p.label: dict(open_loop[p.label]) for p in pushes},
        "summary": {s: {label: tally(by_push[(s, label)]) for label in [p.label for p in pushes] + ["all"]}
                    for s in series},
        "by_factor": {s: {f: {_level(v): tally(by_level[(s, f, _level(v))]) for v in levels[f]} for f in factors}
                      for s in series},
        "cases": sorted(({"series": series_label(c.row), "push": Push.of(c.row).label,
                          "condition": {f: c.row.get(f) for f in factors}, "fell": c.fell,
                          "open_loop_fell": c.open_loop_fell} for c in cases), key=_case_order),
        "unmatched": unmatched,
    }


def _case_order(case: Mapping[str, object]) -> str:
    """A case's place in the report: by series, push and condition, not by the order the runs were stored in
    (a re-run of some rows would otherwise reorder the whole list)."""
    return json.dumps([case["series"], case["push"], case["condition"]], sort_keys=True)


def _factor_name(column: str) -> str:
    return column.removeprefix("mismatch_").removeprefix("sensors_")


def _condition_label(condition: Mapping[str, object]) -> str:
    return ", ".join(f"{_factor_name(f)} {_level(v)}" for f, v in condition.items()) or "nominal"


def markdown(analysis: Mapping[str, object], robot: str) -> str:
    """The survival table against the open loop, the harms, and the counts per factor level."""
    cases = analysis["cases"]
    lines = [f"# Against the open loop: {len(cases)} cases on {robot}", "",
             "A case: a controller's run and the open loop's on the same push and condition. "
             "Harm: the controller fell where the open loop stood; rescue: it stood where the open loop fell.", "",
             "The physical bound is the capture-point bound of the controllers' model (nominal mass and CoM height) "
             "for the push's duration at its height (poise.physics); it grows with the simulated mass.", "",
             "| push | impulse (N·s) | physical bound (N·s) | open loop stood |", "|---|---|---|---|"]
    for push in analysis["pushes"]:
        ol = analysis["open_loop"][push["label"]]
        bound = push.get("bound_n", math.nan)
        if push["shape"] == "constant":  # a held force: its bound is a force
            bound_text = f"{bound:.1f} N held ({push['peak_n'] / bound:.0%})"
        else:
            bound_text = f"{push['bound_ns']:.2f} ({push['impulse_ns'] / push['bound_ns']:.0%})" \
                if "bound_ns" in push else "?"
        lines.append(f"| {push['label']} | {push['impulse_ns']:.2f} | {bound_text} | {ol['survived']} / {ol['runs']} |")
    lines += ["", "| controller | push | stood | open loop stood | rescues | harms |", "|---|---|---|---|---|---|"]
    for series in analysis["series"]:
        for label, t in analysis["summary"][series].items():
            lines.append(f"| {series} | {label} | {t['survived']} / {t['cases']} | {t['open_loop_survived']} / "
                         f"{t['cases']} | {t['rescues']} | {t['harms']} |")
    for factor in analysis["factors"]:
        if factor in analysis["together"]:
            lines += ["", f"{_factor_name(factor).replace('_', ' ')} was switched with "
                          f"{_factor_name(analysis['together'][factor]).replace('_', ' ')}: the same table."]
            continue
        levels = analysis["levels"][factor]
        lines += ["", f"## By {_factor_name(factor).replace('_', ' ')} (stood / cases, rescues, harms)", "",
                  "| controller | " + " | ".join(levels) + " |", "|---|" + "---|" * len(levels)]
        for series in analysis["series"]:
            cells = [analysis["by_factor"][series][factor][level] for level in levels]
            lines.append(f"| {series} | " + " | ".join(f"{t['survived']}/{t['cases']}, +{t['rescues']} −{t['harms']}"
                                                       for t in cells) + " |")
    harms = [c for c in cases if c["fell"] and not c["open_loop_fell"]]
    lines += [""]
    if harms:
        lines += ["## Where a controller fell and the open loop stood", "", "| controller | push | condition |",
                  "|---|---|---|"]
        lines += [f"| {c['series']} | {c['push']} | {_condition_label(c['condition'])} |" for c in harms]
    else:
        lines += ["No case where a controller fell and the open loop stood."]
    if analysis["unmatched"]:
        lines += ["", f"{analysis['unmatched']} controller runs had no open-loop run on the same push and condition."]
    return "\n".join(lines) + "\n"


#: Cell colours of the figure: open loop stood / fell, and the four outcomes of a case.
_COLOURS = {"stood": "#b7e1a1", "fell": "#d9d9d9", "rescue": "#1a9641", "harm": "#d7191c"}


def figure(analysis: Mapping[str, object], path: Path) -> None:
    """A panel per push: a row per controller (the open loop first), a cell per condition."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    plt = _pyplot()
    kinds = list(_COLOURS)
    factors = analysis["factors"]
    condition = lambda case: tuple(_level(case["condition"][f]) for f in factors)  # noqa: E731
    rows = [OPEN_LOOP, *analysis["series"]]
    pushes = [p["label"] for p in analysis["pushes"]]
    widest = max(len({condition(c) for c in analysis["cases"] if c["push"] == push}) for push in pushes)
    ncols = min(3, len(pushes))
    nrows = math.ceil(len(pushes) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(2.2 + ncols * (0.25 * widest + 0.6), nrows * (0.28 * len(rows) + 1.9)),
                             squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= len(pushes):
            ax.set_axis_off()
            continue
        push = pushes[k]
        cases = [c for c in analysis["cases"] if c["push"] == push]
        conditions = sorted({condition(c) for c in cases})  # those this push met
        column = {c: i for i, c in enumerate(conditions)}
        grid = [[math.nan] * len(conditions) for _ in rows]
        for case in cases:
            j = column[condition(case)]
            i = rows.index(case["series"])
            kind = "harm" if case["fell"] and not case["open_loop_fell"] else \
                "rescue" if case["open_loop_fell"] and not case["fell"] else "fell" if case["fell"] else "stood"
            grid[i][j] = kinds.index(kind)
            grid[0][j] = kinds.index("fell" if case["open_loop_fell"] else "stood")
        ax.imshow(grid, cmap=ListedColormap(list(_COLOURS.values())), vmin=-0.5, vmax=len(kinds) - 0.5,
                  aspect="auto", interpolation="nearest")
        ax.set_yticks(range(len(rows)), rows if k % ncols == 0 else [], fontsize=7)
        ax.set_xticks(range(len(conditions)), ["/".join(c) for c in conditions], rotation=90, fontsize=6)
        ax.set_title(push, fontsize=8)
        if k // ncols == nrows - 1 or k + ncols >= len(pushes):
            ax.set_xlabel(" / ".join(_factor_name(f) for f in factors) or "condition", fontsize=7)
    fig.legend(handles=[Patch(color=c, label=k) for k, c in _COLOURS.items()], loc="upper right", fontsize=7, ncol=4)
    fig.suptitle("Against the open loop on the same push and condition:\nrescue = stood where it fell, "
                 "harm = fell where it stood", fontsize=8, x=0.01, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    save_figure(fig, path)


def single_robot(rows: Sequence[Mapping[str, object]], error: type[Exception] = OpenLoopComparisonError) -> str:
    """The one robot of a study's rows; ``error`` if they hold none or several."""
    robots = {str(r["robot"]) for r in rows}
    if len(robots) != 1:
        raise error(f"the rows hold {len(robots)} robots; a study against the open loop is of one")
    return robots.pop()


def versus_open_loop_report(db_path: str | Path, out_dir: str | Path) -> list[Path]:
    """Write ``versus_open_loop.png``, ``.md`` and ``.json`` (last: complete) from a sweep's rows."""
    rows = read_rows(db_path)
    analysis = analyse(rows)
    robot = single_robot(rows)
    pushes = analysis["pushes"]
    bounds = push_bounds_n(robot, [(p["body"], p["shape"], p["duration_s"], p["direction_deg"]) for p in pushes])
    for p in pushes:
        p["bound_n"] = bounds[(p["body"], p["shape"], p["duration_s"], p["direction_deg"])]
        if p["shape"] == "half-sine":
            p["bound_ns"] = Push(p["body"], p["shape"], p["duration_s"], p["direction_deg"], p["bound_n"]).impulse_ns
    return write_study(out_dir, "versus_open_loop", lambda png: figure(analysis, png), markdown(analysis, robot),
                       {"robot": robot, **analysis})
