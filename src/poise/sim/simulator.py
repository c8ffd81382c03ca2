"""The simulated robot, stepped one control period at a time: physics, disturbances, sensors, truth.

:class:`Simulator` is the robot side of the closed loop; a
:class:`~poise.pipeline.BalancePipeline` (or a user's own controller) is the
other. Physics runs at ``physics_dt_s``; each :meth:`Simulator.step` is one
control period:

1. the targets go through the last guard
   (:class:`~poise.robot.target_guard.TargetGuard`: finite, within the joint
   ranges, at most the maximum joint speed; for stiff joints on every physics
   step's constraint target) to the actuators;
2. ``mj_step2`` with the disturbances of this instant, then the remaining
   physics steps of the period with ``mj_step``;
3. ground truth of the period's first instant (kinematics after ``mj_step1``,
   contact forces of the same contacts after ``mj_step2``) for the log and the
   fall classifier;
4. ``mj_step1`` of the next period: kinematics, contacts and the
   position/velocity sensors of its state (encoders, IMU orientation and
   gyro); the ankle F/T sensors and the accelerometer are acceleration-stage
   sensors and come from the previous physics step (1 ms old at 1 kHz, like a
   sensor's latency). Those readings, through the sensor model (noise, delay,
   faults), are what ``step`` returns.

The simulated robot and the controller's model are separate MuJoCo models:
nothing the simulator knows reaches a controller except the readings.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.config import Scenario, as_scenario
from poise.epsac.validation import as_float_array
from poise.errors import ConfigError
from poise.experiments.metrics import compute_metrics, contact_onset_s
from poise.geometry import signed_distance
from poise.robot.actuation import StiffJoints, add_stiff_joints
from poise.robot.info import standing_info
from poise.robot.model import RobotModel
from poise.robot.registry import load_robot
from poise.robot.spec import per_spec
from poise.robot.sensors import SensorReader
from poise.robot.servo import ServoCommand
from poise.robot.target_guard import TargetGuard
from poise.sim.disturbances import Ball, Push, add_ball, resolve_point
from poise.sim.falls import FallClassifier
from poise.sim.log import CHANNELS, RunLog
from poise.sim.mismatch import apply_mismatch
from poise.sim.sensor_model import SensorModel
from poise.sim.truth import TrueState, TruthProbe
from poise.types import BodyReference, JointTargets, RobotInfo, RobotSetup, SensorReadings, StepReport

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RunResult:
    """The outcome of one run.

    Attributes:
        scenario: what was run.
        log: every channel of :data:`poise.sim.log.CHANNELS`, one row per control period.
        fell: whether the robot fell; fall_time_s and fall_reason say when and how.
        info: what the controller knew of the robot.
        wall_time_s: wall-clock time of the loop.
    """

    scenario: Scenario
    log: dict[str, FloatArray]
    fell: bool
    fall_time_s: float | None
    fall_reason: str | None
    info: RobotInfo
    wall_time_s: float

    @property
    def infeasible_samples(self) -> int:
        """Control periods in which the stabilizer's QP was infeasible."""
        return int(np.count_nonzero(self.log["qp_infeasible"] > 0))

    @property
    def fault_samples(self) -> int:
        """Control periods whose readings the estimator flagged faulty (the stabilizer held its reference)."""
        return int(np.count_nonzero(self.log["sensor_fault"] > 0))

    @property
    def target_guard_samples(self) -> int:
        """Control periods in which the last guard changed a joint target."""
        return int(np.count_nonzero(self.log["target_guarded"] > 0))

    @property
    def simulated_s(self) -> float:
        """Simulated time covered by the log (s)."""
        return float(self.log["time_s"][-1] + self.scenario.control_dt_s) if len(self.log["time_s"]) else 0.0


def build_models(scenario: Scenario) -> tuple[RobotModel, RobotModel]:
    """(simulated robot with any ball, the controller's model of the robot).

    The simulated model is compiled once per process for each timestep, ball
    and actuation (:func:`~poise.robot.spec.per_spec`); each call gets its own copy, then mismatched.
    """
    spec = load_robot(scenario.robot)
    controller_robot = RobotModel(spec, spec.compile())
    ball = scenario.ball
    variant = ("simulated", float(scenario.physics_dt_s).hex(), None if ball is None else ball.model_dump_json(),
               scenario.actuation)
    compiled = per_spec(spec, variant, lambda: _simulated_model(scenario, controller_robot))
    sim_robot = RobotModel(spec, copy.copy(compiled))
    apply_mismatch(sim_robot, scenario.mismatch)
    return sim_robot, controller_robot


