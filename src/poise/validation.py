"""Validated input: what every pydantic model of poise shares.

Numbers are :data:`Real` (finite, and never a bool: ``duration_s: true`` is
refused) or :data:`Whole`; names in a model are :data:`Name` (1 to
:data:`MAX_NAME` characters); models derive from :class:`StrictModel` (frozen,
no unknown fields); every validation problem becomes one line naming the
field and what it accepts (:func:`one_line_error`), a
:class:`~poise.errors.ConfigError`. The scenario's models are in
:mod:`poise.config`, a robot spec file's in :mod:`poise.robot.user_robot`,
a sweep file's in :mod:`poise.experiments.sweep.schema`.
"""

from __future__ import annotations

import typing
from pathlib import Path
from typing import Annotated

from pydantic import AllowInfNan, BaseModel, BeforeValidator, ConfigDict, Strict, StringConstraints, ValidationError

from poise.errors import ConfigError, clip, quote
from poise.yaml_file import read_yaml


def _number_from_text(kind: type) -> BeforeValidator:
    """Text that spells a number (a flag's ``180``) as that number; any other value left as it is."""

    def convert(value: object) -> object:
        if isinstance(value, str):
            try:
                return kind(value)
            except ValueError:
                pass  # not a number: the strict type refuses it with its own message
        return value

    return BeforeValidator(convert)


#: A finite real number: an int, a float or text spelling one; never a bool, NaN or an infinity.
Real = Annotated[float, Strict(), AllowInfNan(False), _number_from_text(float)]
#: A whole number: an int or text spelling one; never a bool or a float.
Whole = Annotated[int, Strict(), _number_from_text(int)]
#: Largest seed: what an SQLite INTEGER column (the sweep's ``seed``) holds.
MAX_SEED = 2**63 - 1
#: Longest name of a body, joint, site, sensor or robot: every message that quotes one stays short.
MAX_NAME = 200
#: A name in a model (body, joint, site, sensor, keyframe, robot): 1 to MAX_NAME characters.
Name = Annotated[str, StringConstraints(min_length=1, max_length=MAX_NAME)]
#: Most problems :func:`one_line_error` lists with ``every=True`` (the rest are counted).
MAX_PROBLEMS = 8


class _OneLineConstruction(type(BaseModel)):  # pydantic's model metaclass
    """Models built by calling the class (``Scenario(duration_s=-1)``) report a bad field as
    :func:`one_line_error` does, a :class:`~poise.errors.ConfigError`. Validation from data
    (``model_validate``, nested sections) does not pass through here and keeps pydantic's error."""

    def __call__(cls, *args: object, **fields: object) -> BaseModel:
        if args:  # pydantic's own TypeError names no field
            raise ConfigError(f"{cls.__name__}: give the fields by name, {cls.__name__}(field=value, …), or a mapping"
                              f" as {cls.__name__}(**fields) (got {len(args)} positional argument(s))")
        try:
            return super().__call__(*args, **fields)
        except ValidationError as error:
            raise one_line_error(error, cls.__name__, cls) from None


class StrictModel(BaseModel, metaclass=_OneLineConstruction):
    """A frozen model that refuses unknown fields; built directly, a bad field is a one-line ConfigError."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class FieldProblem(ValueError):
    """A model validator's complaint about one of its fields (``field``: a dotted path inside the model).

    Its text is ``field: message``, so that pydantic's own report names the
    field too; :func:`one_line_error` puts ``field`` on the path instead.
    """

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


def section_model(annotation: object) -> type[BaseModel] | None:
    """The pydantic model of a section's annotation (``PushConfig | None`` → PushConfig), else None."""
    candidates = typing.get_args(annotation) or (annotation,)
    for candidate in candidates:
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            return candidate
    return None


def _model_at(model: type[BaseModel] | None, loc: tuple[int | str, ...]) -> type[BaseModel] | None:
    """The model that holds the field at ``loc`` (``("push", "duraton_s")`` → PushConfig)."""
    for part in loc[:-1]:
        if model is None:
            return None
        if isinstance(part, str):
            info = model.model_fields.get(part)
            model = section_model(info.annotation) if info is not None else None
    return model


def _problem_text(problem: typing.Mapping[str, typing.Any], model: type[BaseModel] | None) -> str:
    """One validation problem as ``field.path: message (got value)``, the value quoted short."""
    loc = tuple(problem["loc"])
    found = problem.get("ctx", {}).get("error")
    path = [clip(str(p)) for p in loc] + ([found.field] if isinstance(found, FieldProblem) else [])
    field = ".".join(path) or "(top level)"
    message = found.message if isinstance(found, FieldProblem) else problem["msg"].removeprefix("Value error, ")
    got = problem.get("input")
    got_text = "" if isinstance(got, dict) or isinstance(found, FieldProblem) else f" (got {quote(got)})"
    if problem["type"] == "extra_forbidden":
        holder = _model_at(model, loc)
        message = "unknown field" + (f"; fields here: {', '.join(holder.model_fields)}" if holder else "")
        got_text = ""
    elif isinstance(got, str) and quote(got) in message:
        got_text = ""  # the message quotes the value already
    return f"{field}: {message}{got_text}"


def one_line_error(error: ValidationError, source: str, model: type[BaseModel] | None = None,
                   every: bool = False) -> ConfigError:
    """The first validation problem (``every``: each of them, at most :data:`MAX_PROBLEMS`) as
    ``source: field.path: message (got value)``, problems joined by ``;``.

    An unknown field is reported before anything else (a misspelt field also
    leaves the right one missing: the typo is the news); with ``model`` given,
    the message lists the fields it has. A value is quoted short (:func:`quote`).
    """
    problems = sorted(error.errors(), key=lambda e: e["type"] != "extra_forbidden")
    shown = problems[:MAX_PROBLEMS] if every else problems[:1]
    more = f"; … and {len(problems) - len(shown)} more" if every and len(problems) > len(shown) else ""
    return ConfigError(f"{source}: " + "; ".join(_problem_text(p, model) for p in shown) + more)


def load_yaml(path: Path, what: str = "scenario fields") -> dict:
    """Read a YAML mapping through :func:`poise.yaml_file.read_yaml`: its limits, one-line errors.

    ``what`` the mapping holds, for the error when the file holds something else ("robot spec fields").
    """
    path = Path(path)
    data = read_yaml(path)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{clip(str(path), 200)}: must be a mapping of {what}, not {type(data).__name__}")
    return data


def validate_section(model: type[BaseModel], fields: dict, source: str) -> BaseModel:
    """Validate one section (e.g. a push from a flag) with a one-line error naming ``source``."""
    try:
        return model.model_validate(fields)
    except ValidationError as error:
        raise one_line_error(error, source, model) from None
