"""Tests of poise.experiments.capacity: the threshold search, the ankle bound, and `poise capacity`."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from poise.experiments.capacity import first_failure_threshold, peak_for_impulse, ray_to_edge

SQUARE = np.array([[-0.07, -0.12], [0.13, -0.12], [0.13, 0.12], [-0.07, 0.12]])


@pytest.mark.parametrize("threshold", [0.0, 3.3, 11.46, 39.99])
def test_the_search_finds_a_known_threshold(threshold: float) -> None:
    """With survival below a known impulse, the scan and the fine search return it to within the tolerance, from below."""
    calls = []

    def survives(j: float) -> bool:
        calls.append(j)
        return j <= threshold

    found = first_failure_threshold(survives, 2.0, 40.0, 0.25)
    assert threshold - 0.25 <= found <= threshold
    assert len(calls) <= math.ceil(threshold / 2.0) + 1 + 2 * 2.0 / 0.25  # the scan, then two steps finely


def test_a_survival_window_above_a_failure_is_not_the_capacity() -> None:
    """Measured on the integrated controller: it fell at 12.5 N·s and stood at 15 N·s; the capacity is below 12.5."""
    found = first_failure_threshold(lambda j: j <= 11.9 or 14.5 <= j <= 16.0, 2.0, 40.0, 0.25)
    assert 11.65 <= found <= 11.9


def test_a_fall_between_two_scanned_sizes_that_stood_is_found() -> None:
    """Measured on a variant of the integrated controller: it fell at 12.5 and 13.5 N·s and stood at 12 and 14;
    a scan in 2 N·s steps saw only the stands, and the bisection above 14 reported 14.0."""
    found = first_failure_threshold(lambda j: j <= 12.25 or 13.75 <= j <= 15.0, 2.0, 40.0, 0.25)
    assert found == pytest.approx(12.25)


def test_the_search_returns_the_top_when_everything_survives() -> None:
    """A controller that survives the largest tested push gets that value, not more."""
    assert first_failure_threshold(lambda j: True, 2.0, 40.0, 0.5) == 40.0


def test_ray_to_the_polygon_edge() -> None:
    """From the ankle, the foot ends 0.13 m ahead, 0.07 m behind, 0.12 m to the side, √2·0.12 diagonally."""
    origin = np.zeros(2)
    assert ray_to_edge(origin, SQUARE, 0.0) == pytest.approx(0.13)
    assert ray_to_edge(origin, SQUARE, math.pi) == pytest.approx(0.07)
    assert ray_to_edge(origin, SQUARE, math.pi / 2) == pytest.approx(0.12)
    assert ray_to_edge(origin, SQUARE, math.pi / 4) == pytest.approx(0.12 * math.sqrt(2))


def test_peak_of_the_paper_push() -> None:
    """11.46 N·s over 0.1 s is a 180 N half sine."""
    assert peak_for_impulse(2 * 180 * 0.1 / math.pi, 0.1) == pytest.approx(180.0)


def test_capacity_command_writes_the_map(tmp_path: Path) -> None:
    """Two directions at a coarse tolerance: capacity.json has the DESIGN keys, values within the physics."""
    out = tmp_path / "cap"
    result = subprocess.run([sys.executable, "-m", "poise.cli", "capacity", "--controller", "open-loop",
                             "--directions", "2", "--tolerance", "2", "--body", "pelvis", "--out", str(out)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    data = json.loads((out / "capacity.json").read_text())
    assert data["directions_deg"] == [0.0, 180.0]
    assert len(data["max_impulse_ns"]) == 2 and len(data["ankle_bound_ns"]) == 2
    forward, backward = data["max_impulse_ns"]
    # The open loop survives the paper's 11.5 N·s at the pelvis (see the simulator tests) …
    assert forward >= 11.5 - 2.0
    # … and nothing survives beyond what physics allows. The capture-point bound for the push's
    # duration is a point mass's; a body that rocks on the edge of its feet as one rigid piece keeps
    # part of the push as its own spin. Caught while its kinetic energy J²h²/(2·I_edge) stays below the
    # lift of its CoM over the edge (I_edge its inertia about the edge), it takes √(I_edge/(m·ℓ²)) times
    # the point mass's impulse (ℓ the CoM's distance to the edge) — the rigid robot's own numbers.
    factor = rigid_rocking_factor()
    for measured, bound in zip((forward, backward), data["finite_push_bound_ns"]):
        assert measured <= factor * bound + 2.0  # the search's tolerance
    assert data["ankle_bound_ns"][0] > data["ankle_bound_ns"][1]  # more foot ahead of the ankle than behind
    assert (out / "capacity.png").read_bytes()[:4] == b"\x89PNG"


def rigid_rocking_factor() -> float:
    """√(I_edge/(m·ℓ²)) of COMAN standing, rigid, about its toe line or its heel line, the larger."""
    from poise.robot.registry import load_robot
    from poise.robot.info import robot_info
    from poise.robot.model import RobotModel

    robot = RobotModel(load_robot("coman"), load_robot("coman").compile())
    data = robot.standing_data()
    info = robot_info(robot, 0.005)
    com = data.subtree_com[robot.pelvis]
    inertia = 0.0  # about the CoM, around y
    for body in robot.robot_bodies():
        rotation = data.xmat[body].reshape(3, 3)
        inertia += (rotation @ np.diag(robot.model.body_inertia[body]) @ rotation.T)[1, 1]
        offset = data.xipos[body] - com
        inertia += robot.model.body_mass[body] * (offset[0] ** 2 + offset[2] ** 2)
    factors = []
    for edge_x in (info.support_polygon_m[:, 0].max(), info.support_polygon_m[:, 0].min()):
        lever_sq = (edge_x - com[0]) ** 2 + com[2] ** 2  # the soles are at z = 0
        factors.append(math.sqrt((inertia + info.mass_kg * lever_sq) / (info.mass_kg * lever_sq)))
    return max(factors)


def test_capacity_rejects_bad_input(tmp_path: Path) -> None:
    """An unknown controller or push point, or zero directions: one line, exit 2."""
    for args in (["--controller", "nope"], ["--directions", "0"], ["--body", "nose"]):
        result = subprocess.run([sys.executable, "-m", "poise.cli", "capacity", *args, "--out", str(tmp_path / "x")],
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 2, (args, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_physics_bounds_are_the_documented_numbers() -> None:
    """push-bounds.md: m = 31.2 kg, z = 0.49 m: 18.1 N·s forward (d = 0.13 m), 9.8 backward at the CoM's height;
    a 0.1 s half sine weighs 0.80 (checked against a quadrature); 43.6 N held at the neck (0.912 m)."""
    from poise.physics import half_sine_weight, held_force_bound_n, impulse_bound_ns, pendulum_rate

    assert impulse_bound_ns(31.2, 0.49, 0.13, 0.49) == pytest.approx(18.1, abs=0.05)
    assert impulse_bound_ns(31.2, 0.49, 0.07, 0.49) == pytest.approx(9.8, abs=0.05)
    omega, t = pendulum_rate(0.49), np.linspace(0.0, 0.1, 20001)
    force = np.sin(np.pi * t / 0.1)
    weight = np.trapezoid(force * np.exp(-omega * t), t) / np.trapezoid(force, t)
    assert half_sine_weight(0.1, omega) == pytest.approx(weight, rel=1e-7) == pytest.approx(0.80, abs=0.005)
    assert held_force_bound_n(31.2, 0.13, 0.912) == pytest.approx(43.6, abs=0.05)


def test_capture_point_is_where_the_pendulum_comes_to_rest() -> None:
    """The demo's cart-table (z = 0.5 m) at 0.3 m/s: ξ = 0.068 m; with the ZMP held there, ẍ = ω²(x − ξ) brings
    the CoM to rest over it (1.5 s: e^{−ωt} < 0.2 %, before the unstable mode grows the integration's error),
    and the capture point of a whole series is taken sample by sample."""
    from poise.physics import capture_point, pendulum_rate

    omega = pendulum_rate(0.5)
    xi = capture_point(0.0, 0.3, omega)
    assert xi == pytest.approx(0.068, abs=5e-4)
    x, v, dt = 0.0, 0.3, 1e-5
    for _ in range(150_000):  # semi-implicit Euler
        v += omega**2 * (x - xi) * dt
        x += v * dt
    assert x == pytest.approx(xi, abs=1e-3) and abs(v) < 1e-2
    series = capture_point(np.array([0.0, 0.01]), np.array([0.3, 0.0]), omega)
    assert series == pytest.approx([xi, 0.01])



def _held_from_a_standing_start(force_n: float, ramp_s: float, delay_s: float, omega: float) -> bool:
    """Integrate ξ̇ = ω(ξ − p + e(t)) (COMAN at the neck: e = F·h/(m g), d = 0.13 m): the ZMP at the ankle until
    ``delay_s``, then at the toe; held iff ξ ends behind the equilibrium d − e once the force is constant."""
    offset = force_n * 0.912 / (31.2 * 9.81)
    xi, t, dt = 0.0, 0.0, 1e-6
    while t < max(ramp_s, delay_s):
        ramp = min(t / ramp_s, 1.0) if ramp_s > 0.0 else 1.0
        xi += dt * omega * (xi - (0.13 if t >= delay_s else 0.0) + offset * ramp)
        t += dt
    return xi <= 0.13 - offset


@pytest.mark.parametrize(("ramp_s", "delay_s"), [(0.02, 0.0), (0.02, 0.005), (0.02, 0.05), (0.2, 0.005)])
def test_the_held_force_onset_bound_is_the_pendulums(ramp_s: float, delay_s: float) -> None:
    """F·h ≤ m·g·d·e^{−ωδ}·ωT/(1 − e^{−ωT}): forces 0.5 % below it are held by the brute-force pendulum,
    0.5 % above it are not; COMAN at the neck with the capacity's 20 ms ramp and one control period's reaction
    gives 44.6 N, above the static 43.6 N only because the ramp's start sends ξ back."""
    from poise.physics import held_force_onset_bound_n, pendulum_rate

    omega = pendulum_rate(0.49)
    bound = held_force_onset_bound_n(31.2, 0.49, 0.13, 0.912, ramp_s, delay_s)
    assert _held_from_a_standing_start(0.995 * bound, ramp_s, delay_s, omega)
    assert not _held_from_a_standing_start(1.005 * bound, ramp_s, delay_s, omega)
    if (ramp_s, delay_s) == (0.02, 0.005):
        assert bound == pytest.approx(44.6, abs=0.05)
    assert held_force_onset_bound_n(31.2, 0.49, 0.13, 0.912, 10.0, 0.0, opposite_edge_m=0.07) == pytest.approx(
        31.2 * 9.81 * 0.20 / 0.912)

def test_held_push_capacity_stays_under_the_static_bound(tmp_path: Path) -> None:
    """The open loop's largest force held 2 s at the pelvis, forward: below m·g·d/h with the CoM over the
    ankles (what a CoM that does not move can resist) and above half of it."""
    out = tmp_path / "held"
    result = subprocess.run([sys.executable, "-m", "poise.cli", "capacity", "--controller", "open-loop",
                             "--profile", "constant", "--directions", "1", "--tolerance", "8", "--body", "pelvis",
                             "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    data = json.loads((out / "capacity.json").read_text())
    assert data["unit"] == "N" and data["push"]["shape"] == "constant" and data["push"]["duration_s"] == 2.0
    held, bound = data["max_force_n"][0], data["held_force_bound_n"][0]
    assert 0.5 * bound < held < bound < data["held_force_onset_bound_n"][0] < data["held_force_bound_far_edge_n"][0]
