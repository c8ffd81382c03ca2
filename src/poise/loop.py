"""``poise.run``: one scenario through the closed loop, Simulator ⇄ BalancePipeline, with its metrics."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.config import Scenario, as_scenario
from poise.control.base import Stabilizer
from poise.errors import ConfigError
from poise.pipeline import BalancePipeline
from poise.sim.simulator import RunResult, Simulator, run_metrics

#: Control periods between two calls of a run's progress callback.
PROGRESS_EVERY = 100


@dataclass(frozen=True, eq=False)
class RunOutcome:
    """A run and its metrics (the keys of shared/DESIGN.md's metric contract, SI units, degrees)."""

    result: RunResult
    metrics: dict[str, float | bool]

    @property
    def log(self) -> dict[str, NDArray[np.float64]]:
        """The run's log: every channel of :data:`poise.sim.log.CHANNELS`, one row per control period."""
        return self.result.log


def run(scenario: Scenario | Mapping[str, object], controller: Stabilizer | None = None,
        progress: Callable[[float], None] | None = None) -> RunOutcome:
    """Simulate ``scenario`` under its controller and measure the run.

    The loop is the one a user can write themselves::

        sim = Simulator(scenario)
        pipeline = BalancePipeline(sim.robot, scenario.controller)
        readings = sim.reset()
        while not sim.done:
            readings = sim.step(pipeline.step(readings))

    Args:
        scenario: a validated scenario, or its fields as a mapping (validated here).
        controller: a stabilizer to run instead of a new ``scenario.controller``.
        progress: called with the simulated time (s) every :data:`PROGRESS_EVERY` periods and at the end.

    Raises:
        poise.errors.ConfigError: scenario fields out of range (one line naming the field), a progress that
            is no function.
    """
    scenario = as_scenario(scenario)
    if progress is not None and not callable(progress):
        raise ConfigError(f"run: progress: expected a function of the simulated time, or None; got {type(progress).__name__}")
    sim = Simulator(scenario)
    pipeline = BalancePipeline(sim.robot, controller if controller is not None else scenario.controller,
                               robust_strength=scenario.robust_strength, robust_mode=scenario.robust_mode)
    readings = sim.reset()
    periods = 0
    while not sim.done:
        readings = sim.step(pipeline.step(readings))
        if progress is not None and periods % PROGRESS_EVERY == 0:
            progress(sim.time_s)
        periods += 1
    if progress is not None:
        progress(sim.time_s)
    result = sim.result(pipeline.info)
    return RunOutcome(result, run_metrics(result))
