"""The reproduction's figures: the paper's plots redrawn from poise's runs, and more."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from poise.experiments.capacity import polar_plot
from poise.experiments.metrics import along
from poise.experiments.paper import FIGURES
from poise.experiments.plots import _pyplot, overlay_figure, shade_disturbance
from poise.experiments.video import VideoUnavailable, snapshot_strip, write_video
from poise.io import atomic_output
from poise.physics import capture_point, pendulum_rate


def zmp_figure(results, path: Path, title: str) -> None:  # type: ignore[no-untyped-def]
    """What the paper does not show: the measured ZMP against the polygon's bounds, and the capture point."""
    plt = _pyplot()
    fig, (ax_zmp, ax_cp) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True)
    info = results[0].info
    theta = results[0].scenario.disturbance_direction_deg
    d = np.array([math.cos(math.radians(theta)), math.sin(math.radians(theta))])
    extent = info.support_polygon_m @ d
    omega = pendulum_rate(info.com_height_m)
    for ax in (ax_zmp, ax_cp):
        ax.axhline(extent.max(), color="k", lw=0.8, ls="--")
        ax.axhline(extent.min(), color="k", lw=0.8, ls="--")
        shade_disturbance(ax, results[0])
    for result in results:
        log = result.log
        label = result.scenario.controller + (" (fell)" if result.fell else "")
        ax_zmp.plot(log["time_s"], along(log["zmp_est_m"], theta), lw=0.9, label=label)
        capture = capture_point(along(log["com_true_m"], theta), along(log["com_velocity_true_m_s"], theta), omega)
        ax_cp.plot(log["time_s"], capture, lw=1.0, label=label)
    ax_zmp.set_ylabel("ZMP from F/T (m)")
    ax_cp.set_ylabel("capture point (m)")
    ax_cp.set_xlabel("time (s)")
    ax_cp.set_ylim(extent.min() - 0.1, extent.max() + 0.15)
    ax_zmp.legend(fontsize=7, loc="upper right")
    ax_zmp.set_title(title + "\nZMP and capture point; dashed: the support polygon's edges", fontsize=9)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)


def figure_files(reproduction, out_dir: Path, video: bool) -> list[Path]:  # type: ignore[no-untyped-def]
    """Write every figure of the reproduction into ``out_dir/figures``; returns the paths."""
    folder = Path(out_dir) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for figure in FIGURES:
        results = [reproduction.outcomes[(figure.key, c)].result for c in figure.controllers
                   if (figure.key, c) in reproduction.outcomes]
        if not results:
            continue
        path = folder / f"{figure.key}.png"
        overlay_figure(results, path, figure.title)
        written.append(path)
        path = folder / f"{figure.key}-zmp.png"
        zmp_figure(results, path, figure.title)
        written.append(path)
    written += _ball_media(reproduction, folder, video)
    if reproduction.capacity is not None:
        path = folder / "capacity.png"
        polar_plot(reproduction.capacity, path)
        written.append(path)
    return written


def _ball_media(reproduction, folder: Path, video: bool) -> list[Path]:  # type: ignore[no-untyped-def]
    """Fig. 5's snapshot strips (with and without the stabilizer) and, with --video, MP4s."""
    written = []
    for controller in ("integrated", "open-loop"):
        outcome = reproduction.outcomes.get(("fig5", controller))
        if outcome is None:
            continue
        result = outcome.result
        impact = result.scenario.ball.at_s
        end = result.simulated_s
        times = np.clip(impact + np.array([-0.2, 0.0, 0.15, 0.3, 0.6, 1.0, 2.0]), 0.0, end - 1e-3)
        try:
            written.append(snapshot_strip(result, folder / f"fig5-{controller}.png", times))
            if video:
                written.append(write_video(result, folder / f"fig5-{controller}.mp4"))
        except VideoUnavailable as error:
            (folder / "rendering-unavailable.txt").write_text(f"{error}\n")
    return written
