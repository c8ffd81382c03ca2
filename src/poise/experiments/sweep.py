"""`poise sweep`: many runs of a parameter grid on Dask, one SQLite row per run.

A sweep file is a YAML mapping of

- fixed scenario fields, laid under every run: ``robot``, ``duration_s``
  (or ``duration``), ``push``, ``ball``, ``mismatch``, ``sensors``, ``seed``,
  … (any field of :class:`poise.config.Scenario`); ``controller`` or
  ``controllers`` (a list: one more grid axis, the outermost). ``robot`` (a
  field or a grid axis) is a built-in robot's name or a robot spec file's
  path, relative to the working directory; the runs carry the file's absolute
  path, and each Dask worker loads the file from it;
- ``grid``: parameter → list of values; the sweep runs their product. A
  parameter is a dotted path into the scenario (``push.peak_n``,
  ``push.direction_deg``, ``push.body``, ``ball.mass_kg``,
  ``mismatch.mass_scale``, ``sensors.delay_s``, ``seed``, ``controller``, …)
  or a short alias: ``peak`` (``push.peak_n``), ``direction`` (the push's
  ``direction_deg``, the ball's if there is only a ball), ``duration``
  (``duration_s``, the simulated time, as ``poise run --duration``),
  ``controller``, ``seed``;
- ``grids`` (instead of ``grid``): a list of such mappings; the sweep runs
  the union of their products (each with the fixed fields, the controllers
  and the random draws), a run that two grids share once. A study whose axes
  do not form one product (pushes at the neck and at the pelvis, each with
  its own magnitudes) is a list of grids;
- ``random`` (optional, Monte Carlo): ``draws: N``, ``seed: S`` and
  ``parameters``: parameter → ``{lo: A, hi: B}`` (uniform in [A, B]; whole
  numbers in [A, B] for an integer field such as ``seed``) or a list (one of
  its entries, each equally likely). The N draws are made once and combined
  with every grid point (``grid size × N`` runs), so the controllers meet the
  same draws. Each parameter draws from its own stream, seeded by ``S`` and
  its name: adding a parameter leaves the others' draws unchanged.
- ``name``, ``description``: recorded with the results.

Every run is validated as a :class:`~poise.config.Scenario` (and its push and
ball bodies looked up on the robot) before anything runs; the first bad one
ends the sweep with one line naming it and the field. A sweep holds at most
:data:`MAX_RUNS` runs, counted before the plan is expanded.

Runs go to a Dask cluster (:mod:`poise.experiments.cluster`: a
:class:`distributed.LocalCluster` of one single-threaded worker process per
core, or an existing scheduler, checked in seconds). Each
task returns a plain dict; the client, and only the client, inserts it into
the table ``runs`` of ``DIR/results.sqlite`` and commits it, so a finished
run is on disk as soon as it is reported. ``run_id`` (a hash of the resolved
scenario, name and description left out) is the primary key: ``--resume``
skips the run_ids already there, and no run can be recorded twice. A run
whose simulation raised is recorded with ``status = 'error'`` and the error
text; a task Dask could not complete (its workers kept dying) is not
recorded, so a later ``--resume`` runs it again. Sweeps sharing one
database (two ``--resume`` at once) claim runs before running them
(:mod:`poise.experiments.claims`, tables ``claims`` and ``claimers``), so no
run is run twice.

The columns: ``run_id``, ``run_index`` (position in the plan), ``status``,
``error``; every scenario field flattened (``robot``, ``controller``,
``duration_s``, ``push_peak_n``, ``push_body``, ``mismatch_mass_scale``,
``sensors_delay_s``, ``seed``, …; NULL for an absent section); every metric
of :func:`poise.experiments.run.metrics_record` (``fell`` as 0/1,
``torso_pitch_max_deg``, ``com_settling_time_s``, …; NULL for NaN and
infinities); ``poise_version``, ``wall_time_s`` (the run on its worker),
``worker``, ``finished_at`` (UTC) and ``scenario_json`` (the resolved
scenario: write it as YAML and ``poise run`` it to reproduce the row;
:func:`scenario_from_row` rebuilds it from the flat columns alone). A second
table, ``sweep``, keeps the sweep's name, plan and provenance (key, value).
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import itertools
import json
import math
import os
import signal
import sqlite3
import sys
import threading
import time
import types
import typing
import zlib
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from poise.config import (
    MAX_SEED,
    ConfigError,
    Real,
    Scenario,
    Whole,
    build_scenario,
    load_yaml,
    one_line_error,
    section_model,
)
from poise.errors import clip, quote
from poise.experiments.claims import RunClaims

#: The results database inside ``--out``.
DB_NAME = "results.sqlite"
#: Shipped sweep files (``poise sweep robustness`` finds ``robustness.yaml`` here).
SWEEPS = resources.files("poise.experiments") / "scenarios" / "sweeps"
#: Short grid names of DESIGN.md and what they stand for (``direction`` is resolved per sweep).
ALIASES = {"peak": "push.peak_n", "duration": "duration_s", "controller": "controller", "seed": "seed"}
#: Scenario fields that do not change a run: left out of run_id and of the columns.
_COSMETIC = ("name", "description")
#: Most tasks in flight at once, per worker thread (at least 64): bounds client and scheduler memory.
_IN_FLIGHT_PER_THREAD = 8
#: Most runs in one sweep (grid × draws), checked before the plan is expanded: 10⁶ runs of 5 s are
#: about 1,400 CPU days, and validating them alone takes minutes.
MAX_RUNS = 1_000_000


class SweepError(ConfigError):
    """A sweep that cannot start, phrased as one line (exit status 2 on the command line)."""


# --------------------------------------------------------------------------- the sweep file


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class UniformDraw(_Strict):
    """A parameter drawn uniform in [lo, hi]."""

    lo: Real
    hi: Real

    @model_validator(mode="after")
    def _ordered(self) -> UniformDraw:
        if not self.lo <= self.hi:
            raise ValueError(f"lo ({self.lo:g}) must not exceed hi ({self.hi:g})")
        if not math.isfinite(self.hi - self.lo):
            raise ValueError(f"hi − lo must be a finite number (got lo = {self.lo:g}, hi = {self.hi:g})")
        return self


class RandomSection(_Strict):
    """Monte Carlo draws: ``draws`` samples of ``parameters``, from ``seed``."""

    draws: Whole = Field(ge=1, le=MAX_RUNS, description="number of draws, combined with every grid point")
    seed: Whole = Field(default=0, ge=0, le=MAX_SEED, description="seed of the draws")
    parameters: dict[str, Any] = Field(min_length=1, description="parameter → {lo, hi} or a list of choices")


class SweepFile(BaseModel):
    """The sweep's own keys; every other key is a fixed scenario field."""

    model_config = ConfigDict(extra="allow", frozen=True)

    name: str = "sweep"
    description: str = ""
    controllers: list[str] | None = Field(default=None, min_length=1)
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    random: RandomSection | None = None


