"""The WholeBodyPlanner interface: controllers that plan the joints themselves by rolling a model out.

::

    RobotState ─► WholeBodyPlanner ─► JointReference ─► actuation stage ─► last guard ─► joints
                        │    ▲          (no IK)          (the IK's: servo command / tracking schedule)
      candidate plans   ▼    │ Trajectories
                    RolloutModel (the controller's own model of the robot)

A whole-body planner reads the estimated :class:`~poise.types.RobotState`
and returns a :class:`~poise.types.JointReference`. The pipeline skips the IK
for it; its reference goes through the same actuation stage as the IK's
(:class:`~poise.robot.servo.ServoCommand` on series-elastic joints,
:func:`~poise.robot.servo.tracking_schedule` on stiff ones) and the
simulator's same last guard.

To plan it asks a :class:`RolloutModel` how candidate joint plans would play
out from the estimated state. The pipeline hands it one before the run starts
(:meth:`WholeBodyPlanner.bind`): :class:`poise.robot.rollouts.ModelRollouts`,
on the controller's own MuJoCo model of the robot, never the simulated
robot's. The planner itself, like every controller here, knows nothing of
MuJoCo.
"""

from __future__ import annotations

from typing import ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

from poise.control.controller import Controller
from poise.types import Actuation, JointReference, RobotInfo, RobotState, Trajectories

FloatArray = NDArray[np.float64]


class RolloutModel(Protocol):
    """A model of the robot that plays joint plans out: what a whole-body planner may ask of it.

    Attributes:
        step_s: the rollout step (s): one control period.
    """

    step_s: float

    def stance_basis(self, state: RobotState) -> FloatArray:
        """(nu, m) directions of joint motion that keep both soles where they are (to first order, the floating
        base moving with them) at the estimated configuration: the joint changes a standing robot can make."""
        ...

    def rollout(self, state: RobotState, positions_rad: FloatArray, velocities_rad_s: FloatArray) -> Trajectories:
        """Roll every candidate out from ``state``, open loop.

        Args:
            state: the estimate the rollouts start from.
            positions_rad, velocities_rad_s: (S, N, nu) the joint reference of each candidate s for each
                step n (the motion the joints should reach at the end of step n), driven through the same
                actuation as the pipeline drives the robot's joints.
        """
        ...


class WholeBodyPlanner(Controller[JointReference]):
    """A controller that commands the joints directly, planning on a model of the robot.

    Subclasses implement :meth:`_start` and :meth:`_step` (returning a
    :class:`~poise.types.JointReference`) and use :attr:`rollouts`, bound by
    the pipeline before :meth:`reset`.

    Attributes:
        actuations: ``series-elastic`` only: the rollouts the pipeline binds drive the robot's own servos
            (:class:`poise.robot.rollouts.ModelRollouts`; MuJoCo's rollout cannot move the stiff joints'
            constraint targets step by step).
        threads: threads the rollouts may use (the results do not depend on it).
    """

    actuations: ClassVar[tuple[Actuation, ...]] = ("series-elastic",)
    threads: int = 2

    def __init__(self) -> None:
        super().__init__()
        self._rollouts: RolloutModel | None = None

    def bind(self, rollouts: RolloutModel) -> None:
        """Plan on ``rollouts`` from now on (the pipeline calls it with the controller's own model)."""
        self._rollouts = rollouts

    @property
    def rollouts(self) -> RolloutModel:
        """The model this planner rolls its plans out on."""
        if self._rollouts is None:
            raise RuntimeError(f"{type(self).__name__} has no model to roll out: BalancePipeline binds one"
                               f" (bind(poise.robot.rollouts.ModelRollouts(...)) to step it yourself)")
        return self._rollouts

    def reset(self, state: RobotState, info: RobotInfo) -> JointReference:
        """Start from the current state (the rollouts bound); returns the first joint reference."""
        self.rollouts  # noqa: B018 - fail here, by name, not inside _start
        return super().reset(state, info)
