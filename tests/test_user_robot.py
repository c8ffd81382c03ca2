"""Tests of robot spec files (src/poise/robot/user_robot.py) on real models."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from poise.config import build_scenario
from poise.errors import ConfigError
import poise
from poise.robot.registry import SPECS, load_robot
from poise.robot.spec import SpecError
from poise.robot.user_robot import load_robot_spec, servo_problems

COMAN_FILE = SPECS / "coman.yaml"
COMAN_XML = SPECS.parent / "assets" / "coman.xml"


def coman_fields() -> dict:
    """The built-in COMAN spec file's fields, its model path made absolute."""
    fields = yaml.safe_load(COMAN_FILE.read_text())
    fields["model"] = str(COMAN_XML)
    return fields


def write(tmp_path: Path, fields: dict) -> Path:
    """A spec file with these fields."""
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(fields, sort_keys=False))
    return path


def one_line(error: pytest.ExceptionInfo) -> str:
    """The error's message, checked to be one line."""
    message = str(error.value)
    assert "\n" not in message
    return message


def test_missing_fields_are_each_named_on_one_line(tmp_path: Path) -> None:
    """A spec file without torso_body and a foot's sole_site is rejected naming both, on one line."""
    fields = coman_fields()
    del fields["torso_body"]
    del fields["feet"]["left"]["sole_site"]
    with pytest.raises(ConfigError) as error:
        load_robot_spec(write(tmp_path, fields))
    message = one_line(error)
    assert message.startswith(str(tmp_path / "robot.yaml"))
    assert "torso_body: Field required" in message
    assert "feet.left.sole_site: Field required" in message


def test_wrong_and_unknown_fields_are_named(tmp_path: Path) -> None:
    """A negative F/T height, a 5-joint leg and an unknown key are each named with what was given."""
    fields = coman_fields()
    fields["feet"]["right"]["ft_height_m"] = -0.02
    fields["feet"]["left"]["leg_joints"] = fields["feet"]["left"]["leg_joints"][:5]
    fields["pelvis"] = "pelvis"
    with pytest.raises(ConfigError) as error:
        load_robot_spec(write(tmp_path, fields))
    message = one_line(error)
    assert "feet.right.ft_height_m: Input should be greater than 0 (got -0.02)" in message
    assert "feet.left.leg_joints.5: Field required" in message
    assert "pelvis: unknown field" in message


def test_urdf_needs_a_build_section(tmp_path: Path) -> None:
    """A URDF model without `build` is rejected naming it."""
    urdf = tmp_path / "robot.urdf"
    urdf.write_text("<robot name='r'><link name='pelvis'/></robot>")
    fields = coman_fields()
    fields["model"] = "robot.urdf"  # relative to the spec file
    with pytest.raises(ConfigError, match="build is required for a URDF model") as error:
        load_robot_spec(write(tmp_path, fields))
    one_line(error)


def test_missing_model_file_is_named(tmp_path: Path) -> None:
    """A model path that does not exist is named."""
    fields = coman_fields()
    fields["model"] = "nowhere.xml"
    with pytest.raises(ConfigError, match=r"model: no such file .*nowhere\.xml"):
        load_robot_spec(write(tmp_path, fields))


def test_names_the_model_lacks_are_listed(tmp_path: Path) -> None:
    """RobotSpec.check's one line names each body, site and sensor the model does not have."""
    fields = coman_fields()
    fields["torso_body"] = "Chest"
    fields["imu"]["gyro_sensor"] = "gyro"
    with pytest.raises(SpecError) as error:
        load_robot_spec(write(tmp_path, fields))
    message = one_line(error)
    assert "torso_body 'Chest' not in the model" in message
    assert "imu_gyro_sensor 'gyro' not in the model" in message