def _parameter_paths() -> dict[str, str]:
    """Every scenario parameter path (``push.peak_n``) → its column name (``push_peak_n``)."""
    paths: dict[str, str] = {}
    for name, info in Scenario.model_fields.items():
        if name in _COSMETIC:
            continue
        section = section_model(info.annotation)
        if section is None:
            paths[name] = name
        else:
            for sub in section.model_fields:
                paths[f"{name}.{sub}"] = f"{name}_{sub}"
    assert len(set(paths.values())) == len(paths), "scenario columns must be unique"
    return paths


#: Parameter path → column, for every scenario field (sections flattened).
PARAMETER_COLUMNS = _parameter_paths()
_SECTIONS = {name: section_model(info.annotation) for name, info in Scenario.model_fields.items()
             if section_model(info.annotation) is not None}


def _canonical_key(key: str, where: str, has_push: bool, has_ball: bool, source: str) -> str:
    """A grid or random key as a scenario path; a one-line error for an unknown one."""
    if key == "direction":
        if has_ball and not has_push:
            return "ball.direction_deg"
        return "push.direction_deg"
    key = ALIASES.get(key, key)
    if key in PARAMETER_COLUMNS or key in _SECTIONS:
        return key
    head, _, tail = key.partition(".")
    if head in _SECTIONS and tail:
        fields = ", ".join(_SECTIONS[head].model_fields)
        raise SweepError(f"{source}: {where}.{clip(key)}: unknown field of {head}; one of: {fields}")
    raise SweepError(
        f"{source}: {where}.{clip(key)}: unknown parameter; use a scenario field ({', '.join(p for p in PARAMETER_COLUMNS if '.' not in p)}),"
        f" a section field such as push.peak_n, ball.mass_kg, mismatch.mass_scale, sensors.delay_s"
        f" (sections: {', '.join(_SECTIONS)}), or an alias ({', '.join([*ALIASES, 'direction'])})"
    )


def _set_path(fields: dict, path: str, value: object) -> None:
    """Set ``push.peak_n`` in a nested dict of scenario fields (creating the section)."""
    head, _, tail = path.partition(".")
    if not tail:
        fields[head] = value
        return
    section = fields.get(head)
    section = dict(section) if isinstance(section, Mapping) else {}
    section[tail] = value
    fields[head] = section


def _plain_types(annotation: object) -> set[object]:
    """The types a field's annotation allows, without ``Annotated`` (``Real | None`` → {float, NoneType})."""
    union = typing.get_origin(annotation) in (typing.Union, types.UnionType)
    return {typing.get_args(a)[0] if typing.get_origin(a) is typing.Annotated else a
            for a in (typing.get_args(annotation) if union else (annotation,))}


def _field_types(path: str) -> set[object]:
    """The types the scenario field at ``path`` (``push.peak_n``) allows."""
    head, _, tail = path.partition(".")
    info = _SECTIONS[head].model_fields[tail] if tail else Scenario.model_fields[head]
    return _plain_types(info.annotation)


def _integer_field(path: str) -> bool:
    """Whether a scenario path holds an integer (drawn as whole numbers)."""
    return int in _field_types(path)


# --------------------------------------------------------------------------- the plan


@dataclass(frozen=True)
class PlannedRun:
    """One run of a sweep: its place in the plan, its id, what varies and the scenario."""

    index: int
    run_id: str
    parameters: dict[str, object]
    scenario: Scenario


@dataclass(frozen=True)
class SweepPlan:
    """Every run of a sweep file, validated, in plan order, without duplicates."""

    name: str
    description: str
    source: str
    axes: dict[str, int]
    runs: list[PlannedRun]
    duplicates: int = 0

    @property
    def plan_hash(self) -> str:
        """A hash of the set of run_ids: the identity of the sweep in its database."""
        return hashlib.sha256("\n".join(sorted(r.run_id for r in self.runs)).encode()).hexdigest()[:16]

    def describe(self) -> str:
        """``108 runs: controller 4 × mismatch.mass_scale 3 × …``."""
        if self.axes and all(k.startswith("grid ") for k in self.axes):  # a list of grids: runs per grid
            axes = "; ".join(f"{k} ({n} runs)" for k, n in self.axes.items())
        else:
            axes = " × ".join(f"{k} {n}" for k, n in self.axes.items()) or "one scenario"
        merged = f" ({self.duplicates} identical merged)" if self.duplicates else ""
        return f"{len(self.runs)} runs{merged}: {axes}"


