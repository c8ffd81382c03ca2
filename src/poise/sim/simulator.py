"""The closed loop: physics at ``physics_dt_s``, control every ``control_dt_s``.

Each control period:

1. ``mj_step1``: kinematics, contacts and the position/velocity sensors of
   the current state (encoders, IMU orientation and gyro); the ankle F/T
   sensors and the accelerometer are acceleration-stage sensors and come
   from the previous physics step (1 ms old at 1 kHz, like a sensor's latency);
2. sensors → estimator (which rejects implausible readings) → stabilizer →
   IK → servo targets that carry the torques of the commanded motion
   (:mod:`poise.robot.servo`), through the last guard
   (:class:`~poise.robot.target_guard.TargetGuard`: finite, within the joint
   ranges, at most the maximum joint speed; for stiff joints on every
   physics step's constraint target);
3. ``mj_step2`` with the disturbances of this instant, then the remaining
   physics steps of the period with ``mj_step``;
4. ground truth of the period's first instant (kinematics after ``mj_step1``,
   contact forces of the same contacts after ``mj_step2``) for the log and the
   fall classifier.

The simulated robot and the controller's model are separate MuJoCo models:
the estimator and the IK never see the simulator's state.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.config import Scenario
from poise.control.base import RobotInfo, Stabilizer
from poise.control.registry import make_controller
from poise.geometry import signed_distance
from poise.robot.estimator import Estimator
from poise.robot.actuation import StiffJoints, add_stiff_joints
from poise.robot.servo import ServoCommand, tracking_schedule
from poise.robot.ik import LegIK
from poise.robot.info import robot_info
from poise.robot.limits import Limits
from poise.robot.model import RobotModel
from poise.robot.registry import load_robot
from poise.robot.sensors import SensorReader
from poise.robot.target_guard import TargetGuard
from poise.sim.disturbances import Ball, Push, add_ball, resolve_point
from poise.sim.falls import FallClassifier
from poise.sim.log import RunLog
from poise.sim.mismatch import apply_mismatch
from poise.sim.sensor_model import SensorModel
from poise.sim.truth import TruthProbe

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
        infeasible_samples, fault_samples: the stabilizer's counts.
        target_guard_samples: control periods in which the last guard changed a joint target.
    """

    scenario: Scenario
    log: dict[str, FloatArray]
    fell: bool
    fall_time_s: float | None
    fall_reason: str | None
    info: RobotInfo
    wall_time_s: float
    infeasible_samples: int
    fault_samples: int
    target_guard_samples: int

    @property
    def simulated_s(self) -> float:
        """Simulated time covered by the log (s)."""
        return float(self.log["time_s"][-1] + self.scenario.control_dt_s) if len(self.log["time_s"]) else 0.0


def build_models(scenario: Scenario) -> tuple[RobotModel, RobotModel]:
    """(simulated robot with any ball, the controller's model of the robot)."""
    spec = load_robot(scenario.robot)
    model_spec = spec.model_spec()
    model_spec.option.timestep = scenario.physics_dt_s
    if scenario.ball is not None:
        add_ball(model_spec, scenario.ball)
    controller_robot = RobotModel(spec, spec.compile())
    if scenario.actuation == "stiff":
        add_stiff_joints(model_spec, controller_robot.actuated_joints,
                         controller_robot.stand_qpos[controller_robot.joint_qpos])
    sim_robot = RobotModel(spec, model_spec.compile())
    apply_mismatch(sim_robot, scenario.mismatch)
    return sim_robot, controller_robot


