"""Tests of poise.epsac.controller: the optimum, the QP, closed loops, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from qpsolvers import solve_qp

from poise.epsac import DisturbanceModel, Epsac, LinearModel, QpStatus


def test_unconstrained_optimum_is_least_squares(cart_table: LinearModel, rng: np.random.Generator) -> None:
    """U* minimises ‖R − Ȳ − G_c U‖² + λ‖U‖²: the normal equations' least-squares solution."""
    for weight, robust in ((0.0, False), (1e-4, True), (0.0, 0.5)):
        mpc = Epsac(cart_table, n1=0, n2=40, nu=6, alpha=0.7, weight=weight, robust=robust)
        mpc.step(float(rng.normal()), 0.02, state=rng.normal(size=2))
        last = mpc.last
        g = mpc.G_used
        stacked = np.vstack((g, np.sqrt(weight) * np.eye(6)))
        target = np.concatenate((last.reference - last.y_base, np.zeros(6)))
        expected, *_ = np.linalg.lstsq(stacked, target, rcond=None)
        np.testing.assert_allclose(last.du, expected, rtol=1e-7, atol=1e-9)
        assert last.status is QpStatus.UNCONSTRAINED
        assert last.u == pytest.approx(last.u_base + expected[0])


def test_reference_trajectory() -> None:
    """r(t+k|t) = α r(t+k−1|t) + (1−α) w, r(t|t) = y(t)."""
    plant = LinearModel.from_state_space([[0.0]], [1.0], [1.0], 0.0, 0.01)
    mpc = Epsac(plant, n1=1, n2=5, nu=1, alpha=0.5)
    mpc.step(1.0, 3.0)
    np.testing.assert_allclose(mpc.last.reference, [2.0, 2.5, 2.75, 2.875, 2.9375])
    trajectory = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    mpc.reset()
    mpc.step(0.0, trajectory)
    r, expected = 0.0, []
    for w in trajectory:
        r = 0.5 * r + 0.5 * w
        expected.append(r)
    np.testing.assert_allclose(mpc.last.reference, expected)


def test_a_reference_from_the_state_starts_without_the_last_inputs_feedthrough(cart_table: LinearModel) -> None:
    """``reference_from_state = 1``: r(t|t) = C x(t); with N1 = 0, λ = 0 and the cart-table's feedthrough the
    input then does not depend on the last one (with the measured output y = C x + D u(t−1) it keeps 0.69 of it,
    and half of that from halfway between)."""
    d = float(cart_table.d)

    def first_input(mpc: Epsac, u_last: float) -> float:
        mpc.reset(u=u_last)
        return mpc.step(0.01 + d * u_last, 0.0, state=(0.01, 0.0))

    for start, kept in ((0.0, 0.69), (0.5, 0.345), (1.0, 0.0)):
        mpc = Epsac(cart_table, n1=0, n2=100, nu=10, alpha=0.9, reference_from_state=start)
        after_one = first_input(mpc, 1.0)
        # r(t|t) = (1 − s)·y(t) + s·C x(t), with y(t) = 0.01 + D·1 and C x(t) = 0.01
        np.testing.assert_allclose(mpc.last.reference[0], 0.01 + (1.0 - start) * d)
        share = (after_one - first_input(mpc, 0.0)) / 1.0
        assert share == pytest.approx(kept, abs=0.01), start
    # without feedthrough the two starts are the same reference, realigned or not
    plant = LinearModel.from_state_space([[0.0]], [1.0], [1.0], 0.0, 0.01)
    references = []
    for start in (0.0, 1.0):
        mpc = Epsac(plant, n1=1, n2=5, nu=1, alpha=0.5, reference_from_state=start)
        mpc.step(1.0, 3.0, state=[1.0])
        references.append(mpc.last.reference)
    np.testing.assert_allclose(*references)



def test_switching_where_the_reference_starts_is_a_controller_built_so_and_keeps_its_past(
        cart_table: LinearModel) -> None:
    """``set_reference_from_state``: a controller switched to s = 1 gives the inputs of one built with s = 1,
    bit for bit; switched and switched back it gives those of one never switched (its inputs, model and
    mismatch history are kept); a share outside [0, 1] is refused and changes nothing."""
    def drive(mpc: Epsac, samples: range) -> list[float]:
        return [mpc.step(0.01 * np.sin(0.1 * t) + 0.002, 0.0, state=(0.01 * np.sin(0.1 * t), 0.001 * t))
                for t in samples]

    def built(share: float) -> Epsac:
        return Epsac(cart_table, n1=0, n2=100, nu=10, alpha=0.9, reference_from_state=share)

    switched = built(0.0)
    switched.set_reference_from_state(1.0)
    assert switched.reference_from_state == 1.0
    assert drive(switched, range(30)) == drive(built(1.0), range(30))
    assert drive(built(0.0), range(30)) != drive(built(1.0), range(30))  # the two starts differ here

    switched, never = built(0.0), built(0.0)
    drive(switched, range(20))
    expected = drive(never, range(30))[20:]
    switched.set_reference_from_state(1.0)
    switched.set_reference_from_state(0.0)
    assert drive(switched, range(20, 30)) == expected
    with pytest.raises(ValueError, match=r"reference_from_state must be in \[0, 1\]; got 1.5"):
        switched.set_reference_from_state(1.5)
    assert switched.reference_from_state == 0.0