def _simulated_model(scenario: Scenario, controller_robot: RobotModel) -> mujoco.MjModel:
    """The simulated robot's model as compiled: the scenario's timestep, any ball, any stiff motors."""
    model_spec = controller_robot.spec.model_spec()
    model_spec.option.timestep = scenario.physics_dt_s
    if scenario.ball is not None:
        add_ball(model_spec, scenario.ball)
    if scenario.actuation == "stiff":
        add_stiff_joints(model_spec, controller_robot.actuated_joints,
                         controller_robot.stand_qpos[controller_robot.joint_qpos])
    return model_spec.compile()


class Simulator:
    """One scenario's simulated robot, stepped one control period at a time.

    ``reset()`` returns the first readings; ``step(targets)`` applies one
    control period's joint targets and returns the next readings; ``done``
    says when the run is over (its duration reached with the robot at rest on
    its feet, or the robot fell: :mod:`poise.sim.falls`);
    ``result()`` and ``metrics()`` give the log and its metrics::

        sim = Simulator(scenario)
        pipeline = BalancePipeline(sim.robot, controller="integrated")
        readings = sim.reset()
        while not sim.done:
            readings = sim.step(pipeline.step(readings))
        sim.metrics()["fell"]

    Args:
        scenario: the scenario, or its fields (validated here): robot, timing, disturbances, mismatch, sensors.

    Attributes:
        robot: the robot as a controller connects to it (its spec, periods and actuation).
        sim_robot: the simulated robot (mismatched, with any ball and stiff motors).
    """

    def __init__(self, scenario: Scenario | Mapping[str, object]) -> None:
        self.scenario = scenario = as_scenario(scenario)
        self.sim_robot, self._nominal = build_models(scenario)
        self.robot = RobotSetup(self._nominal.spec, scenario.control_dt_s, scenario.physics_dt_s, scenario.actuation)
        model, spec = self.sim_robot.model, self.sim_robot.spec
        self.push = (
            Push(scenario.push, resolve_point(model, spec, scenario.push.body, "push.body"))
            if scenario.push is not None else None
        )
        self.ball = (
            Ball(scenario.ball, model, resolve_point(model, spec, scenario.ball.body, "ball.body"))
            if scenario.ball is not None else None
        )
        self._ticks = int(round(scenario.duration_s / scenario.control_dt_s))
        self._built_eq_data = self.sim_robot.model.eq_data.copy()  # the stiff motors' targets move it during a run
        self.data: mujoco.MjData | None = None

    @cached_property
    def info(self) -> RobotInfo:
        """What a controller knows of the robot: from its nominal model, as a pipeline computes it."""
        return standing_info(self._nominal.spec, self.scenario.control_dt_s)

    def reset(self) -> SensorReadings:
        """Stand the robot up, its servos holding the standing posture; the first readings (again: a new run)."""
        sc, sim = self.scenario, self.sim_robot
        sim.model.eq_data[:] = self._built_eq_data
        self.data = data = sim.standing_data()
        if self.ball is not None:
            self.ball.place(data)
            mujoco.mj_forward(sim.model, data)
        self._reader = SensorReader(sim)
        self._sensors = SensorModel(sc.sensors, sc.sensor_fault, sc.control_dt_s, sc.seed)
        self._stiff = StiffJoints(sim) if sc.actuation == "stiff" else None
        if self._stiff is None:
            nominal = self._nominal  # the servo targets of the standing posture depend on the spec alone
            data.ctrl[:] = per_spec(nominal.spec, "standing servo targets",
                                    lambda: ServoCommand(nominal).targets(nominal.stand_qpos))
        self._guard = self._target_guard(data)
        self._probe = TruthProbe(sim)
        self._falls = FallClassifier(sim, self._probe, data)
        self._rest_ticks = int(round(self._falls.limits.rest_wait_s / sc.control_dt_s))
        self._log = RunLog(self._ticks + self._rest_ticks, sim.model.nu, sim.model.nq)
        self._tick = 0
        self._at_rest = False  # checked once the duration is over
        self.fall_time_s: float | None = None
        self.fall_reason: str | None = None
        self._started = time.perf_counter()
        self._wall_s = 0.0
        return self._begin_period()

    @property
    def done(self) -> bool:
        """Whether the run is over: its duration simulated and the robot at rest on its feet, or fallen
        (:class:`~poise.sim.falls.FallLimits`: a robot still on a sole's edge at the end goes on until it
        comes to rest, or falls)."""
        return self.data is not None and (self.fall_reason is not None or (self._tick >= self._ticks and self._at_rest))

    @property
    def time_s(self) -> float:
        """Simulated time now (s)."""
        return float(self.data.time) if self.data is not None else 0.0

    def step(self, targets: JointTargets) -> SensorReadings:
        """One control period under ``targets``; the readings of the next period's start.

        Raises:
            RuntimeError: before :meth:`reset`, or after the run is ``done``.
            ConfigError: targets that are no JointTargets.
            ValueError: targets of the wrong shape for this robot and actuation.
        """
        if self.data is None or self.done:
            raise RuntimeError("Simulator.step needs reset() first, and no step once done")
        if not isinstance(targets, JointTargets):
            raise ConfigError(f"Simulator.step: targets: expected poise.JointTargets (what BalancePipeline.step"
                              f" returns), got {type(targets).__name__}")
        sc, sim, data, stiff = self.scenario, self.sim_robot, self.data, self._stiff
        guarded_before = self._guard.interventions
        commands = self._commands(targets)
        now = float(data.time)
        force = self._disturb(data)
        mujoco.mj_step2(sim.model, data)
        if stiff is not None:
            stiff.limit(data)
        contacts = self._probe.floor_contacts(data)
        zmp_true, force_z = self._probe.contact_pressure(data, contacts)  # forces of the same instant
        truth = self._truth_now.with_contact(zmp_true, force_z)
        self._record(now, truth, targets, data.ctrl.copy() if stiff is None else commands[-1],
                     self._guard.interventions > guarded_before, force)
        self._tick += 1
        self.fall_reason = self._falls.check(data, truth, contacts)
        if self.fall_reason is None and self._tick >= self._ticks:
            unrest = self._falls.unrest(data, truth, contacts)
            self._at_rest = unrest is None
            if unrest is not None and self._tick >= self._ticks + self._rest_ticks:
                self.fall_reason = f"not at rest {self._falls.limits.rest_wait_s:g} s after the run's end: {unrest}"
        if self.fall_reason is not None:
            self.fall_time_s = now
        else:
            for step in range(1, sc.substeps):
                if stiff is not None:
                    stiff.hold(commands[step - 1])
                    stiff.save(data)
                self._disturb(data)
                mujoco.mj_step(sim.model, data)
                if stiff is not None:
                    stiff.limit(data)
            if stiff is not None:  # the next period's first step, whose constraints mj_step1 builds
                stiff.hold(commands[-1])
        if self.done:
            self._wall_s = time.perf_counter() - self._started
            return self._readings
        return self._begin_period()

    def result(self, info: RobotInfo | None = None) -> RunResult:
        """The run so far: its log, how it ended, and ``info`` (default: :attr:`info`)."""
        if self.data is None:
            raise RuntimeError("Simulator.result needs reset() first")
        wall = self._wall_s if self.done else time.perf_counter() - self._started
        return RunResult(scenario=self.scenario, log=self._log.arrays(), fell=self.fall_reason is not None,
                         fall_time_s=self.fall_time_s, fall_reason=self.fall_reason,
                         info=info if info is not None else self.info, wall_time_s=wall)

    def metrics(self) -> dict[str, float | bool]:
        """The run's metrics (:func:`poise.experiments.metrics.compute_metrics`)."""
        return run_metrics(self.result())

    def _begin_period(self) -> SensorReadings:
        """``mj_step1`` of the period now starting: its ground-truth kinematics, and its readings."""
        data = self.data
        if self._stiff is not None:
            self._stiff.save(data)
        mujoco.mj_step1(self.sim_robot.model, data)
        self._truth_now = self._probe.read(data, contact=(np.full(2, np.nan), 0.0))  # kinematics of this instant
        self._qpos_now = data.qpos.copy()
        self._readings = self._sensors.deliver(self._reader.read(data))
        return self._readings

    def _commands(self, targets: JointTargets) -> list[FloatArray]:
        """Send ``targets`` to the actuators through the last guard: the servos' targets now (series-elastic;
        returns []), or the stiff motors' constraint targets, one per physics step of the period (returned)."""
        sc, nu = self.scenario, self.sim_robot.model.nu
        positions = as_float_array("joint targets (JointTargets.positions_rad)", targets.positions_rad)
        rows = positions.shape[0] if positions.ndim == 2 else 0
        allowed = (1,) if self._stiff is None else (1, sc.substeps)
        if positions.ndim != 2 or positions.shape[1] != nu or rows not in allowed:
            raise ValueError(f"joint targets must be ({' or '.join(str(k) for k in allowed)}, {nu}) for "
                             f"{sc.actuation} joints; got shape {positions.shape}")
        if self._stiff is None:
            self.data.ctrl[:] = self._guard(positions[0])
            return []
        velocities = np.zeros_like(positions) if targets.velocities_rad_s is None else as_float_array(
            "joint target velocities (JointTargets.velocities_rad_s)", targets.velocities_rad_s)
        if velocities.shape != positions.shape:
            raise ValueError(f"joint target velocities (JointTargets.velocities_rad_s) must have the positions' shape"
                             f" {positions.shape}, or be None; got shape {velocities.shape}")
        positions = np.broadcast_to(positions, (sc.substeps, nu))
        velocities = np.broadcast_to(velocities, (sc.substeps, nu))
        return [self._guard(c) for c in self._stiff.constraint_targets(positions, velocities)]

    def _record(self, now: float, truth: TrueState, targets: JointTargets, applied: FloatArray, guarded: bool,
                force: FloatArray) -> None:
        """One row of the log: truth, what the actuators did, and the pipeline's report if the targets carry one."""
        data = self.data
        row = {
            "time_s": now,
            "com_true_m": truth.com_m,
            "com_velocity_true_m_s": truth.com_velocity_m_s,
            "zmp_true_m": truth.zmp_m,
            "torso_pitch_true_rad": truth.torso_pitch_rad,
            "torso_roll_true_rad": truth.torso_roll_rad,
            "joint_targets_rad": applied,
            "joint_torques_nm": data.actuator_force.copy() if self._stiff is None else self._stiff.torques(data),
            "push_force_n": force,
            "ball_momentum_ns": self.ball.momentum(data) if self.ball is not None else np.zeros(3),
            "contact_force_z_n": truth.contact_force_z_n,
            "target_guarded": float(guarded),
            "qpos": self._qpos_now,
        }
        if targets.report is not None:
            row.update(_report_channels(targets.report))
        else:  # commands from elsewhere: nothing estimated, no QP solved, no reading flagged
            row.update({name: np.nan for name in CHANNELS if name not in row}, sensor_fault=0.0, qp_infeasible=0.0)
        self._log.record(row)

    def _target_guard(self, data: mujoco.MjData) -> TargetGuard:
        """The last guard for this run's actuation: per control period on the servos' targets, per
        physics step on the stiff motors' constraint targets, from the targets the joints hold now."""
        sc, sim = self.scenario, self.sim_robot
        stiff = sc.actuation == "stiff"
        period = sc.physics_dt_s if stiff else sc.control_dt_s
        initial = sim.stand_qpos[sim.joint_qpos] if stiff else data.ctrl
        return TargetGuard(sim.joint_range[:, 0], sim.joint_range[:, 1], sim.spec.limits.max_joint_speed_rad_s * period,
                           initial)

    def _disturb(self, data: mujoco.MjData) -> FloatArray:
        """Apply this instant's disturbances; the push force (N) for the log."""
        if self.ball is not None:
            self.ball.update(data)
        if self.push is None:
            return np.zeros(3)
        return self.push.apply(self.sim_robot.model, data)


