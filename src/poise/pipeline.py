"""The balance pipeline: sensor readings in, joint targets out, once per control period.

::

    SensorReadings ─► Estimator ─► RobotState ─┬─► Stabilizer ─► BodyReference ─► LegIK ─► IkSolution ─┐
                                               │                                                      │ (q, q̇, q̈)
                                               └─► WholeBodyPlanner ─► JointReference ────────────────┤
                                                     ▲ rollouts on ModelRollouts (no IK)              │
                 series-elastic: ServoCommand (target = q + (τ + k_v q̇)/k_p) ◄────────────────────────┤
                 stiff:          tracking_schedule (one reference per physics step) ◄─────────────────┘

Everything here runs on the pipeline's own model of the robot, built from
its spec (the controller's model: in a robustness study the simulated robot
differs from it and the pipeline is not told). Nothing reads simulator
state: a program driving a real robot steps the same pipeline with the
robot's readings (:class:`~poise.types.SensorReadings`).

A whole-body planner's joint reference becomes a whole-body motion for the
actuation stage with the estimated floating base: the configuration
(estimated pelvis pose, the reference's joints), the joints' rates, no
acceleration; the actuation stage and the simulator's last guard are the
IK's.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from poise.control.controller import Controller
from poise.control.registry import make_controller
from poise.control.whole_body import WholeBodyPlanner
from poise.errors import ConfigError
from poise.robot.estimator import Estimator
from poise.robot.ik import LegIK
from poise.robot.info import standing_info
from poise.robot.model import RobotModel
from poise.robot.rollouts import ModelRollouts
from poise.robot.servo import ServoCommand, tracking_schedule
from poise.types import (BodyReference, JointReference, JointTargets, RobotInfo, RobotSetup, RobotState,
                         SensorReadings, StepReport)

FloatArray = NDArray[np.float64]


class BalancePipeline:
    """Estimator → stabilizer → IK (or a whole-body planner) → joint targets, stepped once per control period.

    The first good readings start it: the estimator anchors the feet where
    they are and the stabilizer starts from that state. Until then (a NaN, or a
    reading no sensor could give) it commands the standing posture.

    Args:
        robot: the robot and how it is driven (``Simulator.robot``, or one built for a real robot).
        controller: a registered controller's name, or a controller instance (a stabilizer or a
            whole-body planner, which the pipeline binds to rollouts on its own model).
        robust_strength, robust_mode: for a name, as the scenario's fields of the same names
            (:func:`poise.control.registry.make_controller`).

    Attributes:
        model: the pipeline's model of the robot.
        controller: the stabilizer or planner.
        info: what the controller knows of the robot.
        rollouts: a whole-body planner's rollouts (None for a stabilizer).

    Raises:
        ConfigError: the controller cannot drive ``robot.actuation`` joints.
    """

    def __init__(self, robot: RobotSetup, controller: str | Controller = "open-loop", *,
                 robust_strength: float | None = None, robust_mode: str | None = None) -> None:
        if not isinstance(robot, RobotSetup):
            raise ConfigError(f"BalancePipeline: robot: expected a poise.RobotSetup (Simulator.robot), got"
                              f" {type(robot).__name__}")
        self.robot = robot
        self.model = RobotModel(robot.spec, robot.spec.compile())
        self.controller = controller if isinstance(controller, Controller) else make_controller(
            controller, robust_strength, robust_mode)
        if robot.actuation not in self.controller.actuations:
            raise ConfigError(f"BalancePipeline: controller {self.controller.name!r} drives"
                              f" {' or '.join(self.controller.actuations)} joints only (got {robot.actuation!r})")
        self.rollouts: ModelRollouts | None = None
        if isinstance(self.controller, WholeBodyPlanner):
            self.rollouts = ModelRollouts(self.model, robot.control_dt_s, robot.actuation, self.controller.threads)
            self.controller.bind(self.rollouts)
        self.info: RobotInfo = standing_info(robot.spec, robot.control_dt_s)  # that of self.model
        self.estimator = Estimator(self.model, robot.control_dt_s)
        self.ik = LegIK(self.model)
        self.servo = ServoCommand(self.model) if robot.actuation == "series-elastic" else None
        self.started = False

    def reset(self) -> None:
        """Forget the run: the next good readings start the estimator and the stabilizer again."""
        self.started = False
        self.ik.reset()

    def standing_targets(self) -> JointTargets:
        """The joint targets that hold the standing posture (no report: nothing was estimated)."""
        model = self.model
        if self.servo is not None:
            return JointTargets(self.servo.targets(model.stand_qpos)[None, :])
        return JointTargets(model.stand_qpos[model.joint_qpos][None, :])

    def step(self, readings: SensorReadings) -> JointTargets:
        """The joint targets for this control period, with the report of how they were made."""
        if not isinstance(readings, SensorReadings):
            raise ConfigError(f"BalancePipeline.step: readings: expected poise.SensorReadings (what Simulator.step"
                              f" returns), got {type(readings).__name__}")
        if not self.started:
            if self.estimator.plausibility.fault(readings) is not None:
                return self.standing_targets()
            self.controller.reset(self.estimator.reset(readings), self.info)
            self.started = True
        t0 = time.perf_counter_ns()
        state = self.estimator.update(readings)
        t1 = time.perf_counter_ns()
        reference = self.controller.step(state)
        t2 = time.perf_counter_ns()
        if isinstance(reference, BodyReference):
            solution = self.ik.solve(reference)
            qpos, qvel, qacc = solution.qpos, solution.qvel, solution.qacc
        else:
            solution = None
            qpos, qvel, qacc = self._joint_motion(state, reference)
        if self.servo is not None:
            positions = self.servo.targets(qpos, qvel, qacc)[None, :]
            velocities = None
        else:
            positions, velocities = tracking_schedule(self.model, qpos, qvel, qacc, self.robot.control_dt_s,
                                                      self.robot.substeps)
        t3 = time.perf_counter_ns()
        report = StepReport(state, reference, solution, (t1 - t0) / 1e3, (t2 - t1) / 1e3, (t3 - t2) / 1e3)
        return JointTargets(positions, velocities, report)

    def _joint_motion(self, state: RobotState, reference: JointReference) -> tuple[FloatArray, FloatArray,
                                                                                     FloatArray]:
        """(qpos, qvel, qacc) of a joint reference: the estimated pelvis pose, the reference's joints and rates."""
        model = self.model
        qpos = model.place(model.stand_qpos.copy(), state.pelvis_position_m, state.pelvis_quat, reference.positions_rad)
        qvel = np.zeros(model.model.nv)
        qvel[model.joint_dof] = reference.velocities_rad_s
        return qpos, qvel, np.zeros(model.model.nv)