def cost(mpc: Epsac, moves: np.ndarray) -> float:
    """The cost the controller minimises, written out again."""
    last = mpc.last
    residual = last.reference - last.y_base - mpc.G_used @ moves
    return float(residual @ residual + mpc.weight * moves @ moves)


U_LIM, Y_HI, Y_LO = 2.5, 0.1, -0.1  # input bound (m/s²) and a 0.2 m foot (m)


@pytest.mark.parametrize("robust", [False, True])
def test_constrained_optimum_matches_an_independent_solver(cart_table: LinearModel, robust: bool) -> None:
    """Along a closed loop that leans on the bounds, every QP optimum equals Clarabel's and every bound holds."""
    mpc = Epsac(cart_table, n1=0, n2=100, nu=10, robust=robust, u_min=-U_LIM, u_max=U_LIM, y_min=Y_LO, y_max=Y_HI)
    x, constrained = np.array([0.0, 0.3]), 0
    g_cost, g_bound = mpc.G_used, mpc.G
    for _ in range(200):
        zmp = float(x[0] + cart_table.d * mpc.u_last)
        u = mpc.step(zmp, 0.0, state=x)
        last = mpc.last
        assert last.status is not QpStatus.INFEASIBLE
        tol = 1e-9
        assert np.all(last.y_model <= Y_HI + tol) and np.all(last.y_model >= Y_LO - tol)
        assert np.all(np.abs(last.u_base + last.du) <= U_LIM + tol)
        if last.status is QpStatus.CONSTRAINED:
            constrained += 1
            error = last.reference - last.y_base
            independent = solve_qp(
                P=2 * g_cost.T @ g_cost, q=-2 * g_cost.T @ error,
                G=np.vstack((g_bound, -g_bound)), h=np.concatenate((Y_HI - last.y_base, last.y_base - Y_LO)),
                lb=np.full(10, -U_LIM - last.u_base), ub=np.full(10, U_LIM - last.u_base), solver="clarabel",
                tol_gap_abs=1e-13, tol_gap_rel=1e-13, tol_feas=1e-12,
            )
            assert independent is not None
            assert cost(mpc, last.du) <= cost(mpc, independent) * (1 + 1e-6) + 1e-14
            np.testing.assert_allclose(last.du, independent, rtol=1e-4, atol=1e-5)
        x = cart_table.a @ x + cart_table.b * u
    assert constrained >= 10  # the QP path was exercised


def test_infeasible_is_reported_and_bounded(cart_table: LinearModel) -> None:
    """A CoM running at 2 m/s cannot keep the ZMP in the foot: status infeasible, inputs still bounded."""
    mpc = Epsac(cart_table, n1=0, n2=60, nu=5, u_min=-8.0, u_max=8.0, y_min=-0.07, y_max=0.13)
    u = mpc.step(0.0, 0.0, state=[0.0, 2.0])
    assert mpc.last.status is QpStatus.INFEASIBLE
    assert -8.0 - 1e-9 <= u <= 8.0 + 1e-9
    assert np.all(np.abs(mpc.last.u_base + mpc.last.du) <= 8.0 + 1e-9)
    # Saturating in the direction that helps: decelerate (ẍ < 0) as hard as allowed.
    assert u == pytest.approx(-8.0)


def simulate_loop(plant: LinearModel, mpc: Epsac, setpoint: float, samples: int, offset: float = 0.0,
                  x0: np.ndarray | None = None, realign: bool = False) -> np.ndarray:
    """Close the loop on the true plant plus a constant output disturbance; outputs y(t)."""
    x = np.zeros(plant.order) if x0 is None else np.asarray(x0, dtype=float)
    u_prev, out = 0.0, []
    for _ in range(samples):
        y = float(plant.c @ x + plant.d * u_prev) + offset
        u_prev = mpc.step(y, setpoint, state=x if realign else None)
        out.append(y)
        x = plant.a @ x + plant.b * u_prev
    return np.array(out)


