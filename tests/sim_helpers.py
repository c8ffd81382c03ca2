"""Shared helpers of the simulation tests: one place that runs a scenario."""

from __future__ import annotations

from functools import lru_cache

from poise.config import build_scenario
from poise.loop import RunOutcome
import poise


def scenario_fields(controller: str = "open-loop", duration_s: float = 3.0, **extra: object) -> dict:
    """Scenario fields for a COMAN run."""
    return {"robot": "coman", "controller": controller, "duration_s": duration_s, **extra}


@lru_cache(maxsize=None)
def _cached(key: str) -> RunOutcome:
    import json

    return poise.run(build_scenario(json.loads(key), "test"))


def run(controller: str = "open-loop", duration_s: float = 3.0, **extra: object) -> RunOutcome:
    """Run (once per test process) the scenario with these fields."""
    import json

    return _cached(json.dumps(scenario_fields(controller, duration_s, **extra), sort_keys=True))


PAPER_PUSH = {"peak_n": 180.0, "duration_s": 0.1, "at_s": 1.0}
