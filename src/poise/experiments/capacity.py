"""Push-recovery capacity: the largest push a controller survives, in every direction.

Two kinds of push (``CapacitySettings.profile``):

- ``half-sine``: for each direction θ the impulse J = 2·F·T/π (N·s) of a
  short push (default 0.1 s at the neck) is raised in steps until a push
  topples the robot, then tried at every multiple of the tolerance over the
  last two steps below it: the last one survived before the first fall
  (:func:`first_failure_threshold`);
- ``constant``: the force held for ``hold_s`` (default 2 s, 20 ms ramps), the
  same way, in newtons.

Beside them, what physics allows with the feet flat (:mod:`poise.physics`),
d(θ) the distance from the CoM's ground projection to the support polygon's
edge along θ and h the push point's height: for a short push the ankle
strategy's capture-point bound m·ω·d at the CoM's height (``ankle_bound_ns``),
the same at the push's height (× z/h, ``ankle_bound_at_push_height_ns``) and
weighted by the push's duration (÷ w, ``finite_push_bound_ns``: the bound a
controller using the whole foot from the push's onset could reach); for a held
push m·g·d/h with the CoM over the ankles (``held_force_bound_n``), with it
moved to the opposite edge (``held_force_bound_far_edge_n``), and what an
ankle strategy holds from a standing start, the force rising along the
push's ramp and the ZMP at the edge one control period after its onset
(``held_force_onset_bound_n``, :func:`poise.physics.held_force_onset_bound_n`).
A controller far beyond them is a bug in the physics.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.config import build_scenario
from poise.experiments.plots import _pyplot
from poise.experiments.run import json_ready
from poise.loop import run
from poise.io import atomic_output
from poise.physics import (half_sine_weight, held_force_bound_n, held_force_onset_bound_n, impulse_bound_ns,
                           pendulum_rate)
from poise.robot.info import robot_info
from poise.sim.disturbances import resolve_point
from poise.sim.simulator import build_models

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CapacitySettings:
    """What is searched, and how finely.

    Attributes:
        profile: ``half-sine`` (a short push, searched in impulse) or
            ``constant`` (a held push, searched in force).
        duration_s: the half sine's duration (s).
        hold_s: how long a constant push is held (s).
        ramp_s: a constant push's ramps at both ends (s).
        body: where it is applied (a push point or body name; None: the robot's default, the neck).
        at_s: push onset (s).
        settle_s: simulated time after the push ends, for a fall to happen (s).
        tolerance_ns: the resolution of a half sine's threshold (N·s).
        scan_step_ns: the upward scan's step before the fine search (N·s).
        max_impulse_ns: the largest half sine tried (N·s).
        tolerance_n: the resolution of a constant push's threshold (N).
        scan_step_n: the upward scan's step of a constant push (N).
        max_force_n: the largest constant push tried (N).
    """

    profile: Literal["half-sine", "constant"] = "half-sine"
    duration_s: float = 0.1
    hold_s: float = 2.0
    ramp_s: float = 0.02
    body: str | None = None
    at_s: float = 1.0
    settle_s: float = 2.9
    tolerance_ns: float = 0.5
    scan_step_ns: float = 2.0
    max_impulse_ns: float = 40.0
    tolerance_n: float = 2.0
    scan_step_n: float = 10.0
    max_force_n: float = 200.0

    @property
    def run_s(self) -> float:
        """Simulated time of each trial (s): the onset, the push, then ``settle_s``."""
        length = self.duration_s if self.profile == "half-sine" else self.hold_s
        return self.at_s + length + self.settle_s

    @property
    def unit(self) -> str:
        """What is searched: ``N·s`` (impulse) or ``N`` (force)."""
        return "N·s" if self.profile == "half-sine" else "N"


def peak_for_impulse(impulse_ns: float, duration_s: float) -> float:
    """The half sine's peak force (N) that carries ``impulse_ns``: F = J·π/(2T)."""
    return impulse_ns * math.pi / (2.0 * duration_s)


def first_failure_threshold(survives: Callable[[float], bool], step: float, high: float, tolerance: float) -> float:
    r"""The largest x below the first push that topples the robot, scanning up from 0, to ``tolerance``.

    Survival need not be monotonic in the push near the capacity: measured, the
    integrated controller fell at 12.5 and 13.5 N·s forward at the neck and
    stood at 15 N·s (a plain bisection from [0, 40] returned 15.6), and with its
    roll loop measured from the soles and a CoM plan of 0.15 s it stood at 14
    N·s after falling at 12.5 and 13.5 (a bisection after a scan in 2 N·s steps
    returned 14.0). Sizes are tried in ``step``\s up to ``high`` until one
    topples the robot, at f; then every multiple of ``tolerance`` above
    f − 2·``step`` is tried in turn, and the last one survived before the first
    fall is returned. A window of falls narrower than a step, more than two
    steps below f, goes unseen. ``high`` is returned if every size up to it is
    survived.
    """
    survived, size = 0.0, min(step, high)
    while survives(size):
        if size >= high:
            return high
        survived, size = size, min(size + step, high)
    low = max(0.0, size - 2.0 * step)
    last = low
    for k in range(1, math.ceil((size - low) / tolerance - 1e-9)):
        candidate = low + k * tolerance
        if not (math.isclose(candidate, survived) or survives(candidate)):
            break
        last = candidate
    return last


def push_section(size: float, direction_deg: float, settings: CapacitySettings) -> dict[str, object]:
    """The scenario's push for a trial of ``size`` (N·s for a half sine, N for a constant push)."""
    if settings.profile == "half-sine":
        push: dict[str, object] = {"peak_n": peak_for_impulse(size, settings.duration_s),
                                   "duration_s": settings.duration_s}
    else:
        push = {"peak_n": size, "duration_s": settings.hold_s, "shape": "constant", "ramp_s": settings.ramp_s}
    push.update(at_s=settings.at_s, direction_deg=direction_deg)
    if settings.body is not None:
        push["body"] = settings.body
    return push


def _survives(robot: str, controller: str, direction_deg: float, size: float, settings: CapacitySettings) -> bool:
    scenario = build_scenario({"robot": robot, "controller": controller, "duration_s": settings.run_s,
                               "push": push_section(size, direction_deg, settings)}, "capacity")
    return not run(scenario).result.fell


def direction_capacity(robot: str, controller: str, direction_deg: float, settings: CapacitySettings) -> float:
    """The largest survived push in one direction (N·s for a half sine, N for a constant push)."""
    if settings.profile == "half-sine":
        step, high, tolerance = settings.scan_step_ns, settings.max_impulse_ns, settings.tolerance_ns
    else:
        step, high, tolerance = settings.scan_step_n, settings.max_force_n, settings.tolerance_n
    return first_failure_threshold(lambda size: _survives(robot, controller, direction_deg, size, settings),
                                   step, high, tolerance)


@dataclass(frozen=True)
class SupportGeometry:
    """The standing robot as the bounds see it.

    Attributes:
        mass_kg, com_height_m: m and z of the controller's model.
        com_xy_m: the CoM's ground projection, (2,).
        polygon_m: the double-support polygon, (k, 2) counter-clockwise.
        push_height_m: the push point's height above the floor.
    """

    mass_kg: float
    com_height_m: float
    com_xy_m: FloatArray
    polygon_m: FloatArray
    push_height_m: float

    def reach_m(self, direction_deg: float) -> float:
        """d(θ): from the CoM's projection to the polygon's edge along θ (m)."""
        return ray_to_edge(self.com_xy_m, self.polygon_m, math.radians(direction_deg))

    def ankle_bound_ns(self, direction_deg: float) -> float:
        """m·ω·d(θ): the largest impulse at the CoM's height the ankle strategy recovers along θ (N·s)."""
        return impulse_bound_ns(self.mass_kg, self.com_height_m, self.reach_m(direction_deg), self.com_height_m)

    def impulse_bounds_ns(self, direction_deg: float, duration_s: float) -> tuple[float, float, float]:
        """(at the CoM's height, at the push's height, at the push's height for a half sine of ``duration_s``)."""
        d = self.reach_m(direction_deg)
        at_com = self.ankle_bound_ns(direction_deg)
        at_push = impulse_bound_ns(self.mass_kg, self.com_height_m, d, self.push_height_m)
        weight = half_sine_weight(duration_s, pendulum_rate(self.com_height_m))
        return at_com, at_push, at_push / weight

    def held_force_bounds_n(self, direction_deg: float) -> tuple[float, float]:
        """(CoM over the ankles, CoM moved to the opposite edge): m·g·d/h (N)."""
        d = self.reach_m(direction_deg)
        back = self.reach_m(direction_deg + 180.0)
        return (held_force_bound_n(self.mass_kg, d, self.push_height_m),
                held_force_bound_n(self.mass_kg, d + back, self.push_height_m))

    def held_force_onset_bound_n(self, direction_deg: float, ramp_s: float, delay_s: float) -> float:
        """What the ankles hold along θ from a standing start: the force ramped over ``ramp_s``, the ZMP at the
        edge ``delay_s`` after its onset, capped by the CoM at the opposite edge (N)."""
        return held_force_onset_bound_n(self.mass_kg, self.com_height_m, self.reach_m(direction_deg),
                                        self.push_height_m, ramp_s, delay_s, self.reach_m(direction_deg + 180.0))


def support_geometry(robot: str, body: str | None) -> SupportGeometry:
    """The bounds' view of ``robot`` standing, pushed at ``body`` (None: its default push point)."""
    _, ctl = build_models(build_scenario({"robot": robot}, "capacity"))
    info = robot_info(ctl, 0.005)
    data = ctl.standing_data()
    mujoco.mj_kinematics(ctl.model, data)
    mujoco.mj_comPos(ctl.model, data)
    height = float(resolve_point(ctl.model, ctl.spec, body, "body").world(data)[2])
    return SupportGeometry(info.mass_kg, info.com_height_m, data.subtree_com[ctl.pelvis][:2].copy(),
                           info.support_polygon_m, height)


def ray_to_edge(origin: FloatArray, polygon: FloatArray, theta: float) -> float:
    """Distance from ``origin`` (inside a convex CCW polygon) to its edge along θ (m)."""
    direction = np.array([math.cos(theta), math.sin(theta)])
    best = math.inf
    for i in range(len(polygon)):
        a, b = polygon[i], polygon[(i + 1) % len(polygon)]
        edge = b - a
        matrix = np.column_stack((direction, -edge))
        if abs(np.linalg.det(matrix)) < 1e-12:
            continue
        t, s = np.linalg.solve(matrix, a - origin)
        if t >= 0.0 and -1e-12 <= s <= 1.0 + 1e-12:
            best = min(best, float(t))
    return best


def _task(args: tuple[str, str, float, CapacitySettings]) -> float:
    return direction_capacity(*args)


def _directions_deg(directions: int) -> FloatArray:
    return np.arange(directions) * 360.0 / directions


def capacity_maps(robot: str, controllers: list[str], requests: list[tuple[int, CapacitySettings]],
                  workers: int | None = None,
                  progress: Callable[[int, int], None] | None = None) -> list[dict[str, object]]:
    """One capacity map per ``(directions, settings)`` request, every map's trials in one pool of processes.

    A slow controller's searches of different maps then run side by side
    instead of one map after the other. ``progress(done, total)`` counts the
    (controller, direction) searches of all the maps together.
    """
    tasks = [(robot, c, float(d), settings) for directions, settings in requests
             for c in controllers for d in _directions_deg(directions)]
    workers = workers or min(len(tasks), os.cpu_count() or 1)
    if workers <= 1:
        values = []
        for i, task in enumerate(tasks):
            values.append(_task(task))
            if progress:
                progress(i + 1, len(tasks))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            values = []
            for i, value in enumerate(pool.map(_task, tasks)):
                values.append(value)
                if progress:
                    progress(i + 1, len(tasks))
    maps, start = [], 0
    for directions, settings in requests:
        count = len(controllers) * directions
        maps.append(_map_document(robot, controllers, directions, settings, values[start:start + count]))
        start += count
    return maps


def capacity_map(robot: str, controllers: list[str], directions: int, settings: CapacitySettings,
                 workers: int | None = None, progress: Callable[[int, int], None] | None = None) -> dict[str, object]:
    """Every controller's capacity in ``directions`` evenly spaced directions, with the physical bounds."""
    return capacity_maps(robot, controllers, [(directions, settings)], workers, progress)[0]


def _map_document(robot: str, controllers: list[str], directions: int, settings: CapacitySettings,
                  values: list[float]) -> dict[str, object]:
    """A map's JSON from its searches' ``values``, controller by controller, direction by direction."""
    directions_deg = _directions_deg(directions)
    per_controller = {c: values[k * directions:(k + 1) * directions] for k, c in enumerate(controllers)}
    geometry = support_geometry(robot, settings.body)
    result: dict[str, object] = {
        "robot": robot,
        "controller": controllers[0],
        "directions_deg": directions_deg.tolist(),
        "controllers": per_controller,
        "unit": settings.unit,
        "push_height_m": geometry.push_height_m,
    }
    if settings.profile == "half-sine":
        bounds = np.array([geometry.impulse_bounds_ns(float(d), settings.duration_s) for d in directions_deg])
        result.update({
            "max_impulse_ns": per_controller[controllers[0]],
            "ankle_bound_ns": bounds[:, 0].tolist(),
            "ankle_bound_at_push_height_ns": bounds[:, 1].tolist(),
            "finite_push_bound_ns": bounds[:, 2].tolist(),
            "push": {"shape": "half-sine", "duration_s": settings.duration_s, "body": settings.body or "default",
                     "at_s": settings.at_s},
            "tolerance_ns": settings.tolerance_ns,
            "max_tested_ns": settings.max_impulse_ns,
        })
    else:
        bounds = np.array([geometry.held_force_bounds_n(float(d)) for d in directions_deg])
        reaction_s = build_scenario({"robot": robot}, "capacity").control_dt_s
        result.update({
            "max_force_n": per_controller[controllers[0]],
            "held_force_bound_n": bounds[:, 0].tolist(),
            "held_force_bound_far_edge_n": bounds[:, 1].tolist(),
            "held_force_onset_bound_n": [geometry.held_force_onset_bound_n(float(d), settings.ramp_s, reaction_s)
                                         for d in directions_deg],
            "push": {"shape": "constant", "duration_s": settings.hold_s, "ramp_s": settings.ramp_s,
                     "body": settings.body or "default", "at_s": settings.at_s},
            "tolerance_n": settings.tolerance_n,
            "max_tested_n": settings.max_force_n,
        })
    return json_ready(result)  # type: ignore[return-value]


#: The bound curves of each profile: (key, line style, label).
_BOUND_CURVES = {
    "N·s": (("ankle_bound_ns", "k--", "ankle bound, push at CoM height"),
            ("ankle_bound_at_push_height_ns", "k:", "ankle bound at the push's height"),
            ("finite_push_bound_ns", "k-.", "… for the push's duration")),
    "N": (("held_force_bound_n", "k--", "held, CoM over the ankles"),
          ("held_force_bound_far_edge_n", "k:", "held, CoM at the opposite edge"),
          ("held_force_onset_bound_n", "k-.", "held from a standing start (ramp, 1 period)")),
}


def polar_plot(result: dict, path: Path) -> None:
    """Every controller's capacity and the physical bounds on one polar plot."""
    plt = _pyplot()
    theta = np.radians(np.array(result["directions_deg"] + [result["directions_deg"][0]]))
    closed = lambda values: np.array(list(values) + [values[0]])  # noqa: E731
    fig = plt.figure(figsize=(6.5, 6.5))
    ax = fig.add_subplot(projection="polar")
    unit = result.get("unit", "N·s")
    for key, style, label in _BOUND_CURVES[unit]:
        ax.plot(theta, closed(result[key]), style, lw=1.0, label=label)
    for name, values in result["controllers"].items():
        ax.plot(theta, closed(values), lw=1.6, label=name)
    ax.set_theta_zero_location("N")  # forward (+x) up
    what = "largest recovered impulse (N·s)" if unit == "N·s" else \
        f"largest force held {result['push']['duration_s']:g} s (N)"
    ax.set_title(f"{result['robot']}, push at {result['push']['body']}: {what}, 0° = forward, 90° = left",
                 fontsize=9)
    ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.1, -0.15))
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def write_capacity(result: dict, out_dir: Path) -> list[Path]:
    """``capacity.png`` then ``capacity.json`` (last: its presence means complete)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plot = out_dir / "capacity.png"
    polar_plot(result, plot)
    path = out_dir / "capacity.json"
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(result, indent=2) + "\n")
    return [plot, path]
