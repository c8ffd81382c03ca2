"""The task a Dask worker runs: one scenario simulated, returned as a plain dict for the client to record.

It lives in a module of its own so that workers find it by its real name
(``poise.experiments.sweep.task.run_task``), whatever the client ran as
``__main__``, and import nothing of the client's machinery.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
from pathlib import Path

from poise import __version__
from poise.config import Scenario
from poise.experiments.columns import scenario_columns
from poise.sim.log import CHANNELS


def run_task(run_id: str, fields: dict, save_log: bool = False) -> dict:
    """Simulate one scenario on a worker; a plain dict of its parameters, metrics and status.

    Never raises for a failing run: the error's type and message go into
    ``error`` with ``status = 'error'``. With ``save_log`` the dict also
    carries the time series (``log``) for the client to write.
    """
    # the simulation, only on the worker: the client (and every `poise` command's parser) does not load it
    from poise.experiments.run import json_ready, metrics_record
    from poise.loop import run

    started = time.perf_counter()
    record: dict[str, object] = {"run_id": run_id, "parameters": {}, "metrics": {}, "status": "ok", "error": None}
    try:
        scenario = Scenario.model_validate(fields)
        record["parameters"] = scenario_columns(scenario)
        outcome = run(scenario)
        record["metrics"] = metrics_record(outcome)
        if save_log:
            result = outcome.result
            record["log"] = dict(result.log)
            record["log_metadata"] = json_ready({
                "scenario": scenario.model_dump(), "channels": {k: v[1] for k, v in CHANNELS.items()},
                "fell": result.fell, "fall_time_s": result.fall_time_s, "fall_reason": result.fall_reason,
                "run_id": run_id})
    except Exception as error:  # noqa: BLE001 - a failing run is a result, not a crash of the sweep
        frame = traceback.extract_tb(error.__traceback__)[-1:] or None
        where = f" (at {Path(frame[0].filename).name}:{frame[0].lineno})" if frame else ""
        message = " | ".join(str(error).splitlines())
        record["status"] = "error"
        record["error"] = f"{type(error).__name__}: {message}{where}"
    record["wall_time_s"] = time.perf_counter() - started
    record["poise_version"] = __version__
    record["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return record
