"""Commanding compliant joint servos: targets that realise a desired motion.

COMAN's joints are position servos through series springs: the torque is
τ = k_p (target − q) − k_v q̇. A servo whose target is simply the desired
angle lags it (it must deflect to carry any load) and damps every motion
(k_v q̇ opposes the velocity the motion needs). To make the joints follow a
desired motion (q, q̇, q̈), the target carries the torque that motion needs,

.. math::

    \\text{target} = q + (\\tau + k_v \\dot q)/k_p, \\qquad
    \\tau: \\; M(q)\\ddot q + h(q, \\dot q) = J_c^T f + \\begin{bmatrix} 0 \\\\ \\tau \\end{bmatrix},

with h the bias forces (gravity, Coriolis), J_c the soles' 6-D Jacobians
and f their wrenches, shared between the feet within what feet can do
(:mod:`poise.robot.wrench`). At rest this is plain gravity compensation. It is computed on the controller's own model
from the commanded motion: no simulator state is involved.

Why it is needed: the paper's stabilizers make each next reference from the
measured state plus a·Ts²/2 (a few µm). A stiff position-controlled joint in
the paper's simulator moves by exactly that; a 300 N·m/rad spring with
25 N·m·s/rad of damping produces almost no torque from it, and the CoM does
not follow (measured: the ZMP controller then could not move the CoM to the
polygon centre at all). Carrying the torque of the commanded acceleration
in the target restores the cart-table model the controllers assume.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.robot.model import RobotModel, as_index
from poise.robot.wrench import WrenchDistributor, WrenchLimits

FloatArray = NDArray[np.float64]


class ServoCommand:
    """Servo targets for a desired whole-body motion of the controller's model.

    Args:
        robot: the controller's model; its actuators must be position servos
            (MuJoCo ``<position>``: gainprm[0] = k_p, biasprm = [0, −k_p, −k_v]).
        limits: the feet's friction and the wrench cost (default WrenchLimits()).
    """

    def __init__(self, robot: RobotModel, limits: WrenchLimits | None = None) -> None:
        model = robot.model
        kp = model.actuator_gainprm[:, 0].copy()
        if np.any(kp <= 0.0) or np.any(model.actuator_biasprm[:, 1] != -kp):
            raise ValueError("servo commands need position servos (<position> actuators with kp > 0)")
        self.robot = robot
        self.kp = kp
        self.kv = -model.actuator_biasprm[:, 2].copy()
        self._data = robot.standing_data()
        self._jac_p = np.zeros((3, model.nv))
        self._jac_r = np.zeros((3, model.nv))
        self._contact = np.zeros((12, model.nv))
        self._base = slice(robot.root_dof, robot.root_dof + 6)
        self._joint_qpos, self._joint_dof = as_index(robot.joint_qpos), as_index(robot.joint_dof)
        self._forces = np.zeros(model.nv)
        foot = robot.feet[0].spec
        self.distributor = WrenchDistributor(foot.sole_x_m, foot.sole_y_m, limits)

    def joint_torques(self, qpos: FloatArray, qvel: FloatArray | None = None,
                      qacc: FloatArray | None = None) -> FloatArray:
        """Actuator torques (N·m, actuator order) of the motion, both feet on the ground."""
        robot, model, data = self.robot, self.robot.model, self._data
        data.qpos[:] = qpos
        data.qvel[:] = 0.0 if qvel is None else qvel
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_comVel(model, data)
        forces = self._forces
        data.qacc[:] = 0.0 if qacc is None else qacc
        mujoco.mj_rne(model, data, 1, forces)  # M(q) q̈ + h(q, q̇)
        for k, foot in enumerate(robot.feet):
            mujoco.mj_jacSite(model, data, self._jac_p, self._jac_r, foot.sole_site)
            self._contact[6 * k : 6 * k + 3] = self._jac_p
            self._contact[6 * k + 3 : 6 * k + 6] = self._jac_r
        wrenches = self.distributor.solve(self._contact[:, self._base].T, forces[self._base])
        torques = forces - self._contact.T @ wrenches
        return torques[self._joint_dof]

    def targets(self, qpos: FloatArray, qvel: FloatArray | None = None, qacc: FloatArray | None = None) -> FloatArray:
        """Servo targets (rad) under which the joints carry the motion's torques."""
        torques = self.joint_torques(qpos, qvel, qacc)
        joint_velocity = 0.0 if qvel is None else qvel[self._joint_dof]
        return self.command(qpos[self._joint_qpos], joint_velocity, torques)

    def command(self, positions_rad: FloatArray, velocities_rad_s: FloatArray | float,
                torques_nm: FloatArray) -> FloatArray:
        """target = q + (τ + k_v q̇)/k_p (rad) for joint positions, rates and torques; any leading shape
        (the joints last, actuator order)."""
        return positions_rad + (torques_nm + self.kv * velocities_rad_s) / self.kp


def tracking_schedule(robot: RobotModel, qpos: FloatArray, qvel: FloatArray, qacc: FloatArray, period_s: float,
                      steps: int) -> tuple[FloatArray, FloatArray]:
    """The joint references (rad, rad/s), (steps, joints) each, of one control period: no torque carried.

    The reference (q, q̇, q̈) is the state the motion reaches at the end of
    the period; the joints follow the motion that gets there,
    q(t) = q − q̇·r + ½q̈·r², q̇(t) = q̇ − q̈·r, r the time left at the end
    of each physics step. With stiff servos (:mod:`poise.robot.actuation`)
    this is the paper's Fig. 1: the joints track the IK's references alone.
    """
    q, v, a = qpos[robot.joint_qpos], qvel[robot.joint_dof], qacc[robot.joint_dof]
    left = period_s * (1.0 - np.arange(1, steps + 1) / steps)[:, None]  # time left at each step's end
    return q - v * left + 0.5 * a * left * left, v - a * left
