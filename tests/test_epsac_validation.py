"""The EPSAC API refuses bad arguments with a ValueError naming the parameter (issue 12)."""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import pytest

from poise.epsac.controller import Epsac
from poise.epsac.disturbance import DisturbanceModel
from poise.epsac.model import LinearModel
from poise.epsac.validation import MAX_HORIZON
from poise.models.cart_table import cart_table_model


@pytest.fixture
def stable() -> LinearModel:
    """A first-order lag, pole 0.9."""
    return LinearModel.from_transfer_function([0.0, 0.1], [1.0, -0.9], 0.01)


def test_horizon_above_the_maximum_is_refused_quickly(stable: LinearModel) -> None:
    """n2 = 10⁶ is refused at once, naming n2 and its range; the maximum itself builds."""
    start = time.perf_counter()
    with pytest.raises(ValueError, match=rf"n2 must be an integer in \[1, {MAX_HORIZON}\]"):
        Epsac(stable, n2=10**6)
    assert time.perf_counter() - start < 1.0
    assert Epsac(stable, n2=MAX_HORIZON, nu=3).n2 == MAX_HORIZON


def test_unstable_plant_with_a_long_horizon_is_refused() -> None:
    """A pole at 2 over 200 samples (2^200) is refused naming the plant and the longest n2 it allows."""
    plant = LinearModel.from_transfer_function([0.0, 1.0], [1.0, -2.0], 0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow is computed before refusing
        with pytest.raises(ValueError, match=r"plant: .*n2 must be in \[1, 39\]"):
            Epsac(plant, n2=200, nu=3)
    assert math.isfinite(Epsac(plant, n2=20, nu=3).step(0.0, 1.0))


def test_overflowing_prediction_is_refused() -> None:
    """A stable but absurdly scaled plant whose G overflows to inf is refused, not a LinAlgError."""
    plant = LinearModel(a=np.array([[0.5]]), b=np.array([1e200]), c=np.array([1e200]), d=0.0, ts=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(ValueError, match="plant: its prediction .* overflows"):
            Epsac(plant)


def test_cart_table_zmp_with_its_unstable_zero_still_works() -> None:
    """The cart-table's ZMP output (an unstable zero, poles at 1) keeps working at n2 = 100."""
    mpc = Epsac(cart_table_model(0.5, 0.01), n1=0, n2=100, nu=10, robust=True, u_min=-50.0, u_max=50.0)
    assert math.isfinite(mpc.step(0.0, 0.05))


@pytest.mark.parametrize("name, value", [("u_min", math.inf), ("u_max", -math.inf), ("y_min", [math.inf] * 20),
                                         ("y_max", math.nan), ("u_min", [0.0, math.nan, 0.0])])
def test_nan_and_the_wrong_infinity_are_refused(stable: LinearModel, name: str, value: object) -> None:
    """NaN, a lower bound of +inf and an upper bound of −inf are refused, in the constructor and in step."""
    with pytest.raises(ValueError, match=f"{name} must be a number, or"):
        Epsac(stable, **{name: value})
    with pytest.raises(ValueError, match=f"{name} must be a number, or"):
        Epsac(stable).step(0.0, 1.0, **{name: value})


def test_infinite_bounds_mean_no_bound_everywhere(stable: LinearModel) -> None:
    """±inf on the open side is the same as None, given to the constructor or to step."""
    free = Epsac(stable).step(0.0, 1.0)
    assert Epsac(stable, u_min=-math.inf, u_max=[math.inf] * 3, y_max=math.inf).step(0.0, 1.0) == free
    assert Epsac(stable).step(0.0, 1.0, y_min=-math.inf, y_max=[math.inf] * 20) == free


@pytest.mark.parametrize("name, value", [
    ("plant", None), ("plant", "cart"), ("disturbance", "integrator"), ("n2", "20"), ("n2", True),
    ("alpha", "0.5"), ("alpha", None), ("weight", None), ("robust", "yes"), ("input_disturbance_hz", "5"),
    ("u_max", "big"), ("u_max", [1.0, 2.0]), ("y_min", [[0.0] * 20]),
])
def test_wrong_types_in_the_constructor_name_the_parameter(stable: LinearModel, name: str, value: object) -> None:
    """A string, None or a list of the wrong shape is a ValueError naming the parameter."""
    kwargs: dict[str, object] = {"plant": stable, name: value}
    with pytest.raises(ValueError, match=name):
        Epsac(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("name, call", [
    ("y_measured", lambda m: m.step("0", 1.0)), ("y_measured", lambda m: m.step(None, 1.0)),
    ("setpoint", lambda m: m.step(0.0, None)), ("setpoint", lambda m: m.step(0.0, "1")),
    ("state", lambda m: m.step(0.0, 1.0, state=[0.0, 0.0])), ("state", lambda m: m.step(0.0, 1.0, state="x")),
    ("y_max", lambda m: m.step(0.0, 1.0, y_max="x")), ("u", lambda m: m.reset("0")),
    ("hold_disturbance", lambda m: m.step(0.0, 1.0, hold_disturbance="yes")),
])
def test_wrong_types_in_step_name_the_argument(stable: LinearModel, name: str, call: object) -> None:
    """Per-call arguments of the wrong type or shape are a ValueError naming the argument."""
    with pytest.raises(ValueError, match=name):
        call(Epsac(stable))  # type: ignore[operator]


@pytest.mark.parametrize("name, build", [
    ("a", lambda: LinearModel.from_state_space("a", [1.0], [1.0], 0.0, 0.01)),
    ("b", lambda: LinearModel.from_state_space([[0, 1], [0, 0]], [1, 2, 3], [1, 0], 0.0, 0.01)),
    ("d", lambda: LinearModel.from_state_space([[0.0]], [1.0], [1.0], None, 0.01)),
    ("ts", lambda: LinearModel.from_transfer_function([0.0, 1.0], [1.0, -0.5], None)),
    ("ts", lambda: LinearModel.from_transfer_function([0.0, 1.0], [1.0, -0.5], "0.01")),
    ("num", lambda: LinearModel.from_transfer_function("ab", [1.0, -0.5], 0.01)),
    ("b", lambda: LinearModel(a=[[0.5]], b="x", c=[1.0], d=0.0, ts=0.01)),
    ("c", lambda: DisturbanceModel(c="x")),
    ("cutoff_hz", lambda: DisturbanceModel.lowpass("5", 0.01)),
])
def test_wrong_types_in_models_name_the_parameter(name: str, build: object) -> None:
    """The plant and disturbance constructors name the parameter of the wrong type or shape."""
    with pytest.raises(ValueError, match=rf"\b{name}\b"):
        build()  # type: ignore[operator]


@pytest.mark.parametrize("name, call", [
    ("n2", lambda m: Epsac(m, n2=[1] * 10**6)),
    ("u_min", lambda m: Epsac(m, u_min=[math.nan] * 10**6)),
    ("setpoint", lambda m: Epsac(m).step(0.0, [[1.0], 2.0] * 10**6)),
    ("y_measured", lambda m: Epsac(m).step([1.0] * 10**6, 0.0)),
    ("num", lambda m: LinearModel.from_transfer_function("x" * 10**6, [1.0, -0.5], 0.01)),
])
def test_a_huge_value_is_quoted_short(stable: LinearModel, name: str, call: object) -> None:
    """A million-entry list or string in the wrong place is named with at most 80 characters of it (the whole
    repr, megabytes, was the message before)."""
    with pytest.raises(ValueError, match=rf"^{name}\b") as error:
        call(stable)  # type: ignore[operator]
    assert len(str(error.value)) < 200


def test_a_match_error_of_the_wrong_shape_is_named(stable: LinearModel) -> None:
    """``match_error`` is checked by its own name (the message said ``error``, matched_weight's parameter)."""
    with pytest.raises(ValueError, match=r"^match_error must have shape \(20,\); got shape \(2,\)"):
        Epsac(stable, robust=0.5, robust_via="penalty", match_error=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"^match_error must be finite"):
        Epsac(stable, robust=0.5, robust_via="penalty", match_error=[math.nan] * 20)


@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, "2"])
def test_a_release_rate_that_is_no_frequency_is_named(stable: LinearModel, value: object) -> None:
    """input_disturbance_release_hz takes a finite frequency > 0 Hz; anything else is a ValueError naming it."""
    with pytest.raises(ValueError, match="input_disturbance_release_hz"):
        Epsac(stable, input_disturbance_hz=0.5, input_disturbance_release_hz=value)  # type: ignore[arg-type]


def test_a_release_without_an_estimate_to_release_is_refused(stable: LinearModel) -> None:
    """A release rate with no input-disturbance estimate would do nothing: refused, naming both parameters."""
    with pytest.raises(ValueError, match="input_disturbance_release_hz needs input_disturbance_hz"):
        Epsac(stable, input_disturbance_release_hz=1.0)
