"""A sweep's figures: survival and settling against each mismatch factor, or the study its grid makes.

:func:`study_figures` draws any sweep's ``runs`` table; :func:`sweep_figures`
(``poise sweep --figures``) picks the study a plan is: robust against nominal
modes (:mod:`poise.experiments.robust_vs_penalty`), the controllers against
the open loop under mismatch (:mod:`poise.experiments.versus_open_loop`) or
on a ladder of push peaks (:mod:`poise.experiments.no_harm`), else survival
against the factors alone.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from poise.experiments.columns import scenario_columns
from poise.experiments.no_harm import no_harm_report
from poise.experiments.plots import _pyplot
from poise.experiments.robust_vs_penalty import robust_vs_penalty_report
from poise.experiments.sweep.plan import SweepPlan
from poise.experiments.sweep.schema import SweepError
from poise.experiments.versus_open_loop import versus_open_loop_report
from poise.io import atomic_output


def study_figures(db_path: str | Path, out_dir: str | Path, factors: Sequence[str] | None = None) -> list[Path]:
    """Survival rate and mean settling time per controller against each mismatch factor.

    Reads the ``runs`` table (rows with status 'ok'); for every factor column
    (default: each ``mismatch_*`` column with more than one value) and every
    level of it, the survival rate is the fraction of runs at that level that
    did not fall and the settling time the mean ``com_settling_time_s`` of
    those that stayed up, both over every other parameter. Writes
    ``out_dir/robustness.png`` (a column per factor) and returns its path.

    Raises:
        SweepError: no table, or no factor that varies.
    """
    connection = sqlite3.connect(Path(db_path))
    connection.row_factory = sqlite3.Row
    try:
        rows = [dict(r) for r in connection.execute("SELECT * FROM runs WHERE status = 'ok'")]
    except sqlite3.OperationalError:
        raise SweepError(f"{db_path}: no table 'runs'") from None
    finally:
        connection.close()
    if factors is None:
        columns = [c for c in (rows[0] if rows else {}) if c.startswith(("mismatch_", "sensors_"))]
        factors = [c for c in columns if len({r[c] for r in rows}) > 1]
    if not factors:
        raise SweepError(f"{db_path}: no mismatch factor varies in the finished runs; nothing to draw")
    # One line per controller, and per SVD-extension strength when the study varies it.
    by_robust = "robust_strength" in rows[0] and len({r["robust_strength"] for r in rows}) > 1
    series = sorted({(r["controller"], r["robust_strength"] if by_robust else None) for r in rows},
                    key=lambda k: (k[0], -1.0 if k[1] is None else k[1]))
    plt = _pyplot()
    fig, axes = plt.subplots(2, len(factors), figsize=(4.2 * len(factors), 6.4), squeeze=False, sharey="row")
    for j, factor in enumerate(factors):
        levels = sorted({r[factor] for r in rows if r[factor] is not None})
        for controller, strength in series:
            label = controller if not by_robust or (strength is None and controller == "open-loop") else \
                f"{controller}, robust {strength if strength is not None else 'default'}"
            survival, settling = [], []
            for level in levels:
                at = [r for r in rows if r["controller"] == controller and r[factor] == level
                      and (not by_robust or r["robust_strength"] == strength)]
                up = [r for r in at if not r["fell"]]
                survival.append(100.0 * len(up) / len(at) if at else np.nan)
                times = [r["com_settling_time_s"] for r in up if r["com_settling_time_s"] is not None]
                settling.append(float(np.mean(times)) if times else np.nan)
            style = "o--" if by_robust and strength == 0.0 else "o-"
            reference = {"color": "k", "lw": 2.0} if controller == "open-loop" else {}  # what a controller must beat
            axes[0, j].plot(levels, survival, style, label=label, **reference)
            axes[1, j].plot(levels, settling, style, label=label, **reference)
        title = factor.removeprefix("mismatch_").removeprefix("sensors_").replace("_", " ")
        axes[0, j].set_title(title)
        axes[1, j].set_xlabel(f"{title} (× nominal)" if factor.startswith("mismatch_") else title)
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("survival rate (%)")
    axes[0, 0].set_ylim(-5, 105)
    axes[1, 0].set_ylabel("mean CoM settling time (s)\n(runs that stayed up)")
    axes[0, -1].legend(fontsize=7, loc="lower right")
    fig.suptitle(f"{len(rows)} runs: survival and settling per controller against each factor")
    fig.tight_layout()
    path = Path(out_dir) / "robustness.png"
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return [path]


def sweep_figures(plan: SweepPlan, db_path: Path, out_dir: Path) -> list[Path]:
    """The study's figures, by what the plan varies.

    The robust mode: robust against nominal and λ-matched nominal
    (:mod:`poise.experiments.robust_vs_penalty`). With the open loop among the
    controllers, a mismatch or sensing factor: survival against the factors
    and each controller against the open loop
    (:mod:`poise.experiments.versus_open_loop`); else the push's peak: the
    no-harm report (:mod:`poise.experiments.no_harm`). Otherwise survival
    against the factors alone (:func:`study_figures`).
    """
    if len({run.scenario.robust_mode for run in plan.runs}) > 1:  # robust vs nominal vs λ-matched nominal
        return robust_vs_penalty_report(db_path, out_dir)
    controllers = {run.scenario.controller for run in plan.runs}
    peaks = {run.scenario.push.peak_n for run in plan.runs if run.scenario.push is not None}
    if "open-loop" in controllers and len(controllers) > 1:
        columns = [scenario_columns(run.scenario) for run in plan.runs]
        if any(len({c[k] for c in columns}) > 1 for k in columns[0] if k.startswith(("mismatch_", "sensors_"))):
            return study_figures(db_path, out_dir) + versus_open_loop_report(db_path, out_dir)
        if len(peaks) > 1:
            return no_harm_report(db_path, out_dir)
    return study_figures(db_path, out_dir)
