"""One scenario from configuration to files: simulate, measure, write."""

from __future__ import annotations

import json
import math
import shutil
import tempfile
from pathlib import Path

import yaml

from poise.experiments.plots import plot_run
from poise.loop import RunOutcome
from poise.sim.log import CHANNELS, save_log


def json_ready(value: object) -> object:
    """NaN and infinities become null (JSON has neither); numpy scalars become Python numbers."""
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if hasattr(value, "item"):
        value = value.item()  # numpy scalar
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def metrics_record(outcome: RunOutcome) -> dict[str, object]:
    """The metrics plus how the run ended, ready for JSON."""
    result = outcome.result
    record = dict(outcome.metrics)
    record["fall_time_s"] = result.fall_time_s
    record["fall_reason"] = result.fall_reason
    record["sensor_fault_samples"] = result.fault_samples
    record["target_guard_samples"] = result.target_guard_samples
    return json_ready(record)  # type: ignore[return-value]


def write_run(outcome: RunOutcome, out_dir: Path) -> list[Path]:
    """Write ``log.npz``, ``scenario.yaml``, ``metrics.json`` and ``plot.png`` into ``out_dir``.

    Everything is written into a staging folder first and moved into place at
    the end, so an interrupted run leaves no partial set behind.
    """
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    names = ["log.npz", "scenario.yaml", "plot.png", "metrics.json"]
    with tempfile.TemporaryDirectory(prefix=".poise-", dir=out_dir.parent) as staging:
        stage = Path(staging)
        result = outcome.result
        metadata = {"scenario": result.scenario.model_dump(), "channels": {k: v[1] for k, v in CHANNELS.items()},
                    "fell": result.fell, "fall_time_s": result.fall_time_s, "fall_reason": result.fall_reason}
        save_log(stage / "log.npz", result.log, json_ready(metadata))  # type: ignore[arg-type]
        (stage / "scenario.yaml").write_text(yaml.safe_dump(result.scenario.model_dump(), sort_keys=False))
        plot_run(result, stage / "plot.png")
        (stage / "metrics.json").write_text(json.dumps(metrics_record(outcome), indent=2) + "\n")
        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for name in names:  # metrics.json last: its presence says the set is complete
            target = out_dir / name
            shutil.move(str(stage / name), target)
            written.append(target)
    return written
