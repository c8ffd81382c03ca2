"""Fuzz tests (hypothesis) of the scenario schema and the command-line flag parsers.

Every input drawn here is bad by construction; the property is the project's
promise for bad input: exit status 2, exactly one line on stderr, nothing
written in the --out folder. ``poise.cli.main`` runs in this process and
every failure is a validation failure, so no simulation ever starts.
"""

from __future__ import annotations

import contextlib
import io
import math
import tempfile
import typing
from pathlib import Path

import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import BaseModel

from poise.cli import main
from poise.config import Scenario
from poise.validation import section_model

#: A valid scenario with every section present, for the mutations to spoil.
BASE = {"duration_s": 2.0, "controller": "zmp",
        "push": {"peak_n": 50.0, "duration_s": 0.1, "at_s": 0.5},
        "ball": {"mass_kg": 1.0, "speed_m_s": 3.0, "at_s": 1.0},
        "sensor_fault": {"at_s": 0.5}}
FUZZ = settings(deadline=None)  # the examples: the profile's (100, or 1000 with HYPOTHESIS_PROFILE=explore)


def _poise(*argv: str) -> tuple[int, str]:
    """`poise ARGV` in this process: exit status and stderr."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = main(list(argv))
        except SystemExit as exit_:  # argparse's own refusals
            status = int(exit_.code or 0)
    return status, err.getvalue()


def _refused(*argv: str, out: Path) -> None:
    """Assert the promise for bad input: exit 2, one line on stderr, nothing at ``out``."""
    status, err = _poise(*argv, "--out", str(out))
    assert status == 2, (argv, err)
    assert len(err.splitlines()) == 1 and err.endswith("\n"), (argv, err)
    assert not out.exists(), argv


def _holds_a_number(annotation: object) -> bool:
    """Whether a field's annotation is a number, or an optional one (``Real | None``)."""
    options = typing.get_args(annotation) if typing.get_origin(annotation) is typing.Union else (annotation,)
    return any((typing.get_args(a)[0] if typing.get_origin(a) is typing.Annotated else a) in (float, int)
               for a in options)


def _number_paths() -> dict[str, tuple[type[BaseModel], str]]:
    """Every numeric field of the scenario: dotted path → (its model, its name)."""
    paths: dict[str, tuple[type[BaseModel], str]] = {}
    for name, info in Scenario.model_fields.items():
        section = section_model(info.annotation)
        for model, field, path in ([(section, f, f"{name}.{f}") for f in section.model_fields] if section
                                   else [(Scenario, name, name)]):
            if _holds_a_number(model.model_fields[field].annotation):
                paths[path] = (model, field)
    return paths


NUMBER_PATHS = _number_paths()


