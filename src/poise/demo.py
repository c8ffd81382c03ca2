"""`poise demo`: EPSAC keeps a cart-table's ZMP inside a 0.2 m foot.

The cart-table model (z_c = 0.5 m) starts over the foot centre with a CoM
velocity of 0.3 m/s, as after a push. Robust EPSAC, input the CoM
acceleration and output the ZMP p = x − (z_c/g)·ẍ, brings it back while the
QP keeps the ZMP within ±0.1 m over the whole horizon. The capture point
x + ẋ/ω (ω = √(g/z_c) ≈ 4.43 rad/s) starts at 0.068 m, inside the foot, so
the push is recoverable with the feet flat.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from poise.epsac import Epsac, LinearModel, QpStatus
from poise.models.cart_table import cart_table_model
from poise.physics import capture_point, pendulum_rate


@dataclass(frozen=True)
class DemoResult:
    """Time series of the demo and its summary numbers (SI units)."""

    time_s: np.ndarray
    com_m: np.ndarray
    com_velocity_m_s: np.ndarray
    zmp_m: np.ndarray
    acceleration_m_s2: np.ndarray
    zmp_bound_m: float
    com_height_m: float
    constrained_samples: int
    infeasible_samples: int

    @property
    def zmp_peak_m(self) -> float:
        """Largest |ZMP| over the run."""
        return float(np.abs(self.zmp_m).max())

    @property
    def com_settling_time_s(self) -> float:
        """Time after which |CoM| stays within 1 mm."""
        outside = np.flatnonzero(np.abs(self.com_m) > 1e-3)
        return float(self.time_s[outside[-1] + 1]) if outside.size else 0.0


def run_demo(
    com_height_m: float = 0.5,
    initial_velocity_m_s: float = 0.3,
    foot_half_length_m: float = 0.1,
    duration_s: float = 3.0,
    ts: float = 0.005,
) -> DemoResult:
    """Simulate the cart-table under EPSAC from an initial CoM velocity."""
    plant: LinearModel = cart_table_model(com_height_m, ts)
    # Horizon 0.5 s (N2 = 100 samples): the ZMP output has a zero at +ω, so the
    # prediction must see past 1/ω ≈ 0.23 s; N1 = 0 bounds the current ZMP,
    # which the acceleration applied now already moves (the seed's equation 14).
    mpc = Epsac(plant, n1=0, n2=100, nu=10, robust=True,
                y_min=-foot_half_length_m, y_max=foot_half_length_m)
    x = np.array([0.0, initial_velocity_m_s])
    samples = int(round(duration_s / ts))
    com, vel, zmp, acc = (np.empty(samples) for _ in range(4))
    constrained = infeasible = 0
    for k in range(samples):
        measured_zmp = float(plant.c @ x + plant.d * mpc.u_last)
        u = mpc.step(measured_zmp, 0.0, state=x)
        constrained += mpc.last.status is QpStatus.CONSTRAINED
        infeasible += mpc.last.status is QpStatus.INFEASIBLE
        com[k], vel[k], acc[k] = x[0], x[1], u
        zmp[k] = float(plant.c @ x + plant.d * u)
        x = plant.a @ x + plant.b * u
    return DemoResult(np.arange(samples) * ts, com, vel, zmp, acc, foot_half_length_m, com_height_m, constrained,
                      infeasible)


def plot_demo(result: DemoResult, path: Path) -> None:
    """Write the CoM, ZMP (with the foot's bounds) and acceleration against time as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from poise.io import atomic_output

    fig, (ax_pos, ax_acc) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    ax_pos.axhspan(-result.zmp_bound_m, result.zmp_bound_m, color="0.92", label="support polygon")
    ax_pos.plot(result.time_s, result.zmp_m, label="ZMP")
    ax_pos.plot(result.time_s, result.com_m, label="CoM")
    capture = capture_point(result.com_m, result.com_velocity_m_s, pendulum_rate(result.com_height_m))
    ax_pos.plot(result.time_s, capture, "--", label="capture point")
    ax_pos.set_ylabel("position (m)")
    ax_pos.legend(loc="upper right", fontsize=8)
    ax_pos.set_title("Robust EPSAC on the cart-table: 0.3 m/s initial CoM velocity")
    ax_acc.plot(result.time_s, result.acceleration_m_s2, color="C3")
    ax_acc.set_ylabel("CoM acceleration (m/s²)")
    ax_acc.set_xlabel("time (s)")
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def summary(result: DemoResult, path: Path) -> str:
    """The one-line summary printed by `poise demo`."""
    inside = result.zmp_peak_m <= result.zmp_bound_m + 1e-9
    return (
        f"demo: ZMP peak {result.zmp_peak_m:.4f} m ({'inside' if inside else 'OUTSIDE'} ±{result.zmp_bound_m:.3f} m), "
        f"CoM peak {np.abs(result.com_m).max():.4f} m, settled within 1 mm after {result.com_settling_time_s:.2f} s, "
        f"{result.constrained_samples} constrained and {result.infeasible_samples} infeasible samples; plot: {path}"
    )
