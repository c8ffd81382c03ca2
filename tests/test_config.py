"""Tests of poise.config: scenarios, flags and one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from poise.config import PushConfig, build_scenario, parse_ball_flag, parse_push_flag
from poise.errors import ConfigError
from poise.validation import load_yaml, validate_section


def test_push_flag_contract() -> None:
    """--push PEAK_N,DURATION_S[,shape=…][,body=…][,at=…][,direction=…] maps onto the push fields."""
    fields = parse_push_flag("180,0.1,shape=constant,body=pelvis,at=2,direction=90")
    push = PushConfig.model_validate(fields)
    assert (push.peak_n, push.duration_s, push.shape, push.body, push.at_s, push.direction_deg) == (
        180.0, 0.1, "constant", "pelvis", 2.0, 90.0)


def test_half_sine_impulse() -> None:
    """A 180 N, 0.1 s half sine carries 2·180·0.1/π ≈ 11.46 N·s."""
    assert PushConfig(peak_n=180, duration_s=0.1).impulse_ns == pytest.approx(11.459, abs=1e-3)


def test_ball_flag_contract() -> None:
    """--ball MASS_KG,SPEED_M_S[,at=…][,direction=…][,body=…]."""
    assert parse_ball_flag("2,5,at=1.5,direction=180") == {"mass_kg": "2", "speed_m_s": "5", "at_s": "1.5",
                                                             "direction_deg": "180"}


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"duration_s": -1}, "scenario: duration_s: Input should be greater than 0"),
        ({"push": {"peak_n": 0, "duration_s": 0.1}}, "scenario: push.peak_n: Input should be greater than 0"),
        ({"controller": "nope"}, "scenario: controller: unknown controller 'nope'; available: open-loop"),
        ({"robot": "asimo"}, "scenario: robot: unknown robot 'asimo'; available: coman"),
        ({"bogus": 1}, "scenario: bogus: unknown field"),
        ({"physics_dt_s": 0.002, "control_dt_s": 0.005}, "whole multiple"),
        ({"push": {"peak_n": 10, "duration_s": 0.1, "shape": "constant", "ramp_s": 0.06}}, "ramp_s"),
    ],
)
def test_invalid_scenarios_name_the_field(fields: dict, message: str) -> None:
    """Every invalid field gets one line that names it."""
    with pytest.raises(ConfigError) as error:
        build_scenario(fields, "scenario")
    assert message in str(error.value)
    assert "\n" not in str(error.value)


@pytest.mark.parametrize("text", ["abc", "1", "1,2,color=red", "peak=1,2"])
def test_malformed_push_flags(text: str) -> None:
    """A malformed --push is a ConfigError naming the flag."""
    with pytest.raises(ConfigError, match="--push"):
        parse_push_flag(text)


def test_malformed_yaml_is_one_line(tmp_path: Path) -> None:
    """Broken YAML, a non-mapping and a missing file each give one line naming the file."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("push: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML at line"):
        load_yaml(bad)
    listing = tmp_path / "list.yaml"
    listing.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="must be a mapping"):
        load_yaml(listing)
    with pytest.raises(ConfigError, match="cannot read"):
        load_yaml(tmp_path / "missing.yaml")


@pytest.mark.parametrize("fields", [
    {"duration_s": True},
    {"seed": True},
    {"robust_strength": False},
    {"push": {"peak_n": True, "duration_s": 0.1}},
    {"ball": {"mass_kg": 1, "speed_m_s": True}},
    {"sensors": {"delay_s": True}},
    {"mismatch": {"mass_scale": True}},
    {"push": {"peak_n": 50, "duration_s": 0.1, "shape": "profile", "profile": [[0, False], [0.1, True]]}},
])
def test_booleans_are_not_numbers(fields: dict) -> None:
    """``true`` where a number is expected is refused (pydantic would read it as 1)."""
    with pytest.raises(ConfigError, match=r"Input should be a valid (number|integer) \(got (True|False)\)"):
        build_scenario(fields, "scenario")


@pytest.mark.parametrize(("fields", "field"), [
    ({"sensor_fault": {"kind": "spike", "magnitude": float("inf")}}, "sensor_fault.magnitude"),
    ({"sensor_fault": {"kind": "spike", "magnitude": float("nan")}}, "sensor_fault.magnitude"),
    ({"push": {"peak_n": 50, "duration_s": 0.1, "shape": "profile",
               "profile": [[0, 0], [float("nan"), 1], [0.1, 0]]}}, "push.profile.1.0"),
    ({"push": {"peak_n": "inf", "duration_s": 0.1}}, "push.peak_n"),
])
def test_non_finite_numbers_are_refused(fields: dict, field: str) -> None:
    """NaN and infinities are refused even where a field has no range (they would reach the simulation)."""
    with pytest.raises(ConfigError, match=rf"scenario: {field}: Input should be a finite number"):
        build_scenario(fields, "scenario")


def test_numbers_may_be_written_as_text() -> None:
    """Text that spells a number is that number (a flag's values are text), text that does not is refused."""
    assert build_scenario({"duration_s": "2.5", "seed": "3"}, "s").duration_s == 2.5
    with pytest.raises(ConfigError, match="duration_s: Input should be a valid number"):
        build_scenario({"duration_s": "long"}, "s")


