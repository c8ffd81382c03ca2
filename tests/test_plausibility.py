"""Issue 12: no reading, however wrong, puts a non-finite or out-of-range target on a joint."""

from __future__ import annotations

import numpy as np
import pytest

from poise.robot.registry import load_robot
from poise.robot.model import RobotModel
from sim_helpers import run

SPIKES = {
    "velocity 1e308": {"reading": "joint_velocities_rad_s", "kind": "spike", "magnitude": 1e308,
                       "at_s": 0.5, "duration_s": 0.05},
    "gyro 1000 rad/s": {"reading": "imu_gyro_rad_s", "kind": "spike", "magnitude": 1000.0,
                        "at_s": 0.5, "duration_s": 0.05},
}


@pytest.mark.parametrize(("controller", "actuation"), [(c, "series-elastic") for c in
                                                        ("open-loop", "zmp", "integrated", "dcm", "lqr")]
                         + [("integrated", "stiff"), ("attitude", "stiff")])
@pytest.mark.parametrize("spike", sorted(SPIKES))
def test_spikes_are_faults_and_never_reach_a_joint(controller: str, actuation: str, spike: str) -> None:
    outcome = run(controller, duration_s=1.0, sensor_fault=SPIKES[spike], actuation=actuation)
    result, log = outcome.result, outcome.result.log
    assert not result.fell
    assert result.fault_samples == int(log["sensor_fault"].sum()) == 10  # every spiked sample, no other
    targets = log["joint_targets_rad"]
    assert np.isfinite(targets).all()
    joint_range = RobotModel(load_robot("coman"), load_robot("coman").compile()).joint_range
    assert ((targets >= joint_range[:, 0]) & (targets <= joint_range[:, 1])).all()


def test_a_violent_pelvis_push_is_no_fault() -> None:
    """The 180 N push at the pelvis moves the joints fast, within what they can do: 0 false faults."""
    outcome = run("integrated", duration_s=2.0, push={"peak_n": 180.0, "duration_s": 0.1, "body": "pelvis",
                                                      "at_s": 1.0})
    assert not outcome.result.fell
    assert outcome.result.fault_samples == 0 and outcome.result.target_guard_samples == 0
