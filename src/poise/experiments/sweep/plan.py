"""A sweep file expanded into its runs: the grid's product (or the grids' union) with the random draws.

:func:`plan_sweep` lays the fixed scenario fields under every point of the
grid (the controllers an axis of it, the outermost) and every random draw,
validates each run as a :class:`~poise.config.Scenario` and looks its push
and ball bodies up on the robot, and merges runs that come out identical
(same :func:`run_id`). A grid key is a scenario path or an alias
(:data:`~poise.experiments.sweep.schema.ALIASES`); a random parameter draws
from its own stream, seeded by the sweep's seed and the parameter's name.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
import zlib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from poise.config import Scenario, build_scenario
from poise.validation import MAX_SEED, load_yaml, one_line_error
from poise.errors import clip, quote
from poise.experiments.columns import COSMETIC_FIELDS, PARAMETER_COLUMNS, SECTIONS, field_types
from poise.experiments.sweep.schema import ALIASES, MAX_RUNS, SweepError, SweepFile, UniformDraw

#: Shipped sweep files (``poise sweep robustness`` finds ``robustness.yaml`` here).
SWEEPS = resources.files("poise.experiments") / "scenarios" / "sweeps"


def _canonical_key(key: str, where: str, has_push: bool, has_ball: bool, source: str) -> str:
    """A grid or random key as a scenario path; a one-line error for an unknown one."""
    if key == "direction":
        if has_ball and not has_push:
            return "ball.direction_deg"
        return "push.direction_deg"
    key = ALIASES.get(key, key)
    if key in PARAMETER_COLUMNS or key in SECTIONS:
        return key
    head, _, tail = key.partition(".")
    if head in SECTIONS and tail:
        fields = ", ".join(SECTIONS[head].model_fields)
        raise SweepError(f"{source}: {where}.{clip(key)}: unknown field of {head}; one of: {fields}")
    raise SweepError(
        f"{source}: {where}.{clip(key)}: unknown parameter; use a scenario field ({', '.join(p for p in PARAMETER_COLUMNS if '.' not in p)}),"
        f" a section field such as push.peak_n, ball.mass_kg, mismatch.mass_scale, sensors.delay_s"
        f" (sections: {', '.join(SECTIONS)}), or an alias ({', '.join([*ALIASES, 'direction'])})"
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


def _integer_field(path: str) -> bool:
    """Whether a scenario path holds an integer (drawn as whole numbers)."""
    return int in field_types(path)


@dataclass(frozen=True)
class PlannedRun:
    """One run of a sweep: its place in the plan, its id, what varies and the scenario."""

    index: int
    run_id: str
    parameters: dict[str, object]
    scenario: Scenario

    @property
    def label(self) -> str:
        """``run 3 (push.peak_n=120, controller='zmp')``."""
        return _describe_run(self.index, self.parameters)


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
    text = json.dumps(scenario.model_dump(mode="json", exclude=set(COSMETIC_FIELDS)), sort_keys=True)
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
    # the robots, only when a plan is made: every `poise` command builds the sweep's parser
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
                raise SweepError(f"{source}: {run.label}: {error}") from None


def _describe_run(index: int, parameters: Mapping[str, object]) -> str:
    """``run 3 (push.peak_n=120, controller='zmp')``: the run's place in the plan and what varies."""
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
    for section in (p for p in paths if p in SECTIONS):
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
    """A sweep file's path: an existing file, or the name of a shipped sweep (``robustness``); a directory of
    that name (a sweep's own ``--out``, run again with ``--resume``) is no sweep file."""
    path = Path(name_or_path)
    if path.is_file() or path.suffix or os.sep in str(name_or_path):
        return path
    shipped = Path(str(SWEEPS / f"{name_or_path}.yaml"))
    if shipped.exists():
        return shipped
    names = sorted(p.stem for p in Path(str(SWEEPS)).glob("*.yaml"))
    what = "a directory, not a sweep file" if path.is_dir() else "no such file"
    raise SweepError(f"{name_or_path}: {what}, nor a shipped sweep (shipped: {', '.join(names)})")


def load_sweep(name_or_path: str | Path) -> SweepPlan:
    """Read, expand and validate a sweep file (a path or a shipped sweep's name)."""
    path = sweep_file(name_or_path)
    return plan_sweep(load_yaml(path, "sweep keys and scenario fields"), str(path))