def test_joints_that_are_not_the_chains_are_refused(tmp_path: Path) -> None:
    """Leg joints out of chain order, a waist missing a joint and a leg root in no leg are each named,
    with the chain the model has."""
    fields = coman_fields()
    left = fields["feet"]["left"]["leg_joints"]
    fields["feet"]["left"]["leg_joints"] = [left[1], left[0], *left[2:]]
    fields["waist_joints"] = ["WaistLat", "WaistSag"]
    fields["leg_root_bodies"] = ["LHipMot", "DWYTorso"]
    with pytest.raises(SpecError) as error:
        load_robot_spec(write(tmp_path, fields))
    message = one_line(error)
    assert ("feet.left.leg_joints must be the joints from the pelvis to the sole, hip first: [LHipSag, LHipLat,"
            " LHipYaw, LKneeSag, LAnkLat, LAnkSag] (got [LHipLat, LHipSag,") in message
    assert "waist_joints must be the joints from the pelvis to the torso, pelvis side first: [WaistLat, WaistSag," \
           " WaistYaw] (got [WaistLat, WaistSag])" in message
    assert "leg_root_bodies: name one body of the right leg" in message


def test_non_position_actuators_are_refused() -> None:
    """An actuator that is not a position servo, and a leg or waist joint left without one, are named."""
    model = mujoco.MjModel.from_xml_path(str(COMAN_XML))
    coman = load_robot("coman")
    assert servo_problems(model, coman) == []
    for joint in ("LKneeSag", "WaistSag"):
        model.actuator_biasprm[model.actuator(joint).id, 1] = 0.0  # a plain gain: not a servo
    problems = servo_problems(model, coman)
    assert "actuator 'LKneeSag' is not a <position> servo (kp > 0) on a joint" in problems
    assert "feet.left.leg_joints: 'LKneeSag' has no position servo" in problems
    assert "waist_joints: 'WaistSag' has no position servo" in problems


