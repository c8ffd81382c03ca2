"""Shared helpers of the simulation tests: one place that runs a scenario, one that gives COMAN's model, one its
RobotInfo, one that builds a RobotState of COMAN standing, and the mark of the tests that need the Unitree G1."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from poise.config import build_scenario
from poise.loop import RunOutcome
from poise.robot.info import standing_info
from poise.robot.model import RobotModel
from poise.robot.registry import load_robot
from poise.robot.robot_data import RobotDataMissing, example_robot_data_dir
from poise.types import RobotInfo, RobotState
import poise


def _g1_installed() -> bool:
    """Whether the Unitree G1's model (example-robot-data, the robots extra) is installed."""
    try:
        example_robot_data_dir("g1_description")
    except RobotDataMissing:
        return False
    return True


#: Skips a test of the Unitree G1 where its model is not installed.
needs_g1 = pytest.mark.skipif(not _g1_installed(), reason="example-robot-data not installed: pip install 'poise[robots]'")


@lru_cache(maxsize=1)
def coman_model() -> RobotModel:
    """COMAN's model as its spec compiles it (the controller's; the simulated one adds only the run's extras),
    shared: make MjData of it, do not change it."""
    spec = load_robot("coman")
    return RobotModel(spec, spec.compile())


@lru_cache(maxsize=None)
def coman_info(ts: float = 0.005) -> RobotInfo:
    """COMAN's standing RobotInfo at the control period ``ts`` (s), as the pipeline makes it."""
    return standing_info(load_robot("coman"), ts)


def coman_state(**fields: object) -> RobotState:
    """COMAN standing still as a stabilizer reads it, with ``fields`` replaced: the CoM at the origin at its
    standing height, the ZMP under it, the standing polygon, torso and pelvis; 150 N on each foot."""
    info = coman_info()
    standing: dict[str, object] = dict(
        time_s=0.0, com_m=np.array([0.0, 0.0, info.com_height_m]), com_velocity_m_s=np.zeros(3),
        zmp_m=np.zeros(2), support_polygon_m=info.support_polygon_m,
        torso_pitch_rad=info.standing_torso_pitch_rad, torso_roll_rad=info.standing_torso_roll_rad,
        torso_pitch_rate_rad_s=0.0, torso_roll_rate_rad_s=0.0,
        pelvis_position_m=info.standing_pelvis_m.copy(), pelvis_quat=np.array([1.0, 0.0, 0.0, 0.0]),
        foot_loads_n=np.full(2, 150.0), sole_positions_m=np.zeros((2, 3)), joint_positions_rad=np.zeros(1),
        joint_velocities_rad_s=np.zeros(1))
    return RobotState(**{**standing, **fields})  # type: ignore[arg-type]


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
