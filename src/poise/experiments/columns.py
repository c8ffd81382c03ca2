"""A scenario as the flat columns of a row of a sweep's ``runs`` table, and back.

Every field of :class:`poise.config.Scenario` but the cosmetic ones is a
column: a plain field under its own name (``controller``, ``seed``), a
section's field as ``section_field`` (``push.peak_n`` → ``push_peak_n``;
NULL for an absent section). The sweep writes rows this way
(:mod:`poise.experiments.sweep`); the studies that read them
(:mod:`poise.experiments.versus_open_loop`,
:mod:`poise.experiments.robust_vs_penalty`) find the parameters here.
"""

from __future__ import annotations

import types
import typing
from collections.abc import Mapping

from poise.config import Scenario, build_scenario
from poise.validation import section_model

#: Scenario fields that do not change a run: left out of run_id and of the columns.
COSMETIC_FIELDS = ("name", "description")
#: The scenario's sections (``push``, ``ball``, ``mismatch``, …) and their models.
SECTIONS = {name: section_model(info.annotation) for name, info in Scenario.model_fields.items()
            if section_model(info.annotation) is not None}


def _parameter_paths() -> dict[str, str]:
    """Every scenario parameter path (``push.peak_n``) → its column name (``push_peak_n``)."""
    paths: dict[str, str] = {}
    for name, info in Scenario.model_fields.items():
        if name in COSMETIC_FIELDS:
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


def _plain_types(annotation: object) -> set[object]:
    """The types a field's annotation allows, without ``Annotated`` (``Real | None`` → {float, NoneType})."""
    union = typing.get_origin(annotation) in (typing.Union, types.UnionType)
    return {typing.get_args(a)[0] if typing.get_origin(a) is typing.Annotated else a
            for a in (typing.get_args(annotation) if union else (annotation,))}


def field_types(path: str) -> set[object]:
    """The types the scenario field at ``path`` (``push.peak_n``) allows."""
    head, _, tail = path.partition(".")
    info = SECTIONS[head].model_fields[tail] if tail else Scenario.model_fields[head]
    return _plain_types(info.annotation)


def scenario_columns(scenario: Scenario) -> dict[str, object]:
    """The scenario flattened into columns (``push_peak_n``; None for an absent section)."""
    dump = scenario.model_dump(exclude=set(COSMETIC_FIELDS))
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