def test_a_spec_file_elsewhere_is_a_scenario_robot(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """COMAN's spec copied to a user's folder and named by a relative path: the scenario stores it
    absolute, loads the built-in's spec from it, and the robot stands 3 s open loop."""
    spec_file = write(tmp_path, coman_fields())
    monkeypatch.chdir(tmp_path)
    scenario = build_scenario({"robot": "robot.yaml", "controller": "open-loop", "duration_s": 3.0}, "test")
    assert scenario.robot == str(spec_file.resolve())
    assert load_robot(scenario.robot) == load_robot("coman")
    monkeypatch.chdir(Path(__file__).parent)  # the stored path holds from anywhere
    outcome = poise.run(scenario)
    assert not outcome.result.fell
    com = outcome.result.log["com_true_m"]
    assert np.abs(com - com[0]).max() < 2e-3


def test_a_spec_files_limits_are_what_the_estimator_and_the_last_guard_use(tmp_path: Path) -> None:
    """``limits: {max_gyro_rad_s: 5, max_joint_speed_rad_s: 10}``: a 10 rad/s gyro reading is a fault for this
    robot (not for COMAN's defaults), and its joint targets move at most 10 rad/s."""
    from poise.robot.limits import Limits
    from poise.robot.model import RobotModel
    from poise.robot.plausibility import Plausibility

    fields = coman_fields()
    fields["limits"] = {"max_gyro_rad_s": 5.0, "max_joint_speed_rad_s": 10.0}
    spec = load_robot_spec(write(tmp_path, fields))
    assert spec.limits == Limits(max_gyro_rad_s=5.0, max_joint_speed_rad_s=10.0)
    assert load_robot("coman").limits == Limits()
    sim = poise.Simulator({"robot": str(tmp_path / "robot.yaml"), "duration_s": 0.02})
    readings = sim.reset()
    spinning = poise.SensorReadings(**{**readings.__dict__, "imu_gyro_rad_s": np.array([10.0, 0.0, 0.0])})
    assert "imu_gyro_rad_s" in Plausibility(RobotModel(spec, spec.compile())).fault(spinning)
    default = load_robot("coman")
    assert Plausibility(RobotModel(default, default.compile())).fault(spinning) is None
    sim.step(poise.JointTargets(readings.joint_positions_rad[None, :] + 1.0))  # 1 rad in one 5 ms period
    guarded = sim.result().log["joint_targets_rad"][0]
    holding = poise.BalancePipeline(sim.robot).standing_targets().positions_rad[0]  # what the servos held
    assert np.abs(guarded - holding).max() == pytest.approx(10.0 * 0.005)  # 10 rad/s for one period


def test_a_limit_out_of_range_is_named(tmp_path: Path) -> None:
    fields = coman_fields()
    fields["limits"] = {"max_gyro_rad_s": -1.0}
    with pytest.raises(ConfigError) as error:
        load_robot_spec(write(tmp_path, fields))
    assert "limits.max_gyro_rad_s: Input should be greater than 0" in one_line(error)


@pytest.mark.parametrize("where, value, expected", [
    (("upper_mass_kg",), float("inf"), "upper_mass_kg: Input should be a finite number (got inf)"),
    (("upper_mass_kg",), True, "upper_mass_kg: Input should be a valid number (got True)"),
    (("feet", "left", "ft_height_m"), True, "feet.left.ft_height_m: Input should be a valid number (got True)"),
    (("feet", "left", "sole_x_m"), [-0.07, float("inf")], "feet.left.sole_x_m.1: Input should be a finite number"),
    (("name",), "x" * 900_000, "name: String should have at most 200 characters (got 'xxx"),
    (("torso_body",), ["x" * 900_000], "torso_body: Input should be a valid string (got ['xxx"),
    (("pelvis_body",), "", "pelvis_body: String should have at least 1 character"),
])
def test_spec_numbers_are_finite_and_names_short(tmp_path: Path, where: tuple[str, ...], value: object,
                                                 expected: str) -> None:
    """A spec file's numbers are finite numbers (no bool, NaN or infinity: an infinite mass or sole was read
    before) and its names 1 to 200 characters, each refused on one short line quoting the value short."""
    fields = coman_fields()
    holder = fields
    for key in where[:-1]:
        holder = holder[key]
    holder[where[-1]] = value
    with pytest.raises(ConfigError) as error:
        load_robot_spec(write(tmp_path, fields))
    message = one_line(error)
    assert expected in message and len(message) < 400


def test_a_huge_unknown_key_and_many_problems_stay_short(tmp_path: Path) -> None:
    """A 900 kB unknown key is quoted short; 30 bad waist joints are listed up to the limit, the rest counted."""
    fields = coman_fields()
    fields["k" * 900_000] = 1
    fields["waist_joints"] = [1] * 30
    with pytest.raises(ConfigError) as error:
        load_robot_spec(write(tmp_path, fields))
    message = one_line(error)
    assert "unknown field" in message and "… and 23 more" in message and len(message) < 2000


def test_a_model_name_the_system_refuses_is_no_such_file(tmp_path: Path) -> None:
    """A 300-character file name (longer than a file system takes) is "no such file", quoted short (an
    OSError traceback before)."""
    fields = coman_fields()
    fields["model"] = "m" * 300 + ".xml"
    with pytest.raises(ConfigError, match="model: no such file") as error:
        load_robot_spec(write(tmp_path, fields))
    assert len(one_line(error)) < 500


def test_a_model_that_is_no_mjcf_or_urdf_is_refused_before_mujoco_reads_it(tmp_path: Path) -> None:
    """`model: /etc/passwd` is named by the spec (MuJoCo itself printed a warning on stderr and wrote
    MUJOCO_LOG.TXT in the working folder); a top-level list is no mapping of spec fields."""
    code = ("import sys; from poise.robot.user_robot import load_robot_spec\n"
            "try:\n    load_robot_spec('robot.yaml')\nexcept Exception as e:\n    print(type(e).__name__, e)\n")
    fields = coman_fields()
    fields["model"] = "/etc/passwd"
    write(tmp_path, fields)
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parent.parent / "src")}
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                            timeout=120)
    assert result.stdout.strip().endswith("model: must name an MJCF (.xml) or a URDF (.urdf) file (got '/etc/passwd')")
    assert result.stdout.startswith("ConfigError") and result.stderr == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["robot.yaml"]
    (tmp_path / "robot.yaml").write_text("- 1\n")
    with pytest.raises(ConfigError, match="must be a mapping of robot spec fields, not list"):
        load_robot_spec(tmp_path / "robot.yaml")