def _is_number_text(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


#: Values no number field accepts: bools, NaN and infinities, text that is no number, containers.
NOT_A_NUMBER = st.one_of(
    st.booleans(),
    st.sampled_from([math.nan, math.inf, -math.inf]),
    st.text(max_size=12).filter(lambda t: not _is_number_text(t)),
    st.lists(st.integers(), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _out_of_range(model: type[BaseModel], field: str) -> st.SearchStrategy[float]:
    """Finite numbers (whole ones for an int field) outside a field's bounds (nothing if it has none)."""
    whole = model.model_fields[field].annotation is int
    choices = []
    for bound in model.model_fields[field].metadata:
        below = getattr(bound, "gt", None), getattr(bound, "ge", None)
        above = getattr(bound, "lt", None), getattr(bound, "le", None)
        for value, strict in ((below[0], False), (below[1], True)):
            if value is not None:
                choices.append(st.integers(max_value=value - strict) if whole else
                               st.floats(max_value=value, exclude_max=strict, allow_nan=False, allow_infinity=False))
        for value, strict in ((above[0], False), (above[1], True)):
            if value is not None:
                choices.append(st.integers(min_value=value + strict) if whole else
                               st.floats(min_value=value, exclude_min=strict, allow_nan=False, allow_infinity=False))
    return st.one_of(choices) if choices else st.nothing()


def _set(fields: dict, path: str, value: object) -> dict:
    head, _, tail = path.partition(".")
    spoilt = {k: dict(v) if isinstance(v, dict) else v for k, v in fields.items()}
    if tail:
        spoilt.setdefault(head, {})[tail] = value
    else:
        spoilt[head] = value
    return spoilt


@st.composite
def bad_scenarios(draw: st.DrawFn) -> dict:
    """BASE with one mutation that always makes it invalid."""
    kind = draw(st.sampled_from(["type", "range", "unknown key", "names", "section", "timing"]))
    if kind in ("type", "range"):
        path = draw(st.sampled_from(sorted(NUMBER_PATHS)))
        model, field = NUMBER_PATHS[path]
        if kind == "range" and not model.model_fields[field].metadata:
            kind = "type"
        value = draw(NOT_A_NUMBER if kind == "type" else _out_of_range(model, field))
        if field == "seed" and kind == "type":
            value = draw(st.one_of(NOT_A_NUMBER, st.floats(allow_nan=False).filter(lambda v: v != int(v) if
                                                                                 math.isfinite(v) else True)))
        return _set(BASE, path, value)
    if kind == "unknown key":
        where = draw(st.sampled_from(["", "push.", "ball.", "mismatch.", "sensors."]))
        known = set(Scenario.model_fields) | {f for m in (section_model(i.annotation) for i in
                                                          Scenario.model_fields.values()) if m for f in m.model_fields}
        key = draw(st.text(min_size=1, max_size=12).filter(lambda k: k not in known and k != "<<"))
        return _set(BASE, where + key, 1)
    if kind == "names":
        path = draw(st.sampled_from(["robot", "controller", "push.body", "ball.body"]))
        registered = {"coman", "g1", "open-loop", "zmp", "attitude", "integrated", "integrated-ni", "compliant", "dcm",
                      "lqr", "neck", "pelvis", "torso"}
        name = draw(st.one_of(st.just(""), st.text(min_size=1, max_size=20).filter(lambda n: n not in registered),
                              st.integers(), st.booleans()))
        return _set(BASE, path, name)
    if kind == "section":
        section = draw(st.sampled_from(["push", "ball", "mismatch", "sensors", "sensor_fault"]))
        return _set(BASE, section, draw(st.one_of(st.integers(), st.text(max_size=5), st.lists(st.integers(), max_size=2),
                                                   st.booleans())))
    late = draw(st.floats(min_value=2.0, max_value=1e6, allow_nan=False))  # at or after the end of a 2 s run
    if draw(st.booleans()):
        return _set(BASE, draw(st.sampled_from(["push.at_s", "ball.at_s", "sensor_fault.at_s"])), late)
    return _set(BASE, "duration_s", draw(st.floats(min_value=1e-9, max_value=0.005, exclude_max=True)))


@FUZZ
@given(bad_scenarios())
def test_bad_scenario_files_are_one_line_exit_2_and_write_nothing(fields: dict) -> None:
    """A scenario file with one bad field (type, range, name, section, timing, unknown key)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scenario.yaml"
        path.write_text(yaml.safe_dump(fields, allow_unicode=True))
        _refused("run", str(path), out=Path(tmp) / "out")


@FUZZ
@given(flag=st.sampled_from(["--push", "--ball"]), text=st.text(max_size=40))
def test_any_push_or_ball_text_is_one_line_exit_2(flag: str, text: str) -> None:
    """Any text for --push or --ball (with a run too short to hold a control period): refused on one line."""
    with tempfile.TemporaryDirectory() as tmp:
        _refused("run", flag, text, "--duration", "0.001", out=Path(tmp) / "out")


@FUZZ
@given(st.one_of(st.floats(max_value=0.005, exclude_max=True), st.floats(min_value=600, exclude_min=True),
                 st.text(max_size=8).filter(lambda t: not _is_number_text(t))))
def test_bad_durations_are_one_line_exit_2(duration: float | str) -> None:
    """--duration below one control period, above 600 s, not finite, or not a number."""
    with tempfile.TemporaryDirectory() as tmp:
        _refused("run", f"--duration={duration}", out=Path(tmp) / "out")


@FUZZ
@given(st.one_of(
    st.tuples(st.just("--workers"), st.integers(max_value=0)),
    st.tuples(st.just("--directions"), st.one_of(st.integers(max_value=0), st.integers(min_value=361))),
    st.tuples(st.just("--tolerance"), st.one_of(st.floats(max_value=0.01, exclude_max=True),
                                                st.floats(min_value=10, exclude_min=True))),
    st.tuples(st.just("--duration"), st.one_of(st.floats(max_value=0.01, exclude_max=True),
                                               st.floats(min_value=1, exclude_min=True))),
    st.tuples(st.sampled_from(["--controller", "--robot", "--body"]), st.sampled_from(["", " ", ",", "nope", "-x"]))))
def test_bad_capacity_flags_are_one_line_exit_2(flag_value: tuple[str, object]) -> None:
    """capacity's numeric flags out of range and bad names: refused before any run."""
    flag, value = flag_value
    with tempfile.TemporaryDirectory() as tmp:
        _refused("capacity", f"{flag}={value}", out=Path(tmp) / "out")


@FUZZ
@given(lo=st.one_of(NOT_A_NUMBER, st.floats(min_value=200, max_value=1e300)),
       hi=st.one_of(NOT_A_NUMBER, st.floats(min_value=-1e300, max_value=100)))
def test_bad_random_draws_in_a_sweep_file_are_one_line_exit_2(lo: object, hi: object) -> None:
    """A sweep file's uniform draw with a bound that is no finite number, or lo above hi."""
    sweep = {"controller": "zmp", "duration_s": 1.0, "push": {"peak_n": 50.0, "duration_s": 0.1, "at_s": 0.5},
             "random": {"draws": 2, "parameters": {"push.peak_n": {"lo": lo, "hi": hi}}}}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sweep.yaml"
        path.write_text(yaml.safe_dump(sweep, allow_unicode=True))
        _refused("sweep", str(path), out=Path(tmp) / "out")


#: Characters that make YAML structure (flow collections, anchors, aliases, tags, keys), and some others.
YAML_ALPHABET = st.one_of(st.sampled_from(list("{}[],:&*!-?|>#'\"\\ \n\t.%@`") + ["push:", "seed: ", "<<:", "---"]),
                          st.characters())


@FUZZ
@given(st.one_of(st.lists(YAML_ALPHABET, max_size=60).map(lambda parts: "".join(parts).encode()),
                 st.binary(max_size=60)))
def test_any_file_is_a_scenario_or_one_line_error(content: bytes) -> None:
    """Any file content (YAML-like text, random bytes) is read into a Scenario, or refused with one ConfigError line."""
    from poise.config import build_scenario
    from poise.validation import load_yaml
    from poise.errors import MESSAGE_CHARS, ConfigError

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "scenario.yaml"
        path.write_bytes(content)
        try:
            build_scenario(load_yaml(path), str(path))
        except ConfigError as error:
            assert "\n" not in str(error) and len(str(error)) <= MESSAGE_CHARS


def test_every_numeric_field_is_fuzzed() -> None:
    """The mutations reach every number of the schema (a new field is fuzzed without editing this file)."""
    assert {"duration_s", "seed", "robust_strength", "push.peak_n", "ball.radius_m", "sensor_fault.magnitude",
            "mismatch.mass_scale", "sensors.delay_s"} <= set(NUMBER_PATHS)
    assert "push.profile" not in NUMBER_PATHS and "push.shape" not in NUMBER_PATHS
