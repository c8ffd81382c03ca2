"""Validated input: what every pydantic model of poise shares.

Numbers are :data:`Real` (finite, and never a bool: ``duration_s: true`` is
refused) or :data:`Whole`; models derive from :class:`StrictModel` (frozen,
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

from pydantic import AllowInfNan, BaseModel, BeforeValidator, ConfigDict, Strict, ValidationError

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


class _OneLineConstruction(type(BaseModel)):  # pydantic's model metaclass
    """Models built by calling the class (``Scenario(duration_s=-1)``) report a bad field as
    :func:`one_line_error` does, a :class:`~poise.errors.ConfigError`. Validation from data
    (``model_validate``, nested sections) does not pass through here and keeps pydantic's error."""

    def __call__(cls, *args: object, **fields: object) -> BaseModel:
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


def one_line_error(error: ValidationError, source: str, model: type[BaseModel] | None = None) -> ConfigError:
    """The first validation problem as ``source: field.path: message (got value)``.

    An unknown field is reported before anything else (a misspelt field also
    leaves the right one missing: the typo is the news); with ``model`` given,
    the message lists the fields it has. A value is quoted short (:func:`quote`).
    """
    first = min(error.errors(), key=lambda e: e["type"] != "extra_forbidden")
    loc = tuple(first["loc"])
    problem = first.get("ctx", {}).get("error")
    path = [clip(str(p)) for p in loc] + ([problem.field] if isinstance(problem, FieldProblem) else [])
    field = ".".join(path) or "(top level)"
    message = problem.message if isinstance(problem, FieldProblem) else first["msg"].removeprefix("Value error, ")
    got = first.get("input")
    got_text = "" if isinstance(got, dict) or isinstance(problem, FieldProblem) else f" (got {quote(got)})"
    if first["type"] == "extra_forbidden":
        holder = _model_at(model, loc)
        message = "unknown field" + (f"; fields here: {', '.join(holder.model_fields)}" if holder else "")
        got_text = ""
    elif isinstance(got, str) and quote(got) in message:
        got_text = ""  # the message quotes the value already
    return ConfigError(f"{source}: {field}: {message}{got_text}")


def load_yaml(path: Path) -> dict:
    """Read a YAML mapping through :func:`poise.yaml_file.read_yaml`: its limits, one-line errors."""
    path = Path(path)
    data = read_yaml(path)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{clip(str(path), 200)}: must be a mapping of scenario fields, not {type(data).__name__}")
    return data


def validate_section(model: type[BaseModel], fields: dict, source: str) -> BaseModel:
    """Validate one section (e.g. a push from a flag) with a one-line error naming ``source``."""
    try:
        return model.model_validate(fields)
    except ValidationError as error:
        raise one_line_error(error, source, model) from None
