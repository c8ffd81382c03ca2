"""Figures of runs: what a person would rather look at than read."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from poise.experiments.metrics import along, contact_onset_s
from poise.io import atomic_output
from poise.physics import capture_point, pendulum_rate
from poise.sim.simulator import RunResult


def _pyplot():  # type: ignore[no-untyped-def]
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, dpi: int = 100) -> None:  # type: ignore[no-untyped-def]
    """Write ``fig`` as a PNG through :func:`poise.io.atomic_output` and close it."""
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    _pyplot().close(fig)


def shade_disturbance(ax, result: RunResult) -> None:  # type: ignore[no-untyped-def]
    """Shade the interval in which the push acts (or mark the ball's impact)."""
    sc = result.scenario
    if sc.push is not None:
        ax.axvspan(sc.push.at_s, sc.push.at_s + sc.push.duration_s, color="0.85", zorder=0)
    if sc.ball is not None:
        ax.axvline(sc.ball.at_s, color="0.6", ls=":", zorder=0)


def plot_run(result: RunResult, path: Path) -> None:
    """CoM, ZMP and capture point along the disturbance, torso angles, and the push force."""
    plt = _pyplot()
    log, sc = result.log, result.scenario
    t = log["time_s"]
    theta = sc.disturbance_direction_deg
    com = along(log["com_true_m"], theta)
    capture = capture_point(com, along(log["com_velocity_true_m_s"], theta), pendulum_rate(result.info.com_height_m))
    polygon = result.info.support_polygon_m
    extent = polygon @ np.array([math.cos(math.radians(theta)), math.sin(math.radians(theta))])
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax = axes[0]
    ax.axhspan(extent.min(), extent.max(), color="#e8f0e8", label="support polygon", zorder=0)
    ax.plot(t, along(log["zmp_est_m"], theta), lw=0.9, label="ZMP (F/T)")
    ax.plot(t, com, lw=1.6, label="CoM")
    ax.plot(t, capture, "--", lw=1.0, label="capture point")
    ax.set_ylabel(f"along {theta:g}° (m)")
    ax.legend(loc="upper right", fontsize=8, ncol=2)
    status = f"FELL at {result.fall_time_s:.2f} s ({result.fall_reason})" if result.fell else "stayed up"
    ax.set_title(f"{sc.robot} / {sc.controller}: {status}", fontsize=10)
    ax = axes[1]
    ax.plot(t, np.degrees(log["torso_pitch_true_rad"]), label="torso pitch")
    ax.plot(t, np.degrees(log["torso_roll_true_rad"]), label="torso roll")
    ax.plot(t, np.degrees(log["torso_pitch_ref_rad"]), ":", label="pitch reference")
    ax.set_ylabel("angle (deg)")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[2]
    ax.plot(t, np.linalg.norm(log["push_force_n"], axis=1), color="C3", label="push force")
    ax.set_ylabel("force (N)")
    ax.set_xlabel("time (s)")
    for a in axes:
        shade_disturbance(a, result)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def overlay_figure(results: Sequence[RunResult], path: Path, title: str) -> None:
    """The paper's figure style: torso orientation and CoM deviation of several controllers, overlaid."""
    plt = _pyplot()
    fig, (ax_pitch, ax_com) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    for result in results:
        log, sc = result.log, result.scenario
        t = log["time_s"]
        i0 = int(np.searchsorted(t, contact_onset_s(log, sc.disturbance_onset_s) - 1e-9))
        i0 = min(i0, t.size - 1)
        pitch = np.degrees(log["torso_pitch_true_rad"] - log["torso_pitch_true_rad"][i0])
        com = along(log["com_true_m"], sc.disturbance_direction_deg)
        label = sc.controller + (" (fell)" if result.fell else "")
        ax_pitch.plot(t, pitch, label=label)
        ax_com.plot(t, com - com[i0], label=label)
    for ax in (ax_pitch, ax_com):
        shade_disturbance(ax, results[0])
        ax.legend(fontsize=8, loc="upper right")
    ax_pitch.set_ylabel("torso pitch change (deg)")
    ax_com.set_ylabel("CoM deviation (m)")
    ax_com.set_xlabel("time (s)")
    ax_pitch.set_title(title, fontsize=10)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