def test_double_integrator_reaches_set_point_without_offset(double_integrator: LinearModel) -> None:
    """Under a constant output disturbance the parallel-model loop removes the offset."""
    mpc = Epsac(double_integrator, n1=1, n2=20, nu=3, alpha=0.9, robust=True)
    y = simulate_loop(double_integrator, mpc, setpoint=0.1, samples=800, offset=0.02)
    assert y[-1] == pytest.approx(0.1, abs=1e-6)


def test_cart_table_zmp_reaches_set_point_without_offset(cart_table: LinearModel) -> None:
    """The ZMP of a cart-table settles on its set point despite a 1 cm sensor offset."""
    mpc = Epsac(cart_table, n1=0, n2=100, nu=10, robust=True)
    y = simulate_loop(cart_table, mpc, setpoint=0.03, samples=800, offset=0.01, x0=[0.0, 0.0], realign=True)
    assert y[-1] == pytest.approx(0.03, abs=1e-5)


def test_larger_alpha_is_slower_not_oscillating(double_integrator: LinearModel) -> None:
    """α = 0.95 rises later than α = 0.9, and neither overshoots the set point."""
    rise = {}
    for alpha in (0.9, 0.95):
        mpc = Epsac(double_integrator, n1=1, n2=20, nu=3, alpha=alpha, robust=True)
        y = simulate_loop(double_integrator, mpc, setpoint=1.0, samples=1500)
        assert y.max() <= 1.0 + 1e-3, f"alpha={alpha} overshoots to {y.max()}"
        rise[alpha] = int(np.argmax(y >= 0.9))
        assert y[-1] == pytest.approx(1.0, abs=1e-3)
    assert rise[0.95] > rise[0.9]


def test_nan_measurement_raises_and_leaves_state_unchanged(double_integrator: LinearModel) -> None:
    """NaN or inf in the measurement, set point or state is a ValueError; nothing changes."""
    mpc = Epsac(double_integrator, n1=1, n2=20, nu=3)
    mpc.step(0.1, 0.0)
    before = (mpc.state, mpc.u_last, mpc.history, mpc.last)
    for kwargs in ({"y_measured": np.nan, "setpoint": 0.0}, {"y_measured": 0.0, "setpoint": np.inf},
                   {"y_measured": 0.0, "setpoint": 0.0, "state": [np.nan, 0.0]},
                   {"y_measured": 0.0, "setpoint": np.full(20, np.nan)}):
        with pytest.raises(ValueError, match="finite"):
            mpc.step(**kwargs)
        np.testing.assert_array_equal(mpc.state, before[0])
        assert mpc.u_last == before[1]
        np.testing.assert_array_equal(mpc.history, before[2])
        assert mpc.last is before[3]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n1": 5, "n2": 3}, "n2 must be"),
        ({"nu": 0}, "nu must be"),
        ({"n1": 1, "n2": 5, "nu": 6}, "nu must be an integer in \\[1, 5\\]"),
        ({"n1": -1}, "n1 must be"),
        ({"u_min": 1.0, "u_max": 0.0}, "u_min must be <="),
        ({"y_min": 1.0, "y_max": 0.0}, "y_min must be <="),
        ({"alpha": 1.0}, "alpha must be"),
        ({"weight": -1.0}, "weight must be"),
        ({"y_min": [0.0, 1.0]}, "y_min must be a scalar or have"),
        ({"reference_from_state": 1.5}, "reference_from_state must be in"),
    ],
)
def test_invalid_parameters(double_integrator: LinearModel, kwargs: dict, message: str) -> None:
    """Invalid horizons, bounds and weights raise ValueError naming the parameter and range."""
    with pytest.raises(ValueError, match=message):
        Epsac(double_integrator, **kwargs)


def test_per_sample_bounds_override(cart_table: LinearModel) -> None:
    """Bounds passed to step() apply to that sample only and are checked."""
    mpc = Epsac(cart_table, n1=0, n2=100, nu=10)
    mpc.step(0.0, 0.0, state=[0.0, 0.3], y_min=-0.1, y_max=0.1)
    assert mpc.last.status is QpStatus.CONSTRAINED
    assert np.all(np.abs(mpc.last.y_model) <= 0.1 + 1e-9)
    mpc.step(0.0, 0.0, state=[0.0, 0.3])
    assert mpc.last.status is QpStatus.UNCONSTRAINED
    with pytest.raises(ValueError, match="u_min must be <="):
        mpc.step(0.0, 0.0, u_min=1.0, u_max=-1.0)


