"""PAL's Talos from example-robot-data, a robot poise ships no spec for, as a user's spec file
(examples/talos_urdf.yaml): it loads, and it stands, unpushed and after a modest push.

Talos differs from COMAN and G1 where a new robot would: meshes in subfolders with two
``base_link.STL``, two waist joints (yaw, pitch), hips in yaw-roll-pitch order, grippers
whose zero is a joint limit. Skipped without example-robot-data (``pip install 'poise[robots]'``).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from poise.config import build_scenario
import poise
from poise.robot.registry import load_robot
from poise.robot.robot_data import RobotDataMissing, example_robot_data_dir

TALOS = Path(__file__).resolve().parent.parent / "examples" / "talos_urdf.yaml"

try:
    example_robot_data_dir("talos_data")
except RobotDataMissing:
    pytest.skip("example-robot-data not installed: pip install 'poise[robots]'", allow_module_level=True)


def test_talos_loads_with_both_base_link_meshes() -> None:
    """The spec checks; the torso's and the gripper's base_link.STL are two meshes of different sizes."""
    model = load_robot(TALOS).compile()
    assert model.nu == 32
    assert float(model.body_subtreemass[model.body("base_link").id]) == pytest.approx(90.27, abs=0.01)
    sizes = [model.mesh_vertnum[model.mesh(name).id] for name in ("torso_base_link", "gripper_base_link")]
    assert sizes[0] != sizes[1]
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_MESH, "base_link") == -1


def test_talos_stands_open_loop() -> None:
    """Unpushed for 2 s open loop: no fall, CoM within 1 mm, no joint target guarded."""
    outcome = poise.run(build_scenario({"robot": str(TALOS), "controller": "open-loop", "duration_s": 2.0}, "t"))
    com = outcome.result.log["com_true_m"]
    assert not outcome.result.fell
    assert np.abs(com - com[0]).max() < 1e-3
    assert outcome.result.target_guard_samples == 0


@pytest.mark.parametrize("controller", ["zmp", "integrated"])
def test_talos_recovers_from_a_modest_pelvis_push(controller: str) -> None:
    """300 N for 0.1 s at the pelvis (19 N·s, 0.21 m/s on 90 kg): zmp and integrated stay up and settle."""
    push = {"peak_n": 300.0, "duration_s": 0.1, "at_s": 0.5, "body": "pelvis"}
    outcome = poise.run(build_scenario({"robot": str(TALOS), "controller": controller, "duration_s": 3.0,
                                           "push": push}, "t"))
    assert not outcome.result.fell
    assert outcome.metrics["com_dev_max_m"] < 0.04
    assert abs(outcome.metrics["com_final_offset_m"]) < 0.01


def test_talos_stands_a_neck_push_the_standing_posture_stands() -> None:
    """300 N for 0.1 s at the neck (19 N·s high on a 90 kg robot): the open loop stands it, so integrated must,
    its CoM moving less (measured 3.4 against 7.5 cm) and its trunk back within 2° of upright 3 s after
    the push (1.1°; the first-order return's time constant is about 1 s).

    With the three-mass compensation's pelvis acceleration fed forward, integrated fell here (trunk
    pitched 35°, ZMP at the heel): :mod:`poise.control.integrated`. Its pitch loop, bounded by the trunk's
    reaction on the ZMP, now lets the trunk turn 13° with the push (1° unbounded, the CoM then 4.1 cm).
    """
    push = {"peak_n": 300.0, "duration_s": 0.1, "at_s": 1.0, "body": "neck"}
    runs = {c: poise.run(build_scenario({"robot": str(TALOS), "controller": c, "duration_s": 4.0, "push": push}, "t"))
            for c in ("open-loop", "integrated")}
    assert not any(outcome.result.fell for outcome in runs.values())
    ours, theirs = runs["integrated"], runs["open-loop"]
    assert ours.metrics["com_dev_max_m"] < theirs.metrics["com_dev_max_m"]
    pitch = np.degrees(ours.result.log["torso_pitch_true_rad"])
    assert abs(pitch[-1] - pitch[0]) < 2.0