def _report_channels(report: StepReport) -> dict[str, object]:
    """The log's channels of what the controller estimated and commanded (NaN for the body reference and the
    IK of a whole-body planner, which makes neither)."""
    state, reference = report.state, report.reference
    body = isinstance(reference, BodyReference)
    return {
        "com_est_m": state.com_m,
        "com_velocity_est_m_s": state.com_velocity_m_s,
        "zmp_est_m": state.zmp_m,
        "zmp_margin_est_m": signed_distance(state.zmp_m, state.support_polygon_m)
        if all(map(math.isfinite, state.zmp_m.tolist())) else -math.inf,
        "torso_pitch_est_rad": state.torso_pitch_rad,
        "torso_roll_est_rad": state.torso_roll_rad,
        "torso_pitch_rate_est_rad_s": state.torso_pitch_rate_rad_s,
        "torso_roll_rate_est_rad_s": state.torso_roll_rate_rad_s,
        "support_tilt_est_rad": state.support_tilt_rad,
        "pelvis_ref_m": reference.pelvis_position_m if body else np.nan,
        "torso_pitch_ref_rad": reference.torso_pitch_rad if body else np.nan,
        "torso_roll_ref_rad": reference.torso_roll_rad if body else np.nan,
        "joint_positions_rad": state.joint_positions_rad,
        "foot_loads_n": state.foot_loads_n,
        "ik_error_m": report.ik.position_error_m if report.ik is not None else np.nan,
        "estimator_us": report.estimator_us,
        "controller_us": report.controller_us,
        "ik_us": report.ik_us,
        "sensor_fault": float(state.fault is not None),
        "qp_infeasible": float(body and reference.qp_infeasible),
    }


def run_metrics(result: RunResult) -> dict[str, float | bool]:
    """The metrics of a finished run (:func:`poise.experiments.metrics.compute_metrics`)."""
    sc = result.scenario
    return compute_metrics(
        result.log,
        direction_deg=sc.disturbance_direction_deg,
        onset_s=contact_onset_s(result.log, sc.disturbance_onset_s),
        fell=result.fell,
        infeasible_samples=result.infeasible_samples,
        wall_time_s=result.wall_time_s,
        control_dt_s=sc.control_dt_s,
        torque_limits_nm=result.info.joint_torque_limits_nm,
    )