def test_set_bounds_stand_until_replaced_and_equal_per_sample_bounds(cart_table: LinearModel) -> None:
    """Bounds set once give every later step what the same bounds passed to each step give, bit for bit."""
    standing = Epsac(cart_table, n1=0, n2=100, nu=10, u_min=-5.0, u_max=5.0)
    per_sample = Epsac(cart_table, n1=0, n2=100, nu=10, u_min=-5.0, u_max=5.0)
    standing.set_bounds(u_min=-5.0, u_max=5.0, y_min=-0.1, y_max=0.1)
    for k in range(30):
        state = [0.01 * k, 0.3]
        u = standing.step(0.0, 0.0, state=state)
        assert u == per_sample.step(0.0, 0.0, state=state, y_min=-0.1, y_max=0.1)
        assert standing.last.status is per_sample.last.status
    standing.set_bounds()  # none: the closed-form optimum again
    standing.step(0.0, 0.0, state=[0.0, 0.3])
    assert standing.last.status is QpStatus.UNCONSTRAINED
    with pytest.raises(ValueError, match="y_min must be <="):
        standing.set_bounds(y_min=1.0, y_max=-1.0)
    assert not np.isfinite(standing.y_min).any()  # a refused set leaves the bounds as they were


def test_a_constrained_step_after_set_bounds_solves_the_new_bounds_qp(cart_table: LinearModel) -> None:
    """After constrained samples under one set of bounds, set_bounds to another: the next constrained step equals a
    fresh controller's built with the new bounds (nothing of the old bounds or of an earlier sample's QP data stays
    in the solver's arrays), and a step's moves are not changed by the steps after it."""
    old = dict(u_min=-5.0, u_max=5.0, y_min=-0.1, y_max=0.1)
    new = dict(u_min=-1.0, u_max=2.0, y_min=np.linspace(-0.08, -0.03, 21), y_max=0.06)
    changed = Epsac(cart_table, n1=0, n2=20, nu=3, robust=True, **old)
    x, target = np.array([0.0, 0.3]), 0.15  # a ZMP set point beyond both upper bounds: every sample leans on one
    for _ in range(5):
        u = changed.step(float(x[0] + cart_table.d * changed.u_last), target, state=x)
        assert changed.last.status is QpStatus.CONSTRAINED
        x = cart_table.a @ x + cart_table.b * u
    earlier = changed.last.du
    kept = earlier.copy()
    changed.set_bounds(**new)
    fresh = Epsac(cart_table, n1=0, n2=20, nu=3, robust=True, **new)
    fresh.reset(u=changed.u_last)
    y = float(x[0] + cart_table.d * changed.u_last)  # the model's own output: no mismatch, either history is zero
    u_changed, u_fresh = changed.step(y, target, state=x), fresh.step(y, target, state=x)
    assert changed.last.status is fresh.last.status is QpStatus.CONSTRAINED
    np.testing.assert_allclose(changed.last.du, fresh.last.du, rtol=1e-9, atol=1e-12)
    assert u_changed == pytest.approx(u_fresh, rel=1e-9, abs=1e-12)
    assert np.all(changed.last.y_model <= 0.06 + 1e-9) and np.all(changed.last.y_model >= new["y_min"] - 1e-9)
    assert -1.0 <= u_changed <= 2.0
    np.testing.assert_array_equal(earlier, kept)


def test_lowpass_disturbance_model_runs(double_integrator: LinearModel) -> None:
    """The paper's 5 Hz attitude filter closes the loop with no offset."""
    mpc = Epsac(double_integrator, n1=1, n2=20, nu=3, alpha=0.9, robust=True,
                disturbance=DisturbanceModel.lowpass(5.0, 0.005))
    y = simulate_loop(double_integrator, mpc, setpoint=0.0, samples=1500, offset=0.05)
    assert y[-1] == pytest.approx(0.0, abs=1e-4)


def test_moves_no_output_sees_are_refused(double_integrator: LinearModel) -> None:
    """N1 = 0 on a plant without feedthrough and Nu = N2 + 1: the last move affects nothing; refused."""
    with pytest.raises(ValueError, match="lower nu, raise n2, or set weight > 0"):
        Epsac(double_integrator, n1=0, n2=3, nu=4)
    Epsac(double_integrator, n1=0, n2=3, nu=4, weight=1e-6)  # a move penalty makes it well posed


