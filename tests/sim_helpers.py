"""Shared helpers of the simulation tests: one place that runs a scenario, one that gives COMAN's RobotInfo."""

from __future__ import annotations

from functools import lru_cache

from poise.config import build_scenario
from poise.loop import RunOutcome
from poise.robot.info import standing_info
from poise.robot.registry import load_robot
from poise.types import RobotInfo
import poise


@lru_cache(maxsize=None)
def coman_info(ts: float = 0.005) -> RobotInfo:
    """COMAN's standing RobotInfo at the control period ``ts`` (s), as the pipeline makes it."""
    return standing_info(load_robot("coman"), ts)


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
