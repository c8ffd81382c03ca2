"""The balance pipeline: sensor readings in, joint targets out, once per control period.

::

    SensorReadings ─► Estimator ─► RobotState ─► Stabilizer ─► BodyReference ─► LegIK ─► IkSolution
                                                                                          │
                 series-elastic: ServoCommand (target = q + (τ + k_v q̇)/k_p) ◄─────────────┤
                 stiff:          tracking_schedule (one reference per physics step) ◄─────┘

Everything here runs on the pipeline's own model of the robot, built from
its spec (the controller's model: in a robustness study the simulated robot
differs from it and the pipeline is not told). Nothing reads simulator
state: a program driving a real robot steps the same pipeline with the
robot's readings (:class:`~poise.types.SensorReadings`).
"""

from __future__ import annotations

import time

from poise.control.base import Stabilizer
from poise.control.registry import make_controller
from poise.errors import ConfigError
from poise.robot.estimator import Estimator
from poise.robot.ik import LegIK
from poise.robot.info import robot_info
from poise.robot.model import RobotModel
from poise.robot.servo import ServoCommand, tracking_schedule
from poise.types import JointTargets, RobotInfo, RobotSetup, SensorReadings, StepReport


class BalancePipeline:
    """Estimator → stabilizer → IK → joint targets, stepped once per control period.

    The first good readings start it: the estimator anchors the feet where
    they are and the stabilizer starts from that state. Until then (a NaN, or a
    reading no sensor could give) it commands the standing posture.

    Args:
        robot: the robot and how it is driven (``Simulator.robot``, or one built for a real robot).
        controller: a registered controller's name, or a stabilizer instance.
        robust_strength, robust_mode: for a name, as the scenario's fields of the same names
            (:func:`poise.control.registry.make_controller`).

    Attributes:
        model: the pipeline's model of the robot.
        controller: the stabilizer.
        info: what the stabilizer knows of the robot.
    """

    def __init__(self, robot: RobotSetup, controller: str | Stabilizer = "open-loop", *,
                 robust_strength: float | None = None, robust_mode: str | None = None) -> None:
        if not isinstance(robot, RobotSetup):
            raise ConfigError(f"BalancePipeline: robot: expected a poise.RobotSetup (Simulator.robot), got"
                              f" {type(robot).__name__}")
        self.robot = robot
        self.model = RobotModel(robot.spec, robot.spec.compile())
        self.controller = controller if isinstance(controller, Stabilizer) else make_controller(
            controller, robust_strength, robust_mode)
        self.info: RobotInfo = robot_info(self.model, robot.control_dt_s)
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
        solution = self.ik.solve(reference)
        if self.servo is not None:
            positions = self.servo.targets(solution.qpos, solution.qvel, solution.qacc)[None, :]
            velocities = None
        else:
            positions, velocities = tracking_schedule(self.model, solution.qpos, solution.qvel, solution.qacc,
                                                      self.robot.control_dt_s, self.robot.substeps)
        t3 = time.perf_counter_ns()
        report = StepReport(state, reference, solution, (t1 - t0) / 1e3, (t2 - t1) / 1e3, (t3 - t2) / 1e3)
        return JointTargets(positions, velocities, report)

