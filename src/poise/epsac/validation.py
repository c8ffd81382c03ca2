"""Argument checks shared by the EPSAC core: each raises ``ValueError`` naming
the parameter and the range it accepts (also for a wrong type: a string, None
or a nested list where a number is required)."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from poise.errors import quote

#: The longest prediction horizon N2 (samples) a controller accepts. The
#: constructor builds N2 × N2 matrices (the set-point trajectory's effect on
#: the reference), so its time and memory grow as N2²: 2,000 samples (20 s at
#: 100 Hz, far beyond any balance horizon) is 32 MB and a fraction of a second,
#: 10⁶ would be 8 TB.
MAX_HORIZON = 2000


def as_float_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    """``value`` as a float array; a string, None or a ragged list is refused, naming ``name``."""
    if value is None or isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be a number or an array of numbers; got {quote(value)}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or an array of numbers; got {quote(value)}") from None


def as_shape(name: str, value: ArrayLike, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """``value`` reshaped to ``shape`` (e.g. (n,) from (n,), (n, 1) or (1, n)); another size is refused, naming ``name``."""
    array = as_float_array(name, value)
    if array.size != math.prod(shape):
        raise ValueError(f"{name} must have shape {shape}; got shape {array.shape}")
    return array.reshape(shape)


def require_real(name: str, value: float) -> float:
    """A real scalar (int, float or NumPy scalar, not bool) as a float; NaN and ±inf pass (check separately)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number; got {quote(value)}")
    return float(value)


def require_finite(name: str, value: ArrayLike) -> None:
    """Reject NaN or infinite entries (and non-numbers)."""
    if not np.isfinite(as_float_array(name, value)).all():
        raise ValueError(f"{name} must be finite (no NaN or inf); got {quote(value)}")


def require_positive(name: str, value: float) -> None:
    """Reject values that are not finite and > 0 (and non-numbers)."""
    number = require_real(name, value)
    if not (np.isfinite(number) and number > 0):
        raise ValueError(f"{name} must be a finite number > 0; got {quote(value)}")


def require_int_range(name: str, value: int, low: int, high: int | None = None) -> None:
    """Reject integers outside [low, high] (high None: no upper limit), and non-integers (bool included)."""
    upper = "∞" if high is None else str(high)
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < low
            or (high is not None and value > high)):
        raise ValueError(f"{name} must be an integer in [{low}, {upper}]; got {quote(value)}")


def require_monic(name: str, coefficients: Sequence[float]) -> NDArray[np.float64]:
    """A polynomial in q⁻¹ given as [1, c_1, c_2, …]: non-empty, finite, leading 1."""
    poly = as_float_array(name, coefficients)
    if poly.ndim != 1 or poly.size == 0:
        raise ValueError(f"{name} must be a non-empty sequence [1, c1, c2, ...]; got {quote(coefficients)}")
    require_finite(name, poly)
    if poly[0] != 1.0:
        raise ValueError(f"{name} must be monic: {name}[0] must be 1; got {quote(poly[0])}")
    return poly