def test_input_disturbance_gives_integral_action_under_realignment(double_integrator: LinearModel) -> None:
    """A constant force on a realigned double integrator: with the estimate the position returns to the
    set point and d̂ equals the force; without it a steady offset remains (realignment removes integral action)."""
    offsets = {}
    for cutoff in (None, 2.0):
        mpc = Epsac(double_integrator, n1=1, n2=20, nu=3, alpha=0.9, input_disturbance_hz=cutoff)
        x, force = np.zeros(2), 1.0
        for _ in range(2000):
            u = mpc.step(float(x[0]), 0.0, state=x)
            x = double_integrator.a @ x + double_integrator.b * (u + force)
        offsets[cutoff] = abs(float(x[0]))
        if cutoff is not None:
            assert mpc.input_disturbance == pytest.approx(force, rel=1e-6)
            assert mpc.last.u == pytest.approx(-force, rel=1e-6)
    assert offsets[2.0] < 1e-9 < 1e-5 < offsets[None]


def test_a_released_estimate_forgets_an_ended_force_at_its_own_rate(double_integrator: LinearModel) -> None:
    """A force held 1 s then gone: learned at f_d either way (the same bits), then forgotten as (1 − g_r)^k
    with the release and (1 − g_d)^k without; the release's loop comes back to its set point sooner (half the
    position error summed after the force ends, or less)."""
    ts, learn_hz, release_hz = double_integrator.ts, 0.5, 2.0
    estimates, positions = {}, {}
    for release in (None, release_hz):
        mpc = Epsac(double_integrator, n1=1, n2=20, nu=3, alpha=0.9, input_disturbance_hz=learn_hz,
                    input_disturbance_release_hz=release)
        x, d_hat, path = np.zeros(2), [], []
        for k in range(400):
            force = 1.0 if k < 200 else 0.0
            u = mpc.step(float(x[0]), 0.0, state=x)
            d_hat.append(mpc.input_disturbance)
            x = double_integrator.a @ x + double_integrator.b * (u + force)
            path.append(float(x[0]))
        estimates[release], positions[release] = np.array(d_hat), np.array(path)
    np.testing.assert_array_equal(estimates[None][:201], estimates[release_hz][:201])
    held = estimates[None][200]
    assert 0.9 < held < 1.0
    k = np.arange(1, 100)
    for release, hz in ((None, learn_hz), (release_hz, release_hz)):
        keep = math.exp(-2.0 * math.pi * hz * ts)
        np.testing.assert_allclose(estimates[release][201:300], held * keep ** k, rtol=1e-6)
    after = {release: float(np.abs(path[200:]).sum()) for release, path in positions.items()}
    assert after[release_hz] < 0.5 * after[None]


def test_input_disturbance_predicts_the_state_path_only(cart_table: LinearModel) -> None:
    """Ȳ gains (g_k − D)·d̂: a brute-force simulation with the input u(t−1) + d̂ on the state and u(t−1) alone
    through the feedthrough gives the same base response."""
    mpc = Epsac(cart_table, n1=0, n2=30, nu=4, input_disturbance_hz=5.0)
    x0 = np.array([0.01, 0.2])
    mpc.step(0.0, 0.0, state=np.zeros(2))  # at rest: u = 0, no mismatch
    u_last = mpc.u_last
    # An unexplained jump of the state (d̂ > 0), with the output it explains exactly (no mismatch n).
    mpc.step(float(cart_table.c @ x0 + cart_table.d * u_last), 0.0, state=x0)
    d_hat = mpc.input_disturbance
    assert d_hat > 0.0 and mpc.last.mismatch == pytest.approx(0.0, abs=1e-15)
    x, expected = x0.copy(), []
    for _ in range(31):
        expected.append(float(cart_table.c @ x + cart_table.d * u_last))
        x = cart_table.a @ x + cart_table.b * (u_last + d_hat)
    np.testing.assert_allclose(mpc.last.y_base, expected, rtol=1e-10, atol=1e-12)


def test_an_output_row_barely_above_negligible_cannot_hide_a_missed_bound() -> None:
    """A feedthrough of 1e-12 (found by the property test): the current output is 0.5 against a bound of 0.25 that
    only an input of 1e11 could meet; the sample is infeasible, not 'constrained' with the bound missed."""
    plant = LinearModel.from_state_space([[0, 1], [0, 0]], [1, 0], [1, 0], -1e-12, 0.002)
    mpc = Epsac(plant, n1=0, n2=80, nu=10, alpha=0.9, weight=0.01, robust=0.5, u_min=-1, u_max=1,
                y_min=-0.25, y_max=0.25)
    for y in (0.0, 0.0, 0.0, 0.0, 0.5):
        mpc.step(y, 0.0)
    assert mpc.last.status is QpStatus.INFEASIBLE
    assert np.abs(mpc.last.y_model).max() > 0.25