class Simulation:
    """One scenario, ready to run.

    Args:
        scenario: the validated scenario.
        controller: a stabilizer to use instead of ``scenario.controller``'s default.
    """

    def __init__(self, scenario: Scenario, controller: Stabilizer | None = None) -> None:
        self.scenario = scenario
        self.sim_robot, self.controller_robot = build_models(scenario)
        self.controller = controller if controller is not None else make_controller(
            scenario.controller, scenario.robust_strength, scenario.robust_mode)
        model, spec = self.sim_robot.model, self.sim_robot.spec
        self.push = (
            Push(scenario.push, resolve_point(model, spec, scenario.push.body, "push.body"))
            if scenario.push is not None else None
        )
        self.ball = (
            Ball(scenario.ball, model, resolve_point(model, spec, scenario.ball.body, "ball.body"))
            if scenario.ball is not None else None
        )

    def run(self, progress: Callable[[float], None] | None = None) -> RunResult:
        """Simulate; ``progress`` is called with the simulated time now and then."""
        sc = self.scenario
        sim, ctl = self.sim_robot, self.controller_robot
        model = sim.model
        data = sim.standing_data()
        if self.ball is not None:
            self.ball.place(data)
            mujoco.mj_forward(model, data)
        reader = SensorReader(sim)
        sensors = SensorModel(sc.sensors, sc.sensor_fault, sc.control_dt_s, sc.seed)
        estimator = Estimator(ctl, sc.control_dt_s)
        ik = LegIK(ctl)
        carry_torque = sc.actuation == "series-elastic"
        servo = ServoCommand(ctl) if carry_torque else None
        stiff = None if carry_torque else StiffJoints(sim)
        if servo is not None:
            data.ctrl[:] = servo.targets(ctl.stand_qpos)
        guard = self._target_guard(data)
        info = robot_info(ctl, sc.control_dt_s)
        probe = TruthProbe(sim)
        falls = FallClassifier(sim, probe, float(data.xpos[sim.pelvis][2]))
        controller = self.controller

        ticks = int(round(sc.duration_s / sc.control_dt_s))
        log = RunLog(ticks, model.nu, model.nq)
        state = estimator.reset(reader.read(data))
        controller.reset(state, info)
        fell_at: float | None = None
        reason: str | None = None
        infeasible_before = 0
        zero3 = np.zeros(3)
        started = time.perf_counter()
        for tick in range(ticks):
            guarded_before = guard.interventions
            if stiff is not None:
                stiff.save(data)
            mujoco.mj_step1(model, data)
            truth_now = probe.read(data, contact=(np.full(2, np.nan), 0.0))  # kinematics of this instant
            qpos_now = data.qpos.copy()
            t0 = time.perf_counter_ns()
            state = estimator.update(sensors.deliver(reader.read(data)))
            t1 = time.perf_counter_ns()
            reference = controller.step(state)
            t2 = time.perf_counter_ns()
            solution = ik.solve(reference)
            qvel, qacc = ik.motion(reference)
            if carry_torque:  # series-elastic: the targets carry the commanded motion's torque
                data.ctrl[:] = guard(servo.targets(ik.configuration, qvel, qacc))
                targets = data.ctrl.copy()
            else:  # stiff: joints tracking the IK's references alone (the paper's Fig. 1)
                schedule = tracking_schedule(ctl, ik.configuration, qvel, qacc, sc.control_dt_s, sc.substeps)
                commands = [guard(c) for c in stiff.constraint_targets(*schedule)]  # one per physics step
                targets = commands[-1]
            t3 = time.perf_counter_ns()
            now = float(data.time)
            force = self._disturb(data)
            mujoco.mj_step2(model, data)
            if stiff is not None:
                stiff.limit(data)
            contacts = probe.floor_contacts(data)
            zmp_true, force_z = probe.contact_pressure(data, contacts)  # forces of the same instant
            truth = replace(truth_now, zmp_m=zmp_true, contact_force_z_n=force_z)
            infeasible = controller.infeasible_samples - infeasible_before
            infeasible_before = controller.infeasible_samples
            log.record({
                "time_s": now,
                "com_true_m": truth.com_m,
                "com_velocity_true_m_s": truth.com_velocity_m_s,
                "com_est_m": state.com_m,
                "com_velocity_est_m_s": state.com_velocity_m_s,
                "zmp_true_m": truth.zmp_m,
                "zmp_est_m": state.zmp_m,
                "zmp_margin_est_m": signed_distance(state.zmp_m, state.support_polygon_m)
                if np.isfinite(state.zmp_m).all() else -np.inf,
                "torso_pitch_true_rad": truth.torso_pitch_rad,
                "torso_roll_true_rad": truth.torso_roll_rad,
                "torso_pitch_est_rad": state.torso_pitch_rad,
                "torso_roll_est_rad": state.torso_roll_rad,
                "torso_pitch_rate_est_rad_s": state.torso_pitch_rate_rad_s,
                "torso_roll_rate_est_rad_s": state.torso_roll_rate_rad_s,
                "support_tilt_est_rad": state.support_tilt_rad,
                "pelvis_ref_m": reference.pelvis_position_m,
                "torso_pitch_ref_rad": reference.torso_pitch_rad,
                "torso_roll_ref_rad": reference.torso_roll_rad,
                "joint_positions_rad": state.joint_positions_rad,
                "joint_targets_rad": targets,
                "joint_torques_nm": data.actuator_force.copy() if stiff is None else stiff.torques(data),
                "push_force_n": force,
                "ball_momentum_ns": self.ball.momentum(data) if self.ball is not None else zero3,
                "contact_force_z_n": truth.contact_force_z_n,
                "foot_loads_n": state.foot_loads_n,
                "ik_error_m": solution.position_error_m,
                "estimator_us": (t1 - t0) / 1e3,
                "controller_us": (t2 - t1) / 1e3,
                "ik_us": (t3 - t2) / 1e3,
                "sensor_fault": float(state.fault is not None),
                "qp_infeasible": float(infeasible > 0),
                "target_guarded": float(guard.interventions > guarded_before),
                "qpos": qpos_now,
            })
            reason = falls.check(data, truth, contacts)
            if reason is not None:
                fell_at = now
                break
            for step in range(1, sc.substeps):
                if stiff is not None:
                    stiff.hold(commands[step - 1])
                    stiff.save(data)
                self._disturb(data)
                mujoco.mj_step(model, data)
                if stiff is not None:
                    stiff.limit(data)
            if stiff is not None:  # the next tick's first step, whose constraints mj_step1 builds before the controller runs
                stiff.hold(commands[-1])
            if progress is not None and tick % 100 == 0:
                progress(float(data.time))
        wall = time.perf_counter() - started
        if progress is not None:
            progress(float(data.time))
        return RunResult(
            scenario=sc,
            log=log.arrays(),
            fell=fell_at is not None,
            fall_time_s=fell_at,
            fall_reason=reason,
            info=info,
            wall_time_s=wall,
            infeasible_samples=controller.infeasible_samples,
            fault_samples=controller.fault_samples,
            target_guard_samples=int(np.count_nonzero(log.arrays()["target_guarded"])),
        )

    def _target_guard(self, data: mujoco.MjData) -> TargetGuard:
        """The last guard for this run's actuation: per control period on the servos' targets, per
        physics step on the stiff motors' constraint targets, from the targets the joints hold now."""
        sc, sim = self.scenario, self.sim_robot
        stiff = sc.actuation == "stiff"
        period = sc.physics_dt_s if stiff else sc.control_dt_s
        initial = sim.stand_qpos[sim.joint_qpos] if stiff else data.ctrl
        return TargetGuard(sim.joint_range[:, 0], sim.joint_range[:, 1], Limits().max_joint_speed_rad_s * period,
                           initial)

    def _disturb(self, data: mujoco.MjData) -> FloatArray:
        """Apply this instant's disturbances; the push force (N) for the log."""
        if self.ball is not None:
            self.ball.update(data)
        if self.push is None:
            return np.zeros(3)
        return self.push.apply(self.sim_robot.model, data)
