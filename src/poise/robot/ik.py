"""Inverse kinematics: a body reference becomes joint position targets.

The reference fixes the pelvis position, the torso's pitch and roll, and keeps
the feet where they are. With the waist, arms and neck held at their
standing posture, the torso orientation fixes the pelvis orientation, and
each leg is a 6-DOF chain from a known pelvis pose to a known foot pose: two
independent 6 × 6 Newton problems,

.. math::

    \\Delta q = (J^T J + \\lambda^2 I)^{-1} J^T e, \\qquad
    e = \\begin{bmatrix} p^* - p(q) \\\\ \\log(R^* R(q)^T) \\end{bmatrix},

with J the foot's 6 × 6 Jacobian in the leg's joints (MuJoCo's mj_jacSite),
damping λ, steps capped at 0.2 rad, joints clipped to their limits,
warm-started from the last solution; the best iterate is returned. Rotating the pelvis with the torso about the hips is the hip
strategy of the paper's attitude controller (its three-mass model lumps the
pelvis into the upper body).

Why not mink: on the same warm-started references mink's ``solve_ik`` (one QP
over all 31 DOF through qpsolvers, joint limits built once) cost 1.9× these two
6 × 6 solves per tick, 4.9× with its limits rebuilt each call, and the IK is
already the largest part of the control tick (benchmarks/BENCHMARKS.md).
The tests check this solver's answers by MuJoCo's forward kinematics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.robot.model import RobotModel, as_index
from poise.rotations import rotation_error, rotation_from_pitch_roll
from poise.types import BodyReference, IkSolution

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class IkParams:
    """Solver settings.

    Attributes:
        damping: λ of the damped least squares (rad, m scale); small, for the
            near-singular stretched knee only.
        tolerance_m: stop when every foot is this close in position (m) …
        tolerance_rad: … and in orientation (rad).
        max_iterations: Newton iterations per call.
    """

    damping: float = 1e-4
    tolerance_m: float = 1e-6
    tolerance_rad: float = 1e-5
    max_iterations: int = 20


class LegIK:
    """Two-leg inverse kinematics on the controller's model of the robot.

    Args:
        robot: the controller's model.
        params: solver settings.
    """

    def __init__(self, robot: RobotModel, params: IkParams | None = None) -> None:
        self.robot = robot
        self.params = params or IkParams()
        model = robot.model
        self._data = robot.standing_data()
        self._posture = robot.stand_qpos.copy()
        self._jac_p = np.zeros((3, model.nv))
        self._jac_r = np.zeros((3, model.nv))
        # Torso orientation relative to the pelvis at the posture (waist held there).
        pelvis_rot = self._data.xmat[robot.pelvis].reshape(3, 3)
        torso_rot = self._data.xmat[robot.torso].reshape(3, 3)
        self._torso_in_pelvis = pelvis_rot.T @ torso_rot
        self._jacobian = np.zeros((12, 12))
        self._foot_base_jacobians = [np.zeros((6, 6)) for _ in robot.feet]  # each sole's base columns
        self._error = np.zeros(12)
        self._rhs = np.zeros((12, 2))
        self._damping = self.params.damping**2 * np.eye(12)
        self._max_step_rad = 0.2  # per iteration: keeps Newton from leaping off an unreachable target
        # Per foot: its leg's qpos and dof indices (slices where consecutive) and joint limits.
        self._legs = [(as_index(f.leg_qpos), as_index(f.leg_dof), f.leg_range[:, 0].copy(), f.leg_range[:, 1].copy())
                      for f in robot.feet]
        self._sole_sites = [f.sole_site for f in robot.feet]
        self._joint_qpos = as_index(robot.joint_qpos)
        self._quat = np.zeros(4)
        # Views of the working data's arrays (MjData keeps its buffers: one attribute lookup, not one a use).
        self._qpos, self._site_xpos, self._site_xmat = self._data.qpos, self._data.site_xpos, self._data.site_xmat
        self._foot_targets: list[tuple[FloatArray, FloatArray]] = []
        self.hold_feet_here(self._data)
        self._solution = self._posture.copy()

    def hold_feet_here(self, data: mujoco.MjData | None = None) -> None:
        """Keep the feet at the sole poses of ``data`` (default: the standing posture)."""
        data = data if data is not None else self.robot.standing_data()
        self._foot_targets = [
            (data.site_xpos[f.sole_site].copy(), data.site_xmat[f.sole_site].reshape(3, 3).copy())
            for f in self.robot.feet
        ]

    def reset(self, joint_positions_rad: FloatArray | None = None) -> None:
        """Warm start from these joints (default: the standing posture)."""
        self._solution = self._posture.copy()
        if joint_positions_rad is not None:
            self._solution[self.robot.joint_qpos] = joint_positions_rad

    def pelvis_rotation(self, reference: BodyReference) -> FloatArray:
        """The pelvis orientation that puts the torso at the reference with the waist at its posture."""
        torso = rotation_from_pitch_roll(reference.torso_pitch_rad, reference.torso_roll_rad)
        return torso @ self._torso_in_pelvis.T

    def solve(self, reference: BodyReference) -> IkSolution:
        """The configuration and motion that meet ``reference``: Newton from the last
        solution, and from the standing posture again if that does not converge."""
        errors, iterations = self._newton(reference)
        if not self._reachable(errors):
            warm, warm_errors, warm_iterations = self._solution.copy(), errors, iterations
            self.reset()
            errors, iterations = self._newton(reference)
            if sum(errors) > sum(warm_errors):  # the warm start came closer: back to it
                self._solution[:] = warm
                errors, iterations = warm_errors, warm_iterations
                self._kinematics_at_solution()  # the motion's Jacobians at the configuration returned
        qvel, qacc = self._motion(reference)
        q = self._solution
        return IkSolution(
            qpos=q.copy(),
            qvel=qvel,
            qacc=qacc,
            joint_positions_rad=q[self._joint_qpos].copy(),
            position_error_m=float(errors[0]),
            orientation_error_rad=float(errors[1]),
            iterations=iterations,
            reachable=self._reachable(errors),
        )

    def _reachable(self, errors: tuple[float, float]) -> bool:
        """Both foot residuals (position m, orientation rad) within tolerance."""
        return bool(errors[0] <= self.params.tolerance_m and errors[1] <= self.params.tolerance_rad)

    def _kinematics_at_solution(self) -> None:
        """Kinematics of the working data at the current solution (for the Jacobians of the motion)."""
        self._data.qpos[:] = self._solution
        mujoco.mj_kinematics(self.robot.model, self._data)
        mujoco.mj_comPos(self.robot.model, self._data)

    def _newton(self, reference: BodyReference) -> tuple[tuple[float, float], int]:
        """Damped Newton iterations from the current solution, which becomes the best iterate;
        its (position, orientation) residuals (m, rad) and the iterations used."""
        robot, model, data, params = self.robot, self.robot.model, self._data, self.params
        q = self._solution
        q0 = robot.root_qpos
        q[q0 : q0 + 3] = reference.pelvis_position_m
        mujoco.mju_mat2Quat(self._quat, self.pelvis_rotation(reference).ravel())
        q[q0 + 3 : q0 + 7] = self._quat
        iterations = 0
        best_q, best_error = q.copy(), (np.inf, np.inf)
        at_best = False  # whether the working data hold the best iterate's kinematics
        for iterations in range(1, params.max_iterations + 1):
            self._qpos[:] = q
            mujoco.mj_kinematics(model, data)
            error = self._foot_errors()
            position_error = max(math.sqrt(error[0:3] @ error[0:3]), math.sqrt(error[6:9] @ error[6:9]))
            orientation_error = max(math.sqrt(error[3:6] @ error[3:6]), math.sqrt(error[9:12] @ error[9:12]))
            at_best = position_error + orientation_error < best_error[0] + best_error[1]
            if at_best:
                best_q[:], best_error = q, (position_error, orientation_error)
            if position_error <= params.tolerance_m and orientation_error <= params.tolerance_rad:
                break
            mujoco.mj_comPos(model, data)
            step = np.linalg.solve(self._leg_jacobian_normal(), self._jacobian.T @ error)
            step *= min(1.0, self._max_step_rad / max(np.abs(step).max(), 1e-300))
            for k, (qpos, _, low, high) in enumerate(self._legs):
                q[qpos] = np.minimum(np.maximum(q[qpos] + step[6 * k : 6 * k + 6], low), high)
        q[:] = best_q
        if at_best:  # the kinematics are the best iterate's already: only the motion's Jacobians need mj_comPos
            mujoco.mj_comPos(model, data)
        else:
            self._kinematics_at_solution()
        return (float(best_error[0]), float(best_error[1])), iterations

    def _motion(self, reference: BodyReference) -> tuple[FloatArray, FloatArray]:
        """(qvel, qacc) of the solution moving as the reference asks, feet still.

        The pelvis twist is the reference's linear velocity and the angular
        velocity (roll rate, pitch rate, 0) (small tilts), the legs the joint
        rates that keep both soles still: J_leg q̇_leg = −J_base q̇_base, and
        the same for accelerations, without the J̇·q̇ terms (second order in
        the joint speeds, which are small in standing balance).
        """
        robot, model, data = self.robot, self.robot.model, self._data
        rotation = data.xmat[robot.pelvis].reshape(3, 3)
        d0 = robot.root_dof
        twists = np.zeros((6, 2))  # the pelvis twists (linear; the free joint's ω, which is local): velocity, acceleration
        twists[:3, 0] = reference.pelvis_velocity_m_s
        twists[3:, 0] = rotation.T @ np.array([reference.torso_roll_rate_rad_s, reference.torso_pitch_rate_rad_s, 0.0])
        twists[:3, 1] = reference.pelvis_acceleration_m_s2
        twists[3:, 1] = rotation.T @ np.array([reference.torso_roll_acceleration_rad_s2,
                                               reference.torso_pitch_acceleration_rad_s2, 0.0])
        normal = self._leg_jacobian_normal()  # the legs' block-diagonal Jacobian at the solution
        rhs = self._rhs  # (12, 2): each foot's −J_base·twists
        for k, base_jacobian in enumerate(self._foot_base_jacobians):
            rhs[6 * k : 6 * k + 6] = -base_jacobian @ twists
        legs = np.linalg.solve(normal, self._jacobian.T @ rhs)
        results = np.zeros((2, model.nv))  # qvel, qacc
        results[:, d0 : d0 + 6] = twists.T
        for k, (_, dof, _, _) in enumerate(self._legs):
            results[:, dof] = legs[6 * k : 6 * k + 6].T
        return results[0], results[1]

    def _foot_errors(self) -> FloatArray:
        """[e_p, e_r] of the left then the right foot, (12,)."""
        error, positions, rotations = self._error, self._site_xpos, self._site_xmat
        for k, (site, (p_target, r_target)) in enumerate(zip(self._sole_sites, self._foot_targets)):
            error[6 * k : 6 * k + 3] = p_target - positions[site]
            error[6 * k + 3 : 6 * k + 6] = rotation_error(r_target, rotations[site].reshape(3, 3))
        return error

    def _leg_jacobian_normal(self) -> FloatArray:
        """JᵀJ + λ²I of the block-diagonal 12 × 12 leg Jacobian (kept in self._jacobian)."""
        model, data, jac = self.robot.model, self._data, self._jacobian
        base = slice(self.robot.root_dof, self.robot.root_dof + 6)
        for k, (site, (_, dof, _, _)) in enumerate(zip(self._sole_sites, self._legs)):
            mujoco.mj_jacSite(model, data, self._jac_p, self._jac_r, site)
            cols = slice(6 * k, 6 * k + 6)
            jac[6 * k : 6 * k + 3, cols] = self._jac_p[:, dof]
            jac[6 * k + 3 : 6 * k + 6, cols] = self._jac_r[:, dof]
            self._foot_base_jacobians[k][:3] = self._jac_p[:, base]
            self._foot_base_jacobians[k][3:] = self._jac_r[:, base]
        return jac.T @ jac + self._damping