def test_a_run_holds_at_least_one_control_period() -> None:
    """A duration shorter than control_dt_s is refused naming the field and the range; one period is a run."""
    with pytest.raises(ConfigError) as error:
        build_scenario({"duration_s": 0.001}, "scenario")
    assert str(error.value) == ("scenario: duration_s: must hold at least one control period: in [0.005, 600] s"
                                " with control_dt_s = 0.005 s (got 0.001)")
    assert build_scenario({"duration_s": 0.005}, "scenario").duration_s == 0.005
    with pytest.raises(ConfigError, match="duration_s: must hold at least one control period"):
        build_scenario({"duration_s": math.nextafter(0.005, 0.0)}, "scenario")  # one ulp short


@pytest.mark.parametrize(("section", "fields", "bounds"), [
    ("push", {"peak_n": 50, "duration_s": 0.1, "at_s": 2.0}, "[0, 2)"),
    ("push", {"peak_n": 50, "duration_s": 0.1, "at_s": 30.0}, "[0, 2)"),
    ("ball", {"mass_kg": 1, "speed_m_s": 3, "at_s": 2.5}, "[0.1, 2)"),
    ("sensor_fault", {"at_s": 2.0}, "[0, 2)"),
])
def test_disturbances_must_start_inside_the_run(section: str, fields: dict, bounds: str) -> None:
    """A push, ball or sensor fault at or after the end of the run is refused naming its at_s and the range."""
    with pytest.raises(ConfigError) as error:
        build_scenario({"duration_s": 2.0, section: fields}, "scenario")
    assert str(error.value).startswith(f"scenario: {section}.at_s: must be before the run ends: in {bounds} s")
    assert build_scenario({"duration_s": 2.0, section: {**fields, "at_s": 1.9}}, "scenario") is not None


def test_a_typo_inside_a_section_names_the_unknown_field() -> None:
    """``duraton_s`` is reported as unknown (with the fields there are), not ``duration_s`` as missing."""
    with pytest.raises(ConfigError) as error:
        build_scenario({"push": {"peak_n": 50, "duraton_s": 0.1}}, "scenario")
    assert str(error.value).startswith("scenario: push.duraton_s: unknown field; fields here: peak_n, duration_s,")


def test_empty_body_names_are_refused() -> None:
    """``body=`` (empty) no longer silently means the default push point."""
    for section, fields in (("push", {"peak_n": 50, "duration_s": 0.1}), ("ball", {"mass_kg": 1, "speed_m_s": 3})):
        with pytest.raises(ConfigError, match=rf"{section}.body: String should have at least 1 character"):
            build_scenario({section: {**fields, "body": ""}}, "scenario")


def test_flag_options_given_twice_are_refused() -> None:
    """``at=1,at=2`` is ambiguous: refused naming the option."""
    with pytest.raises(ConfigError, match="--push: option 'at' given twice"):
        parse_push_flag("50,0.1,at=1,at=2")


def test_seeds_fit_an_sqlite_integer() -> None:
    """A seed beyond 2⁶³ − 1 is refused here rather than by the sweep's database."""
    with pytest.raises(ConfigError, match="seed: Input should be less than or equal to 9223372036854775807"):
        build_scenario({"seed": 2**63}, "scenario")


def test_long_values_are_quoted_short() -> None:
    """A megabyte controller name or body is quoted in a few dozen characters."""
    with pytest.raises(ConfigError) as error:
        build_scenario({"controller": "c" * 1_000_000}, "scenario")
    assert "unknown controller 'ccc" in str(error.value) and len(str(error.value)) < 300
    with pytest.raises(ConfigError) as error:
        build_scenario({"description": [["x"] * 1000] * 1000}, "scenario")
    assert len(str(error.value)) < 300


@pytest.mark.parametrize(("push", "message"), [
    ({"shape": "constant", "ramp_s": 0.06}, "--push: ramp_s: must be at most half of duration_s: in [0, 0.05] s (got 0.06)"),
    ({"shape": "profile"}, "--push: profile: must list at least two [τ, fraction] points"),
    ({"profile": [[0, 0], [0.1, 1]]}, "--push: profile: is only used with shape 'profile'"),
])
def test_push_shape_problems_name_their_field(push: dict, message: str) -> None:
    """A push's shape checks name ramp_s or profile (not '(top level)'), with the range that depends on duration_s."""
    with pytest.raises(ConfigError) as error:
        validate_section(PushConfig, {"peak_n": 50, "duration_s": 0.1, **push}, "--push")
    assert str(error.value).startswith(message)


def test_a_value_in_the_range_text_is_still_quoted() -> None:
    """``radius_m: 0`` against a bound of 0.005 still shows the value given."""
    with pytest.raises(ConfigError, match=r"radius_m: Input should be greater than 0.005 \(got 0\)"):
        build_scenario({"ball": {"mass_kg": 1, "speed_m_s": 3, "radius_m": 0}}, "scenario")
