"""Actuation: what drives the joints, the robot's own servos or stiff joint motors.

``series-elastic`` (the default) is the robot's model as it is: on COMAN the
leg pitch joints are 300 N·m/rad springs, and the servo command carries the
commanded motion's inverse-dynamics torque (:mod:`poise.robot.servo`).

``stiff`` is the seed paper's simulation assumption: position-controlled joints
that track the IK's joint references, driven by those references alone (the
paper's Fig. 1: no torque feed-forward). The paper's simulator, the Open
Dynamics Engine, drives a joint with a *motor*: a constraint row solved with
the contacts in the same step. MuJoCo's counterpart is a joint equality
constraint, q_j = c_j, whose target c_j :class:`StiffJoints` moves every
physics step; the robot's actuators are switched off (the constraints are the
motors). The constraint is as stiff as MuJoCo lets a constraint be at the
physics step: time constant 2·Δt, critically damped, impedance 0.9999.

Measured on COMAN (2026-12-15), why not the alternatives:

- a stiff position actuator (a spring of 20,000 N·m/rad) deflects by the load
  it carries, τ/k_p, and a reference remade from the measured state every
  period (the paper's rule) took that deflection as the new posture each
  time: the standing robot sagged into a fall within 0.6 s whatever the
  controller;
- a stiff velocity actuator closed by a position loop (ODE's motor as a
  force): the contact solver does not see the actuator's implicit damping, and
  the rigid robot chattered on its soles (total floor force 0–576 N, ZMP edge
  to edge) while standing still.

ODE's motors also have a force limit; MuJoCo's equality constraints do not:
:class:`StiffJoints` lets a motor slip at its limit (the robot's own motor
limits) by retaking the step. The run logs every joint's torque
(``joint_torques_nm``).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.robot.model import RobotModel

FloatArray = NDArray[np.float64]

#: Impedance of the joint constraints: 1e-4 of the unconstrained acceleration leaks through.
STIFF_IMPEDANCE = 0.9999
#: The constraint time constant in physics steps: MuJoCo's floor for a stable constraint.
STIFF_TIME_CONSTANT_STEPS = 2.0
_PREFIX = "stiff:"


def add_stiff_joints(model_spec: mujoco.MjSpec, joints: tuple[str, ...], standing_rad: FloatArray) -> None:
    """Add one equality constraint q_j = c_j per joint (``c_j`` starts at the standing posture)."""
    timeconst = STIFF_TIME_CONSTANT_STEPS * model_spec.option.timestep
    impedance = [STIFF_IMPEDANCE, STIFF_IMPEDANCE, 0.001, 0.5, 2.0]
    for joint, angle in zip(joints, standing_rad, strict=True):
        constraint = model_spec.add_equality()
        constraint.name = _PREFIX + joint
        constraint.type = mujoco.mjtEq.mjEQ_JOINT
        constraint.objtype = mujoco.mjtObj.mjOBJ_JOINT
        constraint.name1 = joint
        polynomial = np.zeros(len(constraint.data))
        polynomial[0] = angle
        constraint.data = polynomial
        constraint.solref = [timeconst, 1.0]
        constraint.solimp = impedance


class StiffJoints:
    """The stiff joint motors of a model built with :func:`add_stiff_joints`, each within its torque limit.

    A motor holds its joint like a constraint until the torque that takes
    exceeds the motor's limit; then it slips, applying the limit, as ODE's
    motors with their force bound do. :meth:`step` takes one physics step so:
    it takes the step, and if a constraint needed more than its motor's
    limit, it takes the step again from the same state with those joints
    driven by the limit torque instead (an active set, a few passes at most:
    a joint that slips loads the others).

    Args:
        robot: the simulated robot; its actuators are switched off (in place).
    """

    #: Passes of the active set per step (each adds the joints the last one overloaded).
    max_passes = 4
    _STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS | mujoco.mjtState.mjSTATE_WARMSTART

    def __init__(self, robot: RobotModel) -> None:
        model = robot.model
        self.model = model
        self.equalities = np.array([
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, _PREFIX + joint) for joint in robot.actuated_joints
        ])
        if (self.equalities < 0).any():
            raise ValueError("the model has no stiff joint constraints: build it with add_stiff_joints")
        self.dofs = robot.joint_dof
        model.actuator_gainprm[:] = 0.0
        model.actuator_biasprm[:] = 0.0
        # the constraint settles a moving target 2·τ behind it (MuJoCo's a_ref = −b·v − k·r, b/k = 2τ at
        # critical damping and impedance ≈ 1), counted from the step the target takes effect in: the
        # target leads by 2τ. Measured on COMAN: a trunk reference realigned to the measured angle every
        # period (the paper's rule) stays put standing with a lead of 0 to 2τ and runs away with 2τ + Δt.
        self.lead_s = 2.0 * float(model.eq_solref[self.equalities[0], 0])
        self.limits_nm = robot.joint_torque_limits_nm
        self._slot = np.full(model.neq, -1)
        self._slot[self.equalities] = np.arange(self.equalities.size)
        self._state = np.zeros(mujoco.mj_stateSize(model, self._STATE))
        self._slipping = np.zeros(self.equalities.size, dtype=bool)
        self._slip_torque = np.zeros(self.equalities.size)

    def constraint_targets(self, target_rad: FloatArray, rate_rad_s: FloatArray) -> FloatArray:
        """The constraint targets (rad) that track the references (q, q̇): q + lead·q̇, same shape."""
        return target_rad + self.lead_s * rate_rad_s

    def hold(self, constraint_target_rad: FloatArray) -> None:
        """Move the joints' constraint targets (from :meth:`constraint_targets`) for the end of the current
        physics step.

        The target takes effect in the next physics step: every target is one
        step late, uniformly, so the motion has no kink at
        the control period's edges (a 200 Hz kink there, aliased by the 5 ms
        sampling, put the measured ZMP at the heel while the CoM moved gently).
        """
        self.model.eq_data[self.equalities, 0] = constraint_target_rad

    def save(self, data: mujoco.MjData) -> None:
        """Remember the state a step starts from (call before ``mj_step`` or ``mj_step1``)."""
        mujoco.mj_getState(self.model, data, self._state, self._STATE)

    def limit(self, data: mujoco.MjData) -> None:
        """After a step from the saved state: retake it with every overloaded motor slipping at its limit."""
        model = self.model
        self._slipping[:] = False
        for _ in range(self.max_passes):
            torque = self._constraint_torques(data)
            over = np.abs(torque) > self.limits_nm
            if not over.any():
                break
            self._slipping |= over
            self._slip_torque[over] = np.sign(torque[over]) * self.limits_nm[over]
            mujoco.mj_setState(model, data, self._state, self._STATE)
            data.eq_active[self.equalities] = ~self._slipping
            data.qfrc_applied[self.dofs] = np.where(self._slipping, self._slip_torque, 0.0)
            mujoco.mj_step(model, data)
        data.eq_active[self.equalities] = True  # every motor holds again at the next step's start
        data.qfrc_applied[self.dofs] = 0.0

    def torques(self, data: mujoco.MjData) -> FloatArray:
        """The torque (N·m) each joint's motor applied in the last step: its constraint's force, or its
        limit while it slipped."""
        return np.where(self._slipping, self._slip_torque, self._constraint_torques(data))

    def _constraint_torques(self, data: mujoco.MjData) -> FloatArray:
        rows = slice(0, data.ne)  # MuJoCo puts the equality rows first, one per active joint constraint
        slot = self._slot[data.efc_id[rows]]
        torque = np.zeros(self.equalities.size)
        torque[slot[slot >= 0]] = data.efc_force[rows][slot >= 0]
        return torque