def run_id(scenario: Scenario) -> str:
    """A deterministic hash of the resolved scenario (name and description left out)."""
    text = json.dumps(scenario.model_dump(mode="json", exclude=set(_COSMETIC)), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _random_spec(spec: object, where: str) -> UniformDraw | list[Any]:
    """A random parameter's ``{lo, hi}`` (validated) or its list of choices."""
    if isinstance(spec, list):
        if not spec:
            raise SweepError(f"{where}: the list of choices is empty")
        return spec
    if isinstance(spec, Mapping):
        try:
            return UniformDraw.model_validate(spec)
        except ValidationError as error:
            raise SweepError(str(one_line_error(error, where)).replace(": (top level)", "")) from None
    raise SweepError(f"{where}: give {{lo: A, hi: B}} (uniform) or a list of values (got {quote(spec)})")


def _draw(rng_seed: int, path: str, spec: UniformDraw | list[Any], draws: int, where: str) -> list[object]:
    """``draws`` values of one random parameter, from its own stream."""
    import numpy as np

    rng = np.random.default_rng([rng_seed, zlib.crc32(path.encode())])
    if isinstance(spec, UniformDraw):
        if _integer_field(path):
            lo, hi = math.ceil(spec.lo), math.floor(spec.hi)
            if lo > hi:
                raise SweepError(f"{where}: no whole number in [{spec.lo:g}, {spec.hi:g}]")
            if lo < -MAX_SEED - 1 or hi > MAX_SEED:
                raise SweepError(f"{where}: whole numbers are drawn in [-2^63, 2^63 - 1] (got [{spec.lo:g}, {spec.hi:g}])")
            return [int(v) for v in rng.integers(lo, hi, size=draws, endpoint=True)]
        return [float(v) for v in rng.uniform(spec.lo, spec.hi, size=draws)]
    return [spec[int(i)] for i in rng.integers(0, len(spec), size=draws)]


def _check_bodies(runs: Iterable[PlannedRun], source: str) -> None:
    """Look up every push and ball body on its robot (once per robot and name)."""
    from poise.robot.registry import load_robot
    from poise.sim.disturbances import UnknownPushPoint, resolve_point

    models: dict[str, tuple[object, object]] = {}
    seen: set[tuple[str, str, str | None]] = set()
    for run in runs:
        sc = run.scenario
        for section in ("push", "ball"):
            disturbance = getattr(sc, section)
            if disturbance is None or (sc.robot, section, disturbance.body) in seen:
                continue
            seen.add((sc.robot, section, disturbance.body))
            if sc.robot not in models:
                spec = load_robot(sc.robot)
                models[sc.robot] = (spec.compile(), spec)
            model, spec = models[sc.robot]
            try:
                resolve_point(model, spec, disturbance.body, f"{section}.body")  # type: ignore[arg-type]
            except UnknownPushPoint as error:
                raise SweepError(f"{source}: {_label(run)}: {error}") from None


def _label(run: PlannedRun) -> str:
    """``run 3 (push.peak_n=120, controller='zmp')``."""
    return _describe_run(run.index, run.parameters)


def _describe_run(index: int, parameters: Mapping[str, object]) -> str:
    shown = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={quote(v)}" for k, v in parameters.items())
    return f"run {index}" + (f" ({shown})" if shown else "")


def plan_sweep(data: Mapping[str, object], source: str = "sweep") -> SweepPlan:
    """Expand a sweep mapping (a parsed sweep file) into validated runs.

    Raises:
        SweepError: the first problem, on one line naming the field (and the run).
    """
    if "grids" in data:
        return _plan_grids(data, source)
    try:
        sweep = SweepFile.model_validate(dict(data))
    except ValidationError as error:
        raise SweepError(str(one_line_error(error, source, SweepFile))) from None
    fixed: dict[str, object] = dict(sweep.model_extra or {})
    if "duration" in fixed:
        if "duration_s" in fixed:
            raise SweepError(f"{source}: duration: give duration or duration_s, not both")
        fixed["duration_s"] = fixed.pop("duration")
    if "controller" in fixed and sweep.controllers is not None:
        raise SweepError(f"{source}: controllers: give controller or controllers, not both")
    for key in fixed:
        if key not in Scenario.model_fields:
            raise SweepError(f"{source}: {clip(str(key))}: unknown field; sweep keys: name, description, controllers, grid, random;"
                             f" scenario fields: {', '.join(Scenario.model_fields)}")
    swept = [*sweep.grid, *(sweep.random.parameters if sweep.random else ())]
    has_push = fixed.get("push") is not None or any(k.partition(".")[0] in ("push", "peak") for k in swept)
    has_ball = fixed.get("ball") is not None or any(k.partition(".")[0] == "ball" for k in swept)
    grid_paths = [_canonical_key(k, "grid", has_push, has_ball, source) for k in sweep.grid]
    axes: list[tuple[str, list[object]]] = []
    if sweep.controllers is not None:
        if "controller" in grid_paths:
            raise SweepError(f"{source}: grid.controller: the controllers list is already an axis; give one of them")
        axes.append(("controller", list(sweep.controllers)))
    for key, path in zip(sweep.grid, grid_paths):
        values = sweep.grid[key]
        if not values:
            raise SweepError(f"{source}: grid.{key}: list at least one value")
        if any(p == path for p, _ in axes):
            raise SweepError(f"{source}: grid.{key}: {path} appears twice in the grid")
        axes.append((path, list(values)))
    planned = math.prod(len(values) for _, values in axes) * (sweep.random.draws if sweep.random else 1)
    if planned > MAX_RUNS:
        raise SweepError(f"{source}: grid: {' × '.join(str(len(v)) for _, v in axes) or '1'}"
                         f"{f' × {sweep.random.draws} random draws' if sweep.random else ''} = {planned:,} runs;"
                         f" a sweep holds at most {MAX_RUNS:,}")
    random_axes: list[tuple[str, list[object]]] = []
    if sweep.random is not None:
        for key, spec in sweep.random.parameters.items():
            path = _canonical_key(key, "random.parameters", has_push, has_ball, source)
            spec = _random_spec(spec, f"{source}: random.parameters.{key}")
            if any(p == path for p, _ in axes + random_axes):
                raise SweepError(f"{source}: random.parameters.{key}: {path} is also in the grid")
            values = _draw(sweep.random.seed, path, spec, sweep.random.draws, f"{source}: random.parameters.{key}")
            random_axes.append((path, values))
    paths = [p for p, _ in axes + random_axes]
    for section in (p for p in paths if p in _SECTIONS):
        inside = [p for p in paths if p.startswith(section + ".")]
        if inside:
            raise SweepError(f"{source}: grid: {section} and {inside[0]} both set the {section} section; give one")
    draws = list(zip(*(values for _, values in random_axes))) if random_axes else [()]
    runs: list[PlannedRun] = []
    seen: set[str] = set()
    duplicates = 0
    combos = itertools.product(*(values for _, values in axes)) if axes else [()]
    for grid_point in combos:
        for draw in draws:
            parameters = dict(zip([p for p, _ in axes], grid_point)) | dict(zip([p for p, _ in random_axes], draw))
            fields = copy.deepcopy(fixed)
            for path, value in parameters.items():
                _set_path(fields, path, value)
            fields.setdefault("name", sweep.name)
            fields.setdefault("description", sweep.description)
            index = len(runs)
            scenario = build_scenario(fields, f"{source}: {_describe_run(index, parameters)}")
            rid = run_id(scenario)
            if rid in seen:
                duplicates += 1
                continue
            seen.add(rid)
            runs.append(PlannedRun(index, rid, parameters, scenario))
    sizes = {path: len(values) for path, values in axes}
    if random_axes:
        sizes[f"random draws of ({', '.join(p for p, _ in random_axes)})"] = sweep.random.draws  # type: ignore[union-attr]
    plan = SweepPlan(sweep.name, sweep.description, source, sizes, runs, duplicates)
    _check_bodies(runs, source)
    return plan


def _plan_grids(data: Mapping[str, object], source: str) -> SweepPlan:
    """The union of the plans of each mapping in ``grids`` (see the module docstring)."""
    grids = data["grids"]
    if "grid" in data:
        raise SweepError(f"{source}: grids: give grid or grids, not both")
    if not isinstance(grids, list) or not grids or not all(isinstance(g, Mapping) for g in grids):
        raise SweepError(f"{source}: grids: a non-empty list of grid mappings (parameter → list of values)")
    common = {k: v for k, v in data.items() if k != "grids"}
    plans = [plan_sweep({**common, "grid": grid}, f"{source}: grids[{i}]") for i, grid in enumerate(grids)]
    total = sum(len(p.runs) for p in plans)
    if total > MAX_RUNS:
        raise SweepError(f"{source}: grids: {total:,} runs; a sweep holds at most {MAX_RUNS:,}")
    runs: list[PlannedRun] = []
    seen: set[str] = set()
    duplicates = sum(p.duplicates for p in plans)
    for plan in plans:
        for run in plan.runs:
            if run.run_id in seen:
                duplicates += 1
                continue
            seen.add(run.run_id)
            runs.append(PlannedRun(len(runs), run.run_id, run.parameters, run.scenario))
    axes = {f"grid {i + 1}: {' × '.join(f'{k} {n}' for k, n in p.axes.items())}": len(p.runs)
            for i, p in enumerate(plans)}
    first = plans[0]
    return SweepPlan(first.name, first.description, source, axes, runs, duplicates)


def sweep_file(name_or_path: str | Path) -> Path:
    """A sweep file's path: an existing file, or the name of a shipped sweep (``robustness``)."""
    path = Path(name_or_path)
    if path.exists() or path.suffix or os.sep in str(name_or_path):
        return path
    shipped = Path(str(SWEEPS / f"{name_or_path}.yaml"))
    if shipped.exists():
        return shipped
    names = sorted(p.stem for p in Path(str(SWEEPS)).glob("*.yaml"))
    raise SweepError(f"{name_or_path}: no such file, nor a shipped sweep (shipped: {', '.join(names)})")


def load_sweep(name_or_path: str | Path) -> SweepPlan:
    """Read, expand and validate a sweep file (a path or a shipped sweep's name)."""
    path = sweep_file(name_or_path)
    return plan_sweep(load_yaml(path), str(path))


# --------------------------------------------------------------------------- rows


def scenario_columns(scenario: Scenario) -> dict[str, object]:
    """The scenario flattened into columns (``push_peak_n``; None for an absent section)."""
    dump = scenario.model_dump(exclude=set(_COSMETIC))
    columns: dict[str, object] = {}
    for path, column in PARAMETER_COLUMNS.items():
        head, _, tail = path.partition(".")
        value = dump.get(head)
        if tail:
            value = value.get(tail) if isinstance(value, Mapping) else None
        columns[column] = value
    return columns


def scenario_from_row(row: Mapping[str, object]) -> Scenario:
    """The scenario of a row of ``runs`` from its flat parameter columns."""
    fields: dict[str, object] = {}
    sections: dict[str, dict[str, object]] = {}
    for path, column in PARAMETER_COLUMNS.items():
        head, _, tail = path.partition(".")
        value = row.get(column)
        if tail:
            sections.setdefault(head, {})
            if value is not None:
                sections[head][tail] = value
        elif value is not None:
            fields[head] = value
    for head, values in sections.items():
        if values:
            fields[head] = values
    return build_scenario(fields, "row")


#: Metric columns and their SQL types (metrics_record's keys; new keys get a column when first seen).
METRIC_COLUMNS = {
    "fell": "INTEGER", "torso_pitch_max_deg": "REAL", "torso_roll_max_deg": "REAL", "com_dev_max_m": "REAL",
    "com_settling_time_s": "REAL", "com_final_offset_m": "REAL", "zmp_margin_min_m": "REAL",
    "qp_infeasible_samples": "INTEGER", "controller_time_median_us": "REAL", "tick_time_median_us": "REAL",
    "real_time_factor": "REAL", "fall_time_s": "REAL", "fall_reason": "TEXT", "sensor_fault_samples": "INTEGER",
}
_HEAD_COLUMNS = {"run_id": "TEXT PRIMARY KEY", "run_index": "INTEGER", "status": "TEXT NOT NULL", "error": "TEXT"}
_TAIL_COLUMNS = {"poise_version": "TEXT", "wall_time_s": "REAL", "worker": "TEXT", "finished_at": "TEXT",
                 "scenario_json": "TEXT"}


def _sql_type(allowed: set[object]) -> str:
    if int in allowed or bool in allowed:
        return "INTEGER"
    if float in allowed:
        return "REAL"
    return "TEXT"


def _parameter_types() -> dict[str, str]:
    return {column: _sql_type(_field_types(path)) for path, column in PARAMETER_COLUMNS.items()}


def sql_name(name: str) -> str:
    """A metric name as a column name: letters, digits and underscores, not starting with a digit."""
    safe = "".join(c if c.isalnum() or c == "_" else "_" for c in name)
    return f"m_{safe}" if not safe or safe[0].isdigit() else safe


# --------------------------------------------------------------------------- the task (runs on a worker)


def run_task(run_id: str, fields: dict, save_log: bool = False) -> dict:
    """Simulate one scenario on a worker; a plain dict of its parameters, metrics and status.

    Never raises for a failing run: the error's type and message go into
    ``error`` with ``status = 'error'``. With ``save_log`` the dict also
    carries the time series (``log``) for the client to write.
    """
    import socket
    import traceback

    from poise import __version__
    from poise.experiments.run import json_ready, metrics_record, run_scenario

    started = time.perf_counter()
    record: dict[str, object] = {"run_id": run_id, "parameters": {}, "metrics": {}, "status": "ok", "error": None}
    try:
        scenario = Scenario.model_validate(fields)
        record["parameters"] = scenario_columns(scenario)
        outcome = run_scenario(scenario)
        record["metrics"] = metrics_record(outcome)
        if save_log:
            result = outcome.result
            from poise.sim.log import CHANNELS

            record["log"] = dict(result.log)
            record["log_metadata"] = json_ready({
                "scenario": scenario.model_dump(), "channels": {k: v[1] for k, v in CHANNELS.items()},
                "fell": result.fell, "fall_time_s": result.fall_time_s, "fall_reason": result.fall_reason,
                "run_id": run_id})
    except Exception as error:  # noqa: BLE001 - a failing run is a result, not a crash of the sweep
        frame = traceback.extract_tb(error.__traceback__)[-1:] or None
        where = f" (at {Path(frame[0].filename).name}:{frame[0].lineno})" if frame else ""
        message = " | ".join(str(error).splitlines())
        record["status"] = "error"
        record["error"] = f"{type(error).__name__}: {message}{where}"
    record["wall_time_s"] = time.perf_counter() - started
    record["poise_version"] = __version__
    record["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return record


# --------------------------------------------------------------------------- the database


class ResultsDB:
    """The client's connection to ``results.sqlite``: one committed INSERT per finished run."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.connection = sqlite3.connect(self.path, timeout=30.0)
        self.columns = self._columns()

    def _columns(self) -> list[str]:
        return [row[1] for row in self.connection.execute("PRAGMA table_info(runs)")]

    def create(self) -> None:
        """Create the tables (if missing) with every known column."""
        columns = {**_HEAD_COLUMNS, **_parameter_types(), **METRIC_COLUMNS, **_TAIL_COLUMNS}
        body = ", ".join(f'"{name}" {kind}' for name, kind in columns.items())
        with self.connection:
            self.connection.execute(f"CREATE TABLE IF NOT EXISTS runs ({body})")
            self.connection.execute("CREATE TABLE IF NOT EXISTS sweep (key TEXT PRIMARY KEY, value TEXT)")
        self.columns = self._columns()
        for name, kind in columns.items():  # a table from an older poise: add what it lacks
            if name not in self.columns and "PRIMARY" not in kind:
                self._add_column(name, kind.replace(" NOT NULL", ""))

    def _add_column(self, name: str, kind: str) -> None:
        with self.connection:
            self.connection.execute(f'ALTER TABLE runs ADD COLUMN "{name}" {kind}')
        self.columns.append(name)

    def run_ids(self) -> set[str]:
        """The run_ids recorded so far."""
        if "run_id" not in self.columns:
            return set()
        return {row[0] for row in self.connection.execute("SELECT run_id FROM runs")}

    def meta(self) -> dict[str, str]:
        """The ``sweep`` table as a dict (empty if there is none)."""
        try:
            return dict(self.connection.execute("SELECT key, value FROM sweep").fetchall())
        except sqlite3.OperationalError:
            return {}

    def set_meta(self, **values: object) -> None:
        """Record provenance of the sweep (key → value)."""
        with self.connection:
            self.connection.executemany("INSERT OR REPLACE INTO sweep (key, value) VALUES (?, ?)",
                                        [(k, v if isinstance(v, str) else json.dumps(v)) for k, v in values.items()])

    def insert(self, row: Mapping[str, object]) -> bool:
        """Insert and commit one row; False if its run_id is already there."""
        for name, value in row.items():
            if name not in self.columns:
                kind = "INTEGER" if isinstance(value, (bool, int)) else "REAL" if isinstance(value, float) else "TEXT"
                self._add_column(name, kind)
        names = list(row)
        sql = f'INSERT INTO runs ({", ".join(f"{chr(34)}{n}{chr(34)}" for n in names)}) VALUES ({", ".join("?" * len(names))})'
        try:
            with self.connection:
                self.connection.execute(sql, [_sql_value(row[n]) for n in names])
        except sqlite3.IntegrityError:
            return False
        return True

    def close(self) -> None:
        self.connection.close()


def _sql_value(value: object) -> object:
    if hasattr(value, "item"):
        value = value.item()  # numpy scalar
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value)
    return value


def _row(run: PlannedRun, record: Mapping[str, Any]) -> dict[str, object]:
    """A task's dict as a row of ``runs``."""
    row: dict[str, object] = {"run_id": run.run_id, "run_index": run.index, "status": record["status"],
                              "error": record["error"]}
    row.update(record["parameters"] or scenario_columns(run.scenario))
    for name, value in (record["metrics"] or {}).items():
        column = sql_name(name)
        row[f"metric_{column}" if column in row or column in _TAIL_COLUMNS else column] = value
    row.update({"poise_version": record["poise_version"], "wall_time_s": record["wall_time_s"],
                "worker": record["worker"], "finished_at": datetime.now(UTC).isoformat(timespec="seconds"),
                "scenario_json": run.scenario.model_dump_json()})
    return row


def _open_results(out_dir: Path, plan: SweepPlan, resume: bool) -> tuple[ResultsDB, set[str]]:
    """The database, checked: never two sweeps in one table. Returns it and the run_ids done."""
    path = out_dir / DB_NAME
    existed = path.exists()
    if existed and not resume:
        try:
            db = ResultsDB(path)
            rows = len(db.run_ids())
            db.close()
        except sqlite3.DatabaseError:
            raise SweepError(f"--out: {path} exists and is not an SQLite database; choose another --out") from None
        if rows:
            raise SweepError(f"--out: {path} already holds {rows} runs; add --resume to finish that sweep,"
                             " or choose another --out")
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        db = ResultsDB(path)
        db.create()
    except sqlite3.DatabaseError:
        raise SweepError(f"--out: {path} is not an SQLite database; choose another --out") from None
    done = db.run_ids()
    meta = db.meta()
    foreign = done - {r.run_id for r in plan.runs}
    if (meta.get("plan_hash") and meta["plan_hash"] != plan.plan_hash) or foreign:
        db.close()
        raise SweepError(f"--resume: {path} holds another sweep ('{meta.get('name', '?')}', "
                         f"{meta.get('planned_runs', '?')} runs planned, {len(done)} recorded); resume it with its own"
                         " sweep file, or choose another --out")
    return db, done


# --------------------------------------------------------------------------- running


@dataclass
class SweepSummary:
    """How a sweep went."""

    planned: int
    done: int = 0
    failed: int = 0
    lost: int = 0
    skipped: int = 0
    elsewhere: int = 0
    workers: int = 0
    wall_time_s: float = 0.0
    startup_s: float = 0.0
    run_phase_s: float = 0.0
    task_time_s: float = 0.0
    db_path: Path | None = None
    errors: list[str] = field(default_factory=list)

    @property
    def finished(self) -> int:
        """Runs recorded by this invocation (ok or error)."""
        return self.done + self.failed - self.lost

    @property
    def runs_per_minute(self) -> float:
        return 60.0 * self.finished / self.wall_time_s if self.wall_time_s > 0 else 0.0

    def line(self) -> str:
        """The one summary line printed at the end."""
        if self.skipped == self.planned:
            return f"sweep: nothing to run: all {self.planned} runs are already in {self.db_path}"
        if self.elsewhere and not (self.done or self.failed):
            return (f"sweep: nothing run here: {self.skipped} runs already done, {self.elsewhere} taken by another"
                    f" sweep running on {self.db_path}")
        lost = f" ({self.lost} lost with their workers: not recorded, --resume reruns them)" if self.lost else ""
        elsewhere = f", {self.elsewhere} left to another sweep on this database" if self.elsewhere else ""
        return (f"sweep: {self.done} done, {self.failed} failed{lost}, {self.skipped} skipped{elsewhere} of {self.planned} runs"
                f" in {self.wall_time_s:.1f} s ({self.runs_per_minute:.1f} runs/min on {_workers(self.workers)});"
                f" wrote {self.db_path}")


def _workers(n: int) -> str:
    return f"{n} worker" + ("" if n == 1 else "s")


class _Progress:
    """tqdm on stderr: runs done, failed and remaining, and the time left."""

    def __init__(self, total: int, enabled: bool) -> None:
        from tqdm import tqdm

        self.failed = 0
        self.bar = tqdm(total=total, unit="run", file=sys.stderr, disable=not enabled, dynamic_ncols=True,
                        bar_format="{l_bar}{bar}| {n}/{total} runs{postfix} [{elapsed}<{remaining}, {rate_fmt}]")
        self._show()

    def _show(self) -> None:
        self.bar.set_postfix_str(f"failed {self.failed}, left {self.bar.total - self.bar.n}", refresh=False)

    def update(self, ok: bool) -> None:
        self.failed += not ok
        self.bar.update(1)
        self._show()
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def run_sweep(plan: SweepPlan, out_dir: str | Path, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, save_logs: bool = False, progress: bool | None = None) -> SweepSummary:
    """Run a plan on Dask, one committed row per finished run in ``out_dir/results.sqlite``.

    Args:
        plan: from :func:`load_sweep` or :func:`plan_sweep`.
        out_dir: where ``results.sqlite`` (and ``logs/`` with ``save_logs``) go.
        workers: LocalCluster worker processes (default: one per core, at most one per run).
        scheduler: address of an existing scheduler (``tcp://HOST:PORT``); used unchanged.
        resume: skip the runs already recorded; without it, a non-empty database is an error.
        save_logs: also write each run's time series to ``out_dir/logs/<run_id>.npz``.
        progress: show the bar (default: if stderr is a terminal).

    Raises:
        SweepError: bad flags, a database holding other results, an unreachable scheduler.
    """
    from poise import __version__
    from poise.experiments.cluster import check_scheduler, connect, shut_down
    from poise.io import check_output_dir

    if workers is not None and workers < 1:
        raise SweepError(f"--workers: must be at least 1 (got {workers})")
    if workers is not None and scheduler is not None:
        raise SweepError("--workers: the cluster behind --scheduler has its own workers; give one of them")
    started = time.perf_counter()
    out_dir = check_output_dir(out_dir)
    if scheduler is not None:
        check_scheduler(scheduler)  # before the database exists: an unreachable one leaves nothing behind
    fresh_dir, fresh_db = not out_dir.exists(), not (out_dir / DB_NAME).exists()
    db, done_ids = _open_results(out_dir, plan, resume)
    summary = SweepSummary(planned=len(plan.runs), db_path=db.path)
    todo = [run for run in plan.runs if run.run_id not in done_ids]
    summary.skipped = len(plan.runs) - len(todo)
    db.set_meta(name=plan.name, description=plan.description, source=plan.source, plan_hash=plan.plan_hash,
                planned_runs=len(plan.runs), axes=plan.axes, client_poise_version=__version__,
                started_at=datetime.now(UTC).isoformat(timespec="seconds"))
    if not todo:
        db.set_meta(complete="true")
        db.close()
        summary.wall_time_s = time.perf_counter() - started
        return summary
    if save_logs:
        (out_dir / "logs").mkdir(exist_ok=True)
    client = cluster = None
    bar = None
    claims = RunClaims(db.path)
    try:
        mine = _claimed(todo, claims, summary)
        first = next(mine, None)  # claimed before the cluster starts: none left means no cluster at all
        if first is not None:
            client, cluster = connect(workers, scheduler, len(todo))
            summary.workers = len(client.nthreads())
            threads = sum(client.nthreads().values()) or 1
            summary.startup_s = time.perf_counter() - started
            sys.stderr.write(f"sweep '{plan.name}': {plan.describe()}; {summary.skipped} already done,"
                             f" {len(todo)} to run on {_workers(summary.workers)} ({scheduler or 'LocalCluster'})\n")
            bar = _Progress(len(todo), sys.stderr.isatty() if progress is None else progress)
            _execute(client, itertools.chain([first], mine), db, out_dir, save_logs, threads, summary, bar)
    finally:
        if bar is not None:
            bar.close()
        shut_down(client, cluster)
        claims.release()
        others = claims.others_active()
        claims.close()
        recorded = len(db.run_ids())
        db.set_meta(complete="true" if recorded >= len(plan.runs) else "false",
                    updated_at=datetime.now(UTC).isoformat(timespec="seconds"))
        db.close()
        if fresh_db and not recorded and not others:  # failed before the first row: leave nothing behind
            _remove_empty(out_dir, fresh_dir, save_logs)
    summary.wall_time_s = time.perf_counter() - started
    return summary


def _remove_empty(out_dir: Path, fresh_dir: bool, save_logs: bool) -> None:
    """Remove the empty database this sweep created (and the folders, if it made them and they are empty)."""
    (out_dir / DB_NAME).unlink(missing_ok=True)
    for folder in ([out_dir / "logs"] if save_logs else []) + ([out_dir] if fresh_dir else []):
        try:
            folder.rmdir()
        except OSError:
            pass


#: Runs claimed at a time: small, so that sweeps sharing a database share the work evenly.
_CLAIM_BATCH = 16


def _claimed(todo: list[PlannedRun], claims: RunClaims, summary: SweepSummary) -> Iterator[PlannedRun]:
    """The runs of ``todo`` this sweep has claimed, claimed batch by batch as they are needed.

    A run another sweep has recorded or holds meanwhile is left to it (counted in ``summary.elsewhere``).
    """
    for start in range(0, len(todo), _CLAIM_BATCH):
        batch = todo[start:start + _CLAIM_BATCH]
        mine = claims.claim(run.run_id for run in batch)
        summary.elsewhere += len(batch) - len(mine)
        yield from (run for run in batch if run.run_id in mine)


def _execute(client, todo: Iterator[PlannedRun], db: ResultsDB, out_dir: Path, save_logs: bool,  # type: ignore[no-untyped-def]
             threads: int, summary: SweepSummary, bar: _Progress) -> None:
    """Submit the runs (a bounded number in flight) and record each as it finishes."""
    from uuid import uuid4

    from distributed import as_completed

    queue = todo
    by_key: dict[str, PlannedRun] = {}
    flow = as_completed(loop=client.loop, with_results=True, raise_errors=False)

    def submit_next() -> None:
        run = next(queue, None)
        if run is None:
            return
        # a unique key per submission: Dask never merges two runs, nor reuses an old result
        future = client.submit(run_task, run.run_id, run.scenario.model_dump(), save_logs,
                               key=f"poise-run-{run.run_id}-{uuid4().hex[:8]}", pure=False)
        by_key[future.key] = run
        flow.add(future)

    phase = time.perf_counter()
    for _ in range(max(64, _IN_FLIGHT_PER_THREAD * threads)):
        submit_next()
    for future, result in flow:
        run = by_key.pop(future.key)
        if future.status != "finished" or not isinstance(result, dict):
            summary.failed += 1
            summary.lost += 1
            summary.errors.append(f"{_label(run)}: {type(result).__name__}: {result}")
            bar.update(ok=False)
        else:
            log = result.pop("log", None)
            metadata = result.pop("log_metadata", None)
            if log is not None:
                from poise.sim.log import save_log

                save_log(out_dir / "logs" / f"{run.run_id}.npz", log, metadata or {})
            db.insert(_row(run, result))
            summary.task_time_s += float(result["wall_time_s"])
            ok = result["status"] == "ok"
            summary.done += ok
            summary.failed += not ok
            if not ok:
                summary.errors.append(f"{_label(run)}: {result['error']}")
            bar.update(ok=ok)
        del future
        submit_next()
    summary.run_phase_s = time.perf_counter() - phase


# --------------------------------------------------------------------------- figures


def study_figures(db_path: str | Path, out_dir: str | Path, factors: Sequence[str] | None = None) -> list[Path]:
    """Survival rate and mean settling time per controller against each mismatch factor.

    Reads the ``runs`` table (rows with status 'ok'); for every factor column
    (default: each ``mismatch_*`` column with more than one value) and every
    level of it, the survival rate is the fraction of runs at that level that
    did not fall and the settling time the mean ``com_settling_time_s`` of
    those that stayed up, both over every other parameter. Writes
    ``out_dir/robustness.png`` (a column per factor) and returns its path.

    Raises:
        SweepError: no table, or no factor that varies.
    """
    import numpy as np

    from poise.experiments.plots import _pyplot
    from poise.io import atomic_output

    connection = sqlite3.connect(Path(db_path))
    connection.row_factory = sqlite3.Row
    try:
        rows = [dict(r) for r in connection.execute("SELECT * FROM runs WHERE status = 'ok'")]
    except sqlite3.OperationalError:
        raise SweepError(f"{db_path}: no table 'runs'") from None
    finally:
        connection.close()
    if factors is None:
        columns = [c for c in (rows[0] if rows else {}) if c.startswith(("mismatch_", "sensors_"))]
        factors = [c for c in columns if len({r[c] for r in rows}) > 1]
    if not factors:
        raise SweepError(f"{db_path}: no mismatch factor varies in the finished runs; nothing to draw")
    # One line per controller, and per SVD-extension strength when the study varies it.
    by_robust = "robust_strength" in rows[0] and len({r["robust_strength"] for r in rows}) > 1
    series = sorted({(r["controller"], r["robust_strength"] if by_robust else None) for r in rows},
                    key=lambda k: (k[0], -1.0 if k[1] is None else k[1]))
    plt = _pyplot()
    fig, axes = plt.subplots(2, len(factors), figsize=(4.2 * len(factors), 6.4), squeeze=False, sharey="row")
    for j, factor in enumerate(factors):
        levels = sorted({r[factor] for r in rows if r[factor] is not None})
        for controller, strength in series:
            label = controller if not by_robust or (strength is None and controller == "open-loop") else \
                f"{controller}, robust {strength if strength is not None else 'default'}"
            survival, settling = [], []
            for level in levels:
                at = [r for r in rows if r["controller"] == controller and r[factor] == level
                      and (not by_robust or r["robust_strength"] == strength)]
                up = [r for r in at if not r["fell"]]
                survival.append(100.0 * len(up) / len(at) if at else np.nan)
                times = [r["com_settling_time_s"] for r in up if r["com_settling_time_s"] is not None]
                settling.append(float(np.mean(times)) if times else np.nan)
            style = "o--" if by_robust and strength == 0.0 else "o-"
            reference = {"color": "k", "lw": 2.0} if controller == "open-loop" else {}  # what a controller must beat
            axes[0, j].plot(levels, survival, style, label=label, **reference)
            axes[1, j].plot(levels, settling, style, label=label, **reference)
        title = factor.removeprefix("mismatch_").removeprefix("sensors_").replace("_", " ")
        axes[0, j].set_title(title)
        axes[1, j].set_xlabel(f"{title} (× nominal)" if factor.startswith("mismatch_") else title)
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("survival rate (%)")
    axes[0, 0].set_ylim(-5, 105)
    axes[1, 0].set_ylabel("mean CoM settling time (s)\n(runs that stayed up)")
    axes[0, -1].legend(fontsize=7, loc="lower right")
    fig.suptitle(f"{len(rows)} runs: survival and settling per controller against each factor")
    fig.tight_layout()
    path = Path(out_dir) / "robustness.png"
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return [path]


def _figures(plan: SweepPlan, db_path: Path, out_dir: Path) -> list[Path]:
    """The study's figures. With the open loop among the controllers: survival against the mismatch and
    sensing factors and each controller against the open loop (:mod:`poise.experiments.versus_open_loop`)
    when such a factor varies, else the no-harm report when the push's peak varies
    (:mod:`poise.experiments.no_harm`). Otherwise survival against the factors alone."""
    if len({run.scenario.robust_mode for run in plan.runs}) > 1:  # robust vs nominal vs λ-matched nominal
        from poise.experiments.robust_vs_penalty import robust_vs_penalty_report

        return robust_vs_penalty_report(db_path, out_dir)
    controllers = {run.scenario.controller for run in plan.runs}
    peaks = {run.scenario.push.peak_n for run in plan.runs if run.scenario.push is not None}
    if "open-loop" in controllers and len(controllers) > 1:
        columns = [scenario_columns(run.scenario) for run in plan.runs]
        if any(len({c[k] for c in columns}) > 1 for k in columns[0] if k.startswith(("mismatch_", "sensors_"))):
            from poise.experiments.versus_open_loop import versus_open_loop_report

            return study_figures(db_path, out_dir) + versus_open_loop_report(db_path, out_dir)
        if len(peaks) > 1:
            from poise.experiments.no_harm import no_harm_report

            return no_harm_report(db_path, out_dir)
    return study_figures(db_path, out_dir)


# --------------------------------------------------------------------------- command line


def _configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sweep", metavar="SWEEP.yaml",
                        help="sweep file, or the name of a shipped one (robustness, sensing, tiny)")
    parser.add_argument("--out", required=True, metavar="DIR", help="write DIR/results.sqlite (table 'runs')")
    parser.add_argument("--workers", type=int, metavar="N", help="LocalCluster worker processes (default: one per core)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="use the Dask cluster at tcp://HOST:PORT instead")
    parser.add_argument("--resume", action="store_true", help="skip the runs already in DIR/results.sqlite")
    parser.add_argument("--save-logs", action="store_true", help="also write each run's time series to DIR/logs/<run_id>.npz")
    parser.add_argument("--figures", action="store_true",
                        help="draw the study's figures: DIR/robustness.png (survival and settling against each"
                             " mismatch or sensing factor), with DIR/versus_open_loop.{png,md,json} when the open loop"
                             " is a row; DIR/no_harm.{png,md,json} for a study of push peaks against the open loop")
    parser.add_argument("--dry-run", action="store_true", help="validate and count the runs, run nothing")
    parser.set_defaults(handler=_cmd_sweep)


def add_parser(commands) -> None:  # type: ignore[no-untyped-def]
    """Register ``poise sweep`` on the sub-command parsers of ``poise`` (sets ``handler``)."""
    parser = commands.add_parser("sweep", help="a grid of runs on Dask, one SQLite row per run",
                                 description="Run the product of a sweep file's grid (and random draws) on Dask;"
                                             " one row per run in the table 'runs' of DIR/results.sqlite.")
    _configure(parser)


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _cmd_sweep(args: argparse.Namespace) -> int:
    plan = load_sweep(args.sweep)
    if args.workers is not None and args.workers < 1:
        raise SweepError(f"--workers: must be at least 1 (got {args.workers})")
    if args.dry_run:
        print(f"sweep '{plan.name}': {plan.describe()}; valid, nothing run")
        return 0
    # SIGTERM (kill, a batch system's time limit) stops the sweep as Ctrl-C does: the cluster is shut down
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _interrupt) if main_thread else None
    try:
        summary = run_sweep(plan, args.out, workers=args.workers, scheduler=args.scheduler,
                            resume=args.resume, save_logs=args.save_logs)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    for error in summary.errors[:5]:
        sys.stderr.write(f"  failed: {error}\n")
    if len(summary.errors) > 5:
        sys.stderr.write(f"  … and {len(summary.errors) - 5} more (see the 'error' column)\n")
    print(summary.line())
    if args.figures:
        try:
            for path in _figures(plan, summary.db_path, Path(args.out)):  # type: ignore[arg-type]
                print(f"sweep: wrote {path}")
        except (SweepError, ValueError) as error:
            sys.stderr.write(f"sweep: no figures: {error}\n")
    return 1 if summary.lost else 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m poise.experiments.sweep SWEEP.yaml --out DIR …``: ``poise sweep`` without the ``poise`` parser."""
    from poise.cli import OneLineParser

    parser = OneLineParser(prog="poise sweep", description="Run a sweep file on Dask; results in DIR/results.sqlite.")
    _configure(parser)
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except ConfigError as error:
        sys.stderr.write(f"poise: error: {error}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("poise: interrupted (finished runs are recorded; --resume continues)\n")
        return 130


if __name__ == "__main__":
    # Run through the imported module, so that Dask workers find run_task under its real name.
    from poise.experiments.sweep import main as _main  # noqa: PLW0406 - the real module, not __main__

    raise SystemExit(_main())
