"""EPSAC: Extended Prediction Self-Adaptive Control, with the robust SVD extension.

Each sample t the controller

1. compares the measurement with its model: n(t) = y(t) − (C x(t) + D u(t−1))
   (the measurement is taken before the new input acts, so the model output
   it is compared with uses the input still in force);
2. predicts Y = Ȳ + G·U over k = N1 … N2 (:mod:`poise.epsac.predictor`);
3. builds the reference r(t+k|t) = α·r(t+k−1|t) + (1−α)·w(t+k), r(t|t) = y(t)
   (or, in part, C x(t): ``reference_from_state``);
4. minimises J = Σ (r − y)² + λ Σ δu² over the Nu moves, in closed form
   U* = (GᵀG + λI)⁻¹ Gᵀ (R − Ȳ) when no bound is active, else as a QP
   (:mod:`poise.epsac.qp`);
5. applies u(t) = u(t−1) + U*(1) and advances its model.

Steps 1–4 are linear in the sample's data until a bound is active: they are
folded into matrices once, when the controller is built
(:mod:`poise.epsac.linear_maps`), and a sample is a few products with them.
On arrays this small a NumPy call's overhead (0.3–1 µs) is the whole cost,
so a step makes few: ``ndarray.dot`` rather than ``@`` (the same BLAS call,
the same bits, half the overhead), ``np.count_nonzero`` of a comparison
rather than ``any``/``all`` (no Python-level reduction wrapper), and z is
built from a list.

The internal model is an independent (parallel) model driven by the applied
inputs. A caller that measures the plant's state can pass it to :meth:`Epsac.step`
(``state=``): the model is then realigned to it before predicting, which is
how poise's balance controllers use their IMU and CoM estimates.

Realigned to a measured state, a model without feedthrough explains its
output exactly (n(t) = y − C x = 0), so the output disturbance model sees
nothing of a force that keeps acting on the plant. With
``input_disturbance_hz`` set, the controller also estimates such a force as
an input disturbance d: the part of the state's change the applied input does
not explain,

.. math::

    d_{raw}(t) = \\frac{B^T\\,(x(t) - A\\,x(t-1) - B\\,u(t-1))}{B^T B},
    \\qquad \\hat d \\leftarrow \\hat d + (1 - a)(d_{raw} - \\hat d),
    \\quad a = e^{-2\\pi f_d T_s},

and predicts it held over the horizon, acting on the state like the input
but not through the feedthrough: Ȳ gains (g_k − D)·d̂. The optimum then
cancels a lasting d̂ (u → −d̂), the integral action the realignment removed.
With ``input_disturbance_release_hz`` f_r as well, a step that takes d̂
toward zero, (d_raw − d̂)·d̂ < 0 (one that crosses zero too), uses
a = e^{−2π f_r T_s} instead: a
disturbance that has ended (a short push) is forgotten at f_r while a new
one is learned at f_d, so the loop does not go on cancelling a force that
is no longer there.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from poise.errors import quote

from poise.epsac.design import RobustVia, design_of
from poise.epsac.disturbance import DisturbanceModel
from poise.epsac.linear_maps import EpsacStep
from poise.epsac.model import LinearModel
from poise.epsac.qp import HorizonQP, QpStatus
from poise.epsac.validation import (
    MAX_HORIZON,
    as_float_array,
    as_shape,
    require_finite,
    require_int_range,
    require_real,
)

FloatArray = NDArray[np.float64]

#: The largest growth ρ(A)^N2 of the plant's free response over the horizon
#: (ρ the spectral radius of A_d) a controller accepts. Beyond it the
#: prediction's entries span more than 12 of float64's 16 digits, so the
#: optimum is lost to rounding (or overflows to inf/NaN). An integrator or a
#: pendulum's e^{ωTs} ≈ 1.02 over 100 samples grows by 1 or 7; a pole at 2
#: reaches the limit at N2 = 40.
MAX_GROWTH = 1e12

def _bound_vector(name: str, value: ArrayLike | None, size: int, default: float) -> FloatArray | float:
    """A bound given as None (no bound), a scalar, or one value per row (a scalar stays a float).

    ``default`` is the side's "no bound", −inf for a lower bound and +inf for an
    upper one: that infinity is accepted anywhere (the entry is unbounded, the
    same as None), the opposite one (a lower bound of +inf, an upper of −inf:
    no value meets it) and NaN are refused.
    """
    if value is None:
        return np.full(size, default)
    if isinstance(value, (float, int)) and not isinstance(value, bool):
        vector = np.float64(value)
    else:
        vector = as_float_array(name, value)
    if np.isnan(vector).any() or (vector == -default).any():
        raise ValueError(f"{name} must be a number, or {default:+} for no bound (NaN and {-default:+} are refused); "
                         f"got {quote(value)}")
    if vector.ndim == 0:
        return float(vector)
    if vector.shape != (size,):
        raise ValueError(f"{name} must be a scalar or have {size} entries; got shape {vector.shape}")
    return vector


def _check_order(low_name: str, low: FloatArray, high: FloatArray) -> None:
    if np.any(low > high):
        raise ValueError(f"{low_name} must be <= its upper bound at every step; got {low} > {high}")


def _require_share(share: float) -> float:
    """``reference_from_state`` as a float in [0, 1], or a ValueError naming it."""
    if not (0.0 <= require_real("reference_from_state", share) <= 1.0):
        raise ValueError(f"reference_from_state must be in [0, 1]; got {quote(share)}")
    return float(share)


def _require_frequency(name: str, hz: float) -> None:
    """Refuse a cut-off that is not a finite frequency > 0 Hz, naming it."""
    if not (math.isfinite(require_real(name, hz)) and hz > 0):
        raise ValueError(f"{name} must be None or a finite frequency > 0 Hz; got {quote(hz)}")


def _lowpass_gain(hz: float, ts: float) -> float:
    """1 − a, a = e^{−2π f T_s}: the share of a new sample a first-order low-pass at f (Hz) takes each period."""
    return 1.0 - math.exp(-2.0 * math.pi * hz * ts)


def _require_bounded_growth(plant: LinearModel, n2: int) -> None:
    """Refuse a plant whose free response grows by more than :data:`MAX_GROWTH` over N2 samples.

    The growth is ρ(A_d)^N2, ρ the spectral radius: an unstable pole is
    accepted as long as the horizon is short enough for it (unstable zeros,
    such as the cart-table's ZMP output has, do not count).
    """
    radius = float(np.abs(np.linalg.eigvals(plant.a)).max(initial=0.0))
    if radius > 1.0 and n2 * math.log10(radius) > math.log10(MAX_GROWTH):
        longest = int(math.log10(MAX_GROWTH) / math.log10(radius))
        raise ValueError(
            f"plant: its largest pole |p| = {radius:.6g} grows by |p|^n2 = 10^{n2 * math.log10(radius):.0f} over "
            f"n2 = {n2} samples, beyond {MAX_GROWTH:.0e} (the prediction would be ill-conditioned or overflow): "
            f"n2 must be in [1, {longest}] for this plant, or stabilise it first"
        )


class Epsac:
    """Robust EPSAC for one SISO plant.

    Args:
        plant: the discrete model.
        n1: first prediction step N1 ≥ 0 (0 puts the current output, which a
            plant with feedthrough already changes, into the cost and bounds).
        n2: last prediction step N2 ≥ max(N1, 1).
        nu: control horizon, 1 ≤ Nu ≤ N2 − N1 + 1.
        disturbance: the C/D model of the mismatch (default: integrator).
        alpha: reference smoothing α ∈ [0, 1): 0 jumps to the set point, larger is slower.
        reference_from_state: where the reference starts, the share s ∈ [0, 1] of
            r(t|t) = (1 − s)·y(t) + s·C x(t): 0, the measured y(t)
            (reference/epsac.md); 1, the output of the (realigned) state alone,
            C x(t), without the feedthrough of the input still in force. Realigned to a state
            whose output is the measurement, the two differ by D·u(t−1) alone (feedthrough only).
            With N1 = 0 the row k = 0 then compares the current output, C x(t) +
            D u(t), with its reference: from y(t) = C x(t) + D u(t−1) that row (and
            the rows α carries it into) holds the output where the last input put
            it, a move penalty in disguise, and u(t) keeps part of u(t−1); from
            C x(t) it does not. Measured on the ZMP loop (cart-table at 0.5 m,
            N2 = 100, Nu = 10, α = 0.9, λ = 0): with s = 0 u(t) carries 0.69 of
            u(t−1) (a 13.5 ms lag) and the closed loop has a slow pole at
            −3.4 s⁻¹; with s = 1 none of it, and its poles are −5.1 ± 2.4j s⁻¹;
            in between u(t) carries 0.69·(1 − s) of it.
        weight: move penalty λ ≥ 0 (the paper uses 0).
        robust: the SVD extension's strength in [0, 1]; True is 1, False is 0.
        robust_via: how the strength acts: ``"svd"`` (the extension, G_c replaces
            G) or ``"penalty"`` (the nominal G with the move penalty that gives the
            loop the robust loop's first move, :func:`poise.epsac.gain.matched_weight`;
            ``weight`` then becomes that penalty).
        match_error: with ``robust_via="penalty"``, R − Ȳ per unit of output error
            over the rows, the first move matched on (default: a set-point step
            through α, 1 − α^k); a caller that builds its own reference trajectory
            gives that reference's.
        u_min, u_max: input bounds (scalar or one per move), None for none.
        y_min, y_max: output bounds (scalar or one per row k = N1 … N2), None for
            none. They constrain the nominal prediction Ȳ + G·U (see ``y_model``).
            In every bound (here and in :meth:`step`) −inf as a lower and +inf
            as an upper entry mean "no bound" on that entry, as None does; NaN
            and the opposite infinity are refused.
        input_disturbance_hz: cut-off (Hz) of the input-disturbance estimate d̂
            made from the realigned states (see the module docstring); None for
            none. It needs ``state=`` at every step.
        input_disturbance_release_hz: cut-off (Hz) of the steps that take d̂
            toward zero (see the module docstring); None: ``input_disturbance_hz``
            both ways. Needs ``input_disturbance_hz``.

    Raises:
        ValueError: naming the parameter and its accepted range, for a value
            out of range or of the wrong type (a string, None for a number, a
            list of the wrong shape); for n2 above :data:`MAX_HORIZON`; for a
            plant whose free response grows by more than :data:`MAX_GROWTH`
            over the horizon or whose prediction overflows.
    """

    def __init__(
        self,
        plant: LinearModel,
        n1: int = 1,
        n2: int = 20,
        nu: int = 3,
        disturbance: DisturbanceModel | None = None,
        alpha: float = 0.0,
        weight: float = 0.0,
        robust: bool | float = False,
        robust_via: RobustVia = "svd",
        match_error: ArrayLike | None = None,
        u_min: ArrayLike | None = None,
        u_max: ArrayLike | None = None,
        y_min: ArrayLike | None = None,
        y_max: ArrayLike | None = None,
        input_disturbance_hz: float | None = None,
        reference_from_state: float = 0.0,
        input_disturbance_release_hz: float | None = None,
    ) -> None:
        if not isinstance(plant, LinearModel):
            raise ValueError(f"plant must be a LinearModel; got {quote(plant)}")
        if disturbance is not None and not isinstance(disturbance, DisturbanceModel):
            raise ValueError(f"disturbance must be None or a DisturbanceModel; got {quote(disturbance)}")
        require_int_range("n1", n1, 0, MAX_HORIZON)
        require_int_range("n2", n2, max(n1, 1), MAX_HORIZON)
        require_int_range("nu", nu, 1, n2 - n1 + 1)
        if not (0.0 <= require_real("alpha", alpha) < 1.0):
            raise ValueError(f"alpha must be in [0, 1); got {quote(alpha)}")
        if not (math.isfinite(require_real("weight", weight)) and weight >= 0.0):
            raise ValueError(f"weight must be finite and >= 0; got {quote(weight)}")
        strength = float(robust) if isinstance(robust, bool) else require_real("robust", robust)
        if not (0.0 <= strength <= 1.0):
            raise ValueError(f"robust must be a bool or a strength in [0, 1]; got {quote(robust)}")
        if robust_via not in ("svd", "penalty"):
            raise ValueError(f"robust_via must be 'svd' or 'penalty'; got {quote(robust_via)}")
        _require_share(reference_from_state)
        if input_disturbance_hz is not None:
            _require_frequency("input_disturbance_hz", input_disturbance_hz)
        if input_disturbance_release_hz is not None:
            if input_disturbance_hz is None:
                raise ValueError("input_disturbance_release_hz needs input_disturbance_hz (an estimate to release);"
                                 f" got {quote(input_disturbance_release_hz)} with input_disturbance_hz None")
            _require_frequency("input_disturbance_release_hz", input_disturbance_release_hz)
        _require_bounded_growth(plant, n2)
        self.plant = plant
        self.n1, self.n2, self.nu = n1, n2, nu
        self.input_disturbance_hz = input_disturbance_hz
        self.input_disturbance_release_hz = input_disturbance_release_hz
        self._d_gain = 0.0 if input_disturbance_hz is None else _lowpass_gain(input_disturbance_hz, plant.ts)
        self._d_release_gain = (self._d_gain if input_disturbance_release_hz is None
                                else _lowpass_gain(input_disturbance_release_hz, plant.ts))
        b = plant.b
        self._b_pinv = b / float(b @ b) if float(b @ b) > 0.0 else np.zeros_like(b)
        self.disturbance = disturbance if disturbance is not None else DisturbanceModel.integrator()
        self.alpha = float(alpha)
        self.robust, self.robust_via = strength, robust_via
        self.reference_from_state = float(reference_from_state)
        # What the design is built from, but the reference's start (set_reference_from_state changes that).
        self._design_inputs = (plant, self.disturbance, n1, n2, nu, self.alpha, float(weight), strength, robust_via,
                               match_error)
        design = design_of(*self._design_inputs, self.reference_from_state)
        self.weight, self.predictor, self.robust_g = design.weight, design.predictor, design.robust_g
        self._rows = self.predictor.steps.size
        self.set_bounds(u_min=u_min, u_max=u_max, y_min=y_min, y_max=y_max)
        # The output bounds are a statement about the physical output, so they
        # hold on the nominal prediction Ȳ + G·U; the robust G_c shapes the cost.
        # (With G_c in the bounds too, the cart-table demo's ZMP left a 0.1 m
        # bound by 3 mm: G_c is a design matrix, not the plant's response.)
        self._qp = HorizonQP(design.hessian, self.G_used, self.G)  # its own DAQP workspaces (they warm-start)
        # [u(t−1), …; Ȳ], what the bounded quantities add to the moves: filled in place by a constrained step.
        self._offset = np.empty(nu + self._rows)
        self._offset_inputs, self._offset_outputs = self._offset[:nu], self._offset[nu:]
        self._maps = design.maps
        self.last: EpsacStep | None = None
        self.reset()

    def set_reference_from_state(self, share: float) -> None:
        """Start the reference from this share s ∈ [0, 1] of the state's output from now on
        (the constructor's ``reference_from_state``); the moves, the model and the history are kept.

        The maps of each share are built once per process, so switching between
        two shares every few samples costs a dictionary lookup.

        Raises:
            ValueError: a share outside [0, 1] or not a number (the controller is left unchanged).
        """
        share = _require_share(share)
        if share != self.reference_from_state:
            self._maps = design_of(*self._design_inputs, share).maps
            self.reference_from_state = share

    def set_bounds(self, *, u_min: ArrayLike | None = None, u_max: ArrayLike | None = None,
                   y_min: ArrayLike | None = None, y_max: ArrayLike | None = None) -> None:
        """Replace the standing bounds, as the constructor's arguments of the same names (None: no bound).

        For bounds that change now and then (with the contacts, the support
        polygon): they are checked and stored once, and every :meth:`step`
        without bounds of its own uses them, which saves the per-sample
        bounds' checks (a third of a bounded step).

        Raises:
            ValueError: as the constructor's for the same bounds; the old bounds are then kept.
        """
        nu, rows = self.nu, self._rows
        bounds = (np.broadcast_to(_bound_vector("u_min", u_min, nu, -math.inf), (nu,)).astype(float),
                  np.broadcast_to(_bound_vector("u_max", u_max, nu, math.inf), (nu,)).astype(float),
                  np.broadcast_to(_bound_vector("y_min", y_min, rows, -math.inf), (rows,)).astype(float),
                  np.broadcast_to(_bound_vector("y_max", y_max, rows, math.inf), (rows,)).astype(float))
        _check_order("u_min", bounds[0], bounds[1])
        _check_order("y_min", bounds[2], bounds[3])
        self.u_min, self.u_max, self.y_min, self.y_max = bounds
        self._lower = np.concatenate((self.u_min, self.y_min))
        self._upper = np.concatenate((self.u_max, self.y_max))
        self._lower_now, self._upper_now = self._lower.copy(), self._upper.copy()  # per-sample bounds
        self._bounded = bool(np.isfinite(self._lower).any() or np.isfinite(self._upper).any())

    @property
    def G(self) -> FloatArray:  # noqa: N802 (the paper's name)
        """The nominal G of equation (6)."""
        return self.predictor.g

    @property
    def G_used(self) -> FloatArray:  # noqa: N802
        """The G the law uses: G_c with the robust extension, else G."""
        return self.robust_g.g

    @property
    def first_move_gain(self) -> float:
        """γ, the unconstrained move on a unit set-point step from rest (:mod:`poise.epsac.gain`)."""
        return float(self._maps.moves[0, 1])

    @property
    def state(self) -> FloatArray:
        """The internal model's state x(t) (a copy)."""
        return self._x.copy()

    @property
    def history(self) -> FloatArray:
        """The mismatch history [n(t), …, n_f(t), …] after the last step (a copy)."""
        return self._history.copy()

    @property
    def input_disturbance(self) -> float:
        """d̂, the estimated input disturbance (the input's unit), 0 when not estimated."""
        return self._d_hat

    @property
    def u_last(self) -> float:
        """The last applied input u(t−1)."""
        return self._u

    def reset(self, u: float = 0.0, state: ArrayLike | None = None) -> None:
        """Restart from rest: last input u, model state (default zero), no mismatch history."""
        require_finite("u", require_real("u", u))
        x = np.zeros(self.plant.order) if state is None else as_shape("state", state, (self.plant.order,))
        require_finite("state", x)
        self._u = float(u)
        self._x = x.copy()
        self._history = self.disturbance.initial_history()
        self._d_hat = 0.0
        self._x_measured: FloatArray | None = None  # the last realigned state, for d̂
        self.last = None

    def step(
        self,
        y_measured: float,
        setpoint: ArrayLike,
        *,
        state: ArrayLike | None = None,
        u_min: ArrayLike | None = None,
        u_max: ArrayLike | None = None,
        y_min: ArrayLike | None = None,
        y_max: ArrayLike | None = None,
        hold_disturbance: bool = False,
    ) -> float:
        """One sample: the input to apply now.

        Args:
            y_measured: the plant output measured now, y(t).
            setpoint: w, a scalar or the trajectory w(t+1) … w(t+N2).
            state: the measured plant state; if given, the model is realigned to it.
            u_min, u_max, y_min, y_max: bounds for this sample only (default: the constructor's).
            hold_disturbance: keep the input-disturbance estimate d̂ as it is this sample: the
                last input did not act as the model has it (the caller clamped what it made of
                it), so the state's change says nothing of a disturbance (an anti-windup).

        Raises:
            ValueError: naming the argument: a NaN, infinite or non-numeric
                measurement, set point or state, a state of the wrong size, or
                bounds that are NaN, of the wrong infinity or inconsistent (see
                the constructor's ``u_min``), a ``hold_disturbance`` that is not a bool.
                The controller's state is left unchanged.
        """
        if not math.isfinite(require_real("y_measured", y_measured)):
            raise ValueError(f"y_measured must be finite; got {quote(y_measured)}")
        if type(hold_disturbance) is not bool:
            raise ValueError(f"hold_disturbance must be True or False; got {quote(hold_disturbance)}")
        if isinstance(setpoint, (float, int)) and not isinstance(setpoint, bool):
            if not math.isfinite(setpoint):
                raise ValueError(f"setpoint must be finite; got {quote(setpoint)}")
            w_now, trajectory = float(setpoint), None
        else:
            trajectory = as_float_array("setpoint", setpoint)
            require_finite("setpoint", trajectory)
            if trajectory.ndim == 0:
                w_now, trajectory = float(trajectory), None
            elif trajectory.shape != (self.n2,):
                raise ValueError(
                    f"setpoint must be a scalar or have n2 = {self.n2} entries w(t+1..t+N2); got shape {trajectory.shape}"
                )
            else:
                w_now = 0.0
        if state is None:
            x = self._x
        else:
            order = self.plant.order  # the stabilizers' (position, velocity) in plain floats: one np.array
            plain = type(state) is tuple and len(state) == order and all(type(v) is float for v in state)
            x = np.array(state) if plain else as_shape("state", state, (order,))
            if not all(map(math.isfinite, x.tolist())):
                raise ValueError(f"state must be finite (no NaN or inf); got {quote(x)}")
        d_hat = self._d_hat
        if self._d_gain > 0.0 and state is not None and not hold_disturbance:
            previous = self._x_measured
            if previous is not None:
                plant = self.plant
                change = float(self._b_pinv.dot(x - plant.a.dot(previous) - plant.b * self._u)) - d_hat
                d_hat += (self._d_release_gain if change * d_hat < 0.0 else self._d_gain) * change
        bounded, lower, upper = self._bounded, self._lower, self._upper
        if u_min is not None or u_max is not None or y_min is not None or y_max is not None:
            lower, upper, bounded = self._lower_now, self._upper_now, True
            nu = self.nu
            lower[:nu] = self.u_min if u_min is None else _bound_vector("u_min", u_min, nu, -math.inf)
            upper[:nu] = self.u_max if u_max is None else _bound_vector("u_max", u_max, nu, math.inf)
            lower[nu:] = self.y_min if y_min is None else _bound_vector("y_min", y_min, self._rows, -math.inf)
            upper[nu:] = self.y_max if y_max is None else _bound_vector("y_max", y_max, self._rows, math.inf)
            if (lower > upper).any():
                name = "u_min" if (lower[:nu] > upper[:nu]).any() else "y_min"
                raise ValueError(f"{name} must be <= its upper bound at every step")

        maps = self._maps
        u_base = self._u
        z = np.array([float(y_measured), w_now, u_base, *x.tolist(), *self._history.tolist(), d_hat])
        setpoint_term = None if trajectory is None else maps.ref_from_w.dot(trajectory)
        status = QpStatus.UNCONSTRAINED
        if bounded:
            values = maps.bounded.dot(z)
            if trajectory is not None:
                values = values + maps.bounded_from_w.dot(trajectory)
            if np.count_nonzero(values < lower) or np.count_nonzero(values > upper):
                y_base = maps.y_base.dot(z, out=self._offset_outputs)
                self._offset_inputs.fill(u_base)
                error = maps.reference.dot(z) - y_base
                if setpoint_term is not None:
                    error = error + setpoint_term
                du, status = self._qp.solve(error, lower, upper, self._offset)
        if status is QpStatus.UNCONSTRAINED:
            du = maps.moves.dot(z)
            if trajectory is not None:
                du = du + maps.moves_from_w.dot(trajectory)

        u_now = u_base + float(du[0])
        plant = self.plant
        self._history = maps.history.dot(z)
        self._x = plant.a.dot(x) + plant.b * (u_now + d_hat)
        self._d_hat = d_hat
        if state is not None:
            self._x_measured = x.copy()
        self._u = u_now
        self.last = EpsacStep(u_now, u_base, du, status, z, maps, setpoint_term)
        return u_now
