"""The user API: ``import poise``, a loop a user steps, the pipeline's parts, one error tree."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import poise
from poise.sim.log import CHANNELS

#: Channels that hold wall-clock time: the only ones two identical runs may differ in.
TIMING_CHANNELS = {"estimator_us", "controller_us", "ik_us"}
PAPER_PUSH = {"peak_n": 180.0, "duration_s": 0.1, "at_s": 0.5}


def stepped(scenario: poise.Scenario, controller: str) -> poise.Simulator:
    """The issue's loop, written as a user would."""
    sim = poise.Simulator(scenario)
    pipeline = poise.BalancePipeline(sim.robot, controller=controller)
    readings = sim.reset()
    while not sim.done:
        readings = sim.step(pipeline.step(readings))
    return sim


@pytest.mark.parametrize("actuation", ["series-elastic", "stiff"])
def test_a_loop_the_user_steps_is_poise_run_bit_for_bit(actuation: str) -> None:
    """The Simulator ⇄ BalancePipeline loop gives poise.run's log (every physics channel) and metrics."""
    scenario = poise.Scenario(robot="coman", controller="integrated", duration_s=1.2, push=PAPER_PUSH,
                              actuation=actuation)
    sim = stepped(scenario, "integrated")
    outcome = poise.run(scenario)
    mine = sim.result().log
    assert set(mine) == set(CHANNELS)
    for name in set(CHANNELS) - TIMING_CHANNELS:
        np.testing.assert_array_equal(mine[name], outcome.log[name], err_msg=name)
    timing_free = {k for k in outcome.metrics if not k.endswith("_us") and k != "real_time_factor"}
    assert {k: sim.metrics()[k] for k in timing_free} == pytest.approx({k: outcome.metrics[k] for k in timing_free},
                                                                        nan_ok=True)
    assert sim.metrics()["fell"] == outcome.metrics["fell"]


def test_the_simulator_reports_a_fall_and_stops() -> None:
    """Open loop under the paper's push at the neck: done early, with the fall's time and reason."""
    scenario = poise.Scenario(controller="open-loop", duration_s=4.0, push={**PAPER_PUSH, "body": "neck"})
    sim = stepped(scenario, "open-loop")
    assert sim.done and sim.result().fell and "tilted" in sim.result().fall_reason
    assert sim.time_s < 4.0
    with pytest.raises(RuntimeError, match="once done"):
        sim.step(poise.JointTargets(np.zeros((1, sim.sim_robot.model.nu))))


def test_targets_of_the_wrong_shape_are_refused_by_name() -> None:
    sim = poise.Simulator(poise.Scenario(duration_s=0.1))
    joints = sim.sim_robot.model.nu  # 25 on COMAN
    with pytest.raises(RuntimeError, match="reset"):
        sim.step(poise.JointTargets(np.zeros((1, joints))))
    sim.reset()
    with pytest.raises(ValueError, match=rf"joint targets must be \(1, {joints}\) for series-elastic joints"):
        sim.step(poise.JointTargets(np.zeros((1, 3))))


def test_a_pipeline_holds_the_standing_posture_until_its_first_good_reading() -> None:
    """NaN readings before the start: standing targets, no report; then it starts on a good one."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.5))
    pipeline = poise.BalancePipeline(sim.robot, "zmp")
    good = sim.reset()
    bad = poise.SensorReadings(**{**good.__dict__, "imu_gyro_rad_s": np.full(3, np.nan)})
    standing = pipeline.step(bad)
    assert standing.report is None and not pipeline.started
    np.testing.assert_allclose(standing.positions_rad[0], sim.data.ctrl, atol=1e-12)  # what the servos hold
    targets = pipeline.step(good)
    assert pipeline.started and targets.report is not None and targets.report.state.fault is None
    assert targets.report.ik.reachable and targets.report.ik.position_error_m < 1e-5


def test_the_ik_solution_carries_the_motion_it_commands() -> None:
    """The IK's answer holds the configuration, the joint rates that keep the feet still, and its residual."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.5))
    pipeline = poise.BalancePipeline(sim.robot, "open-loop")
    reference = poise.BodyReference(pipeline.info.standing_pelvis_m + [0.01, 0.0, 0.0],
                                    pipeline.info.standing_torso_pitch_rad, pipeline.info.standing_torso_roll_rad,
                                    pelvis_velocity_m_s=np.array([0.1, 0.0, 0.0]))
    solution = pipeline.ik.solve(reference)
    model = pipeline.model
    np.testing.assert_array_equal(solution.joint_positions_rad, solution.qpos[model.joint_qpos])
    assert solution.qvel[model.root_dof] == pytest.approx(0.1)  # the pelvis moves as asked …
    import mujoco  # … and the soles do not: J_sole · q̇ = 0
    data = mujoco.MjData(model.model)
    data.qpos[:] = solution.qpos
    mujoco.mj_forward(model.model, data)
    jac = np.zeros((3, model.model.nv))
    for foot in model.feet:
        mujoco.mj_jacSite(model.model, data, jac, None, foot.sole_site)
        assert np.abs(jac @ solution.qvel).max() < 1e-6


