"""The metric vocabulary of DESIGN.md, computed once for run, reproduce, sweep and the tests.

SI units, degrees for angles. Quantities "along the push direction" project
the horizontal motion on d = (cos θ, sin θ) of the disturbance. Deviations
are measured from the value at the disturbance onset, the state before the
first force or contact (:func:`contact_onset_s`); physical quantities come from ground truth, except the ZMP
margin, which DESIGN.md defines on the measured ZMP.

- ``com_settling_time_s``: from the onset until the CoM (along d) stays within
  ±max(5 % of its peak deviation, 1 mm) of its final value; NaN if the robot fell.
- ``com_final_offset_m``: CoM at the end minus CoM at the onset, along d.
- ``zmp_margin_min_m``: smallest signed distance of the measured ZMP inside
  the support polygon (negative outside).
- ``joint_torque_peak_ratio``: the largest torque any joint's actuator applied
  while the floor bore the robot, over its motor's limit (stiff joints are
  constraints that can exceed it: a ratio above 1 is a motion the robot's
  motors could not make).
- ``controller_time_median_us``, ``controller_time_max_us``: the controller
  stage's wall time per control period, its median and its longest (a
  planner that plans every few periods: its planning time).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

#: The metrics of wall-clock time: the only ones two runs of the same scenario may differ in.
TIMING_METRICS = frozenset({"controller_time_median_us", "controller_time_max_us", "tick_time_median_us",
                            "real_time_factor"})

#: Settling band: the larger of this fraction of the peak deviation …
SETTLING_FRACTION = 0.05
#: … and this absolute band (m).
SETTLING_FLOOR_M = 1e-3


def settling_time(time_s: FloatArray, signal: FloatArray, onset_s: float,
                  fraction: float = SETTLING_FRACTION, floor: float = SETTLING_FLOOR_M) -> float:
    """Time from ``onset_s`` until ``signal`` stays within the band around its final value.

    The band is ±max(fraction·peak, floor), peak the largest |signal − signal(onset)|
    after the onset. Returns 0 if it never leaves the band.
    """
    after = time_s >= onset_s
    t, x = time_s[after], signal[after]
    if x.size == 0:
        return math.nan
    peak = float(np.abs(x - x[0]).max())
    band = max(fraction * peak, floor)
    outside = np.flatnonzero(np.abs(x - x[-1]) > band)
    if outside.size == 0:
        return 0.0
    last = outside[-1]
    settled_at = t[last + 1] if last + 1 < t.size else t[-1]
    return float(settled_at - onset_s)


def along(vectors: FloatArray, direction_deg: float) -> FloatArray:
    """Horizontal components of (n, ≥2) vectors along direction θ."""
    theta = math.radians(direction_deg)
    return vectors[:, 0] * math.cos(theta) + vectors[:, 1] * math.sin(theta)


def contact_onset_s(log: Mapping[str, FloatArray], scheduled_s: float) -> float:
    """When the disturbance first touches the robot: ``scheduled_s``, or a ball's first contact if earlier.

    A push acts from its onset; a ball is scheduled for when its centre reaches
    the aimed point, but its surface touches the robot a radius earlier (25 ms
    for the paper's ball at 5 m/s). Its first contact is the first sample
    whose momentum departs from the flight's by more than 0.1 %; the metrics'
    baseline is then the state of the sample before it.
    """
    momentum = log.get("ball_momentum_ns")
    time_s = log["time_s"]
    if momentum is None or not len(momentum):
        return scheduled_s
    speed = np.linalg.norm(momentum, axis=1)
    flying = np.flatnonzero(speed > 0.0)
    if not flying.size:
        return scheduled_s
    launch = momentum[flying[0]]
    changed = np.flatnonzero(np.linalg.norm(momentum[flying[0]:] - launch, axis=1) > 1e-3 * np.linalg.norm(launch))
    if not changed.size:
        return scheduled_s
    first = flying[0] + changed[0]
    return float(min(scheduled_s, time_s[max(first - 1, 0)]))


def _index_at(time_s: FloatArray, t: float) -> int:
    return int(min(np.searchsorted(time_s, t - 1e-9), time_s.size - 1))


def _torque_peak_ratio(log: Mapping[str, FloatArray], limits_nm: FloatArray | None) -> float:
    """Largest |τ|/τ_max of any joint while the floor bears the robot (NaN without limits or samples)."""
    if limits_nm is None:
        return math.nan
    supported = log["contact_force_z_n"] > 0.0  # once airborne and falling, nothing the motors do matters
    if not supported.any():
        return math.nan
    return float((np.abs(log["joint_torques_nm"][supported]) / limits_nm).max())


def compute_metrics(
    log: Mapping[str, FloatArray],
    *,
    direction_deg: float,
    onset_s: float,
    fell: bool,
    infeasible_samples: int,
    wall_time_s: float,
    control_dt_s: float,
    torque_limits_nm: FloatArray | None = None,
) -> dict[str, float | bool]:
    """The metrics of one run from its log (see the module docstring)."""
    time_s = log["time_s"]
    i0 = _index_at(time_s, onset_s)
    com = along(log["com_true_m"], direction_deg)
    pitch = log["torso_pitch_true_rad"]
    roll = log["torso_roll_true_rad"]
    after = slice(i0, None)
    com_dev = np.abs(com[after] - com[i0])
    margin = log["zmp_margin_est_m"]
    finite_margin = margin[np.isfinite(margin)]
    ticks = log["controller_us"]
    simulated = float(time_s[-1] + control_dt_s) if time_s.size else 0.0
    return {
        "fell": bool(fell),
        "torso_pitch_max_deg": math.degrees(float(np.abs(pitch[after] - pitch[i0]).max())),
        "torso_roll_max_deg": math.degrees(float(np.abs(roll[after] - roll[i0]).max())),
        "com_dev_max_m": float(com_dev.max()),
        "com_settling_time_s": math.nan if fell else settling_time(time_s, com, time_s[i0]),
        "com_final_offset_m": float(com[-1] - com[i0]),
        "zmp_margin_min_m": float(finite_margin.min()) if finite_margin.size else -math.inf,
        "qp_infeasible_samples": int(infeasible_samples),
        "joint_torque_peak_ratio": _torque_peak_ratio(log, torque_limits_nm),
        "controller_time_median_us": float(np.median(ticks)) if ticks.size else math.nan,
        "controller_time_max_us": float(np.max(ticks)) if ticks.size else math.nan,
        "tick_time_median_us": float(np.median(log["estimator_us"] + log["controller_us"] + log["ik_us"]))
        if ticks.size else math.nan,
        "real_time_factor": simulated / wall_time_s if wall_time_s > 0 else math.inf,
    }