def test_the_stabilizers_and_the_epsac_core_import_without_mujoco() -> None:
    """control/, epsac/, models/ and the data types need no MuJoCo: import them with MuJoCo made unavailable
    (the whole-body planners too: the pipeline binds their rollouts on the controller's model)."""
    code = ("import sys; sys.modules['mujoco'] = None\n"
            "import poise, poise.types, poise.rotations, poise.physics, poise.epsac, poise.models, poise.control\n"
            "from poise.control.registry import CONTROLLERS\n"
            "print(len(CONTROLLERS), 'mujoco' in sys.modules and sys.modules['mujoco'] is not None)\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["10", "False"]


def test_poise_exports_the_user_api() -> None:
    for name in ("Scenario", "Simulator", "BalancePipeline", "run", "make_controller", "register_controller",
                 "load_robot", "PoiseError", "Stabilizer", "RobotState", "BodyReference", "RobotInfo"):
        assert name in poise.__all__ and getattr(poise, name) is not None
    with pytest.raises(AttributeError, match="no attribute 'Simulation'"):
        poise.Simulation  # noqa: B018 - the old name is gone


def test_one_error_tree_with_the_valid_names() -> None:
    """Bad names and values are PoiseErrors on one line that list what is accepted."""
    with pytest.raises(poise.UnknownNameError, match="available: open-loop, zmp, attitude") as unknown:
        poise.make_controller("zmpp")
    assert isinstance(unknown.value, poise.ConfigError) and isinstance(unknown.value, poise.PoiseError)
    with pytest.raises(poise.ConfigError, match=r"^Scenario: push\.peak_n: Input should be greater than 0"):
        poise.Scenario(push={"peak_n": -1.0, "duration_s": 0.1})
    with pytest.raises(poise.ConfigError, match="^scenario: controller: unknown controller 'nope'; available: open-loop"):
        poise.run({"controller": "nope"})


def test_a_registered_stabilizer_runs_by_name_with_its_metrics() -> None:
    """~10 lines of stabilizer, registered: scenarios accept its name, poise.run gives the metrics."""

    class HoldStill(poise.Stabilizer):
        name = "test-hold-still"

        def _start(self, state: poise.RobotState, info: poise.RobotInfo) -> None:
            pass

        def _step(self, state: poise.RobotState) -> poise.BodyReference:
            return self.standing_reference()

    from poise.control.registry import CONTROLLERS

    try:
        assert poise.register_controller(HoldStill) is HoldStill
        assert poise.register_controller(HoldStill) is HoldStill  # again: no-op
        # 60 N: the standing posture survives it (the paper's 180 N topples it, 1.06 s after the push)
        outcome = poise.run(poise.Scenario(controller="test-hold-still", duration_s=1.0,
                                           push=dict(PAPER_PUSH, peak_n=60.0)))
        assert not outcome.metrics["fell"] and outcome.metrics["com_dev_max_m"] > 0.0
        with pytest.raises(poise.ConfigError, match="taken by HoldStill"):
            poise.register_controller(type("Other", (HoldStill,), {}))
        with pytest.raises(poise.ConfigError, match="not a Stabilizer or WholeBodyPlanner subclass"):
            poise.register_controller(int)  # type: ignore[arg-type]
    finally:
        CONTROLLERS.pop("test-hold-still", None)


@pytest.mark.parametrize("actuation", ["series-elastic", "stiff"])
def test_a_users_wild_targets_never_reach_the_joints(actuation: str) -> None:
    """NaN, 1e308 and far-out-of-range targets from a program of one's own: the last guard holds every joint
    inside its range and speed limit, and counts each period it stepped in."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.1, actuation=actuation))
    sim.reset()
    joints = sim.sim_robot.model.nu
    low, high = sim.sim_robot.joint_range[:, 0], sim.sim_robot.joint_range[:, 1]
    for wild in (np.full((1, joints), np.nan), np.full((1, joints), 1e308), np.full((1, joints), -50.0)):
        sim.step(poise.JointTargets(wild))
    log = sim.result().log
    applied = log["joint_targets_rad"]
    assert np.isfinite(applied).all()
    assert (applied >= low - 1e-12).all() and (applied <= high + 1e-12).all()
    assert log["target_guarded"].sum() == 3
    assert np.isfinite(log["qpos"]).all() and not sim.result().fell


def test_the_stages_name_what_they_were_handed_by_mistake() -> None:
    """Swapped or wrong arguments are one-line ConfigErrors naming the parameter and what it takes."""
    with pytest.raises(poise.ConfigError, match="^scenario: expected a poise.Scenario or a mapping"):
        poise.Simulator("coman")  # type: ignore[arg-type]
    with pytest.raises(poise.ConfigError, match="^scenario: duration_s: Input should be greater than 0"):
        poise.Simulator({"duration_s": -1})
    with pytest.raises(poise.ConfigError, match=r"^BalancePipeline: robot: expected a poise.RobotSetup"):
        poise.BalancePipeline("coman")  # type: ignore[arg-type]
    sim = poise.Simulator({"duration_s": 0.1})
    readings = sim.reset()
    pipeline = poise.BalancePipeline(sim.robot)
    with pytest.raises(poise.ConfigError, match=r"^BalancePipeline.step: readings: expected poise.SensorReadings"):
        pipeline.step(pipeline.standing_targets())  # type: ignore[arg-type]
    with pytest.raises(poise.ConfigError, match=r"^Simulator.step: targets: expected poise.JointTargets"):
        sim.step(readings)  # type: ignore[arg-type]
    with pytest.raises(poise.UnknownNameError, match="unknown controller 'nope'; available: open-loop"):
        poise.BalancePipeline(sim.robot, "nope")


@pytest.mark.parametrize("actuation", ["series-elastic", "stiff"])
def test_a_second_reset_starts_the_same_run_again(actuation: str) -> None:
    """Both stages reset after a run (the stiff motors' targets moved the model, the pipeline has started)
    repeat it bit for bit."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.8, actuation=actuation, push=PAPER_PUSH))
    pipeline = poise.BalancePipeline(sim.robot, "integrated")
    logs = []
    for _ in range(2):
        readings = sim.reset()
        pipeline.reset()
        while not sim.done:
            readings = sim.step(pipeline.step(readings))
        logs.append(sim.result().log)
    for name in ("qpos", "joint_targets_rad", "com_est_m"):
        np.testing.assert_array_equal(logs[0][name], logs[1][name], err_msg=name)


def test_wrong_calls_and_arguments_name_the_parameter() -> None:
    """A positional mapping, a robust strength out of [0, 1], a progress that is no function: one-line ConfigErrors
    naming the parameter (a TypeError, an accepted 2 or NaN, and a TypeError at the first period before)."""
    with pytest.raises(poise.ConfigError, match=r"^Scenario: give the fields by name"):
        poise.Scenario({"duration_s": 1.0})  # type: ignore[misc]
    sim = poise.Simulator({"duration_s": 0.1})
    for strength in (2.0, float("nan"), "0.5", True):
        with pytest.raises(poise.ConfigError, match=r"^robust_strength: must be None or a number in \[0, 1\]"):
            poise.BalancePipeline(sim.robot, "integrated", robust_strength=strength)  # type: ignore[arg-type]
    with pytest.raises(poise.ConfigError, match="^robust_mode: must be None or one of robust, nominal, matched"):
        poise.BalancePipeline(sim.robot, "integrated", robust_mode="robustest")
    with pytest.raises(poise.ConfigError, match="^run: progress: expected a function"):
        poise.run({"duration_s": 0.1}, progress=5)  # type: ignore[arg-type]


@pytest.mark.parametrize("actuation, targets, expected", [
    ("series-elastic", poise.JointTargets([["a"] * 25]), r"joint targets \(JointTargets.positions_rad\) must be a number"),
    ("series-elastic", poise.JointTargets([[0.0] * 25, [0.0]]), r"joint targets \(JointTargets.positions_rad\) must be"),
    ("stiff", poise.JointTargets(np.zeros((1, 25)), np.zeros((1, 3))),
     r"joint target velocities \(JointTargets.velocities_rad_s\) must have the positions' shape \(1, 25\)"),
])
def test_targets_of_the_wrong_kind_are_named(actuation: str, targets: poise.JointTargets, expected: str) -> None:
    """Text, ragged rows and velocities of another shape: a ValueError naming the field (numpy's own before)."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.1, actuation=actuation))
    sim.reset()
    with pytest.raises(ValueError, match=expected):
        sim.step(targets)


@pytest.mark.parametrize("field, value, expected", [
    ("joint_positions_rad", np.zeros(3), r"joint_positions_rad: expected shape \(25,\); got shape \(3,\)"),
    ("imu_quat", np.zeros(3), r"imu_quat: expected shape \(4,\); got shape \(3,\)"),
    ("foot_forces_n", np.zeros(3), r"foot_forces_n: expected shape \(2, 3\); got shape \(3,\)"),
    ("imu_gyro_rad_s", np.array(["a", "b", "c"]), r"imu_gyro_rad_s: expected an array of numbers of shape \(3,\)"),
    ("imu_acc_m_s2", None, r"imu_acc_m_s2: expected an array of numbers"),
])
@pytest.mark.parametrize("started", [False, True])
def test_readings_of_the_wrong_shape_are_named(field: str, value: object, expected: str, started: bool) -> None:
    """A program's readings of the wrong shape or kind: a ConfigError naming the field, before the pipeline starts
    and after (numpy's broadcast errors, an IndexError, a TypeError, or a 3-entry quaternion accepted, before)."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.1))
    readings = sim.reset()
    pipeline = poise.BalancePipeline(sim.robot)
    if started:
        pipeline.step(readings)
    with pytest.raises(poise.ConfigError, match=f"^readings: {expected}"):
        pipeline.step(poise.SensorReadings(**{**readings.__dict__, field: value}))
