"""RobotInfo from a RobotModel: what the controllers may know of the robot."""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from poise.types import BodyReference, RobotInfo
from poise.geometry import convex_hull
from poise.rotations import torso_angles
from poise.robot.ik import LegIK
from poise.robot.model import RobotModel
from poise.robot.spec import RobotSpec, per_spec

#: Half the pelvis displacement of the central difference behind ``com_per_pelvis`` (m).
_PELVIS_PROBE_M = 0.005


def com_per_pelvis(robot: RobotModel) -> np.ndarray:
    """∂c/∂p_pelvis in x and y: the CoM's move per metre of pelvis move, feet and torso held.

    A central difference of ±5 mm about the standing posture through the leg
    IK (the whole-body CoM of each solution by MuJoCo's kinematics).
    """
    model = robot.model
    data = mujoco.MjData(model)
    ik = LegIK(robot)
    standing = robot.standing_data()
    pelvis = standing.xpos[robot.pelvis].copy()
    pitch, roll = torso_angles(standing.xmat[robot.torso].reshape(3, 3))

    def com(offset: np.ndarray) -> np.ndarray:
        data.qpos[:] = ik.solve(BodyReference(pelvis + offset, pitch, roll)).qpos
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        return data.subtree_com[robot.pelvis].copy()

    ratios = np.zeros(2)
    for axis in range(2):
        offset = np.zeros(3)
        offset[axis] = _PELVIS_PROBE_M
        ratios[axis] = (com(offset) - com(-offset))[axis] / (2.0 * _PELVIS_PROBE_M)
    return ratios


def robot_info(robot: RobotModel, ts: float) -> RobotInfo:
    """The controller-side facts of ``robot`` in its standing posture.

    The three-mass split follows the paper (III-C): U_B is everything but the
    legs (torso, pelvis, arms, head); L_B is one leg without its foot, lumped
    at the hip; the rest (a leg and both feet) sits at the feet. A leg is the
    subtree of a ``leg_root_bodies`` body, a foot the subtree of the body its
    last leg joint moves.
    """
    model = robot.model
    data = robot.standing_data()
    total = robot.mass_kg
    leg_roots = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in robot.spec.leg_root_bodies]
    foot_bodies = [
        int(model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f.spec.leg_joints[-1])])
        for f in robot.feet
    ]
    legs_mass = sum(float(model.body_subtreemass[b]) for b in leg_roots)
    feet_mass = sum(float(model.body_subtreemass[b]) for b in foot_bodies)
    upper_mass = total - legs_mass
    leg_mass = (legs_mass - feet_mass) / 2.0
    com_total = data.subtree_com[robot.pelvis] * total
    com_legs = sum(data.subtree_com[b] * model.body_subtreemass[b] for b in leg_roots)
    upper_com = (com_total - com_legs) / upper_mass
    hip_centre = np.mean([data.xpos[b] for b in leg_roots], axis=0)
    corners = np.concatenate([f.sole_corners_in(data) for f in robot.feet])
    pitch, roll = torso_angles(data.xmat[robot.torso].reshape(3, 3))
    foot = robot.feet[0].spec
    return RobotInfo(
        mass_kg=total,
        com_height_m=float(data.subtree_com[robot.pelvis][2] - corners[:, 2].mean()),
        upper_body_mass_kg=upper_mass,
        leg_mass_kg=leg_mass,
        upper_body_com_from_hip_m=upper_com - hip_centre,
        standing_pelvis_m=data.xpos[robot.pelvis].copy(),
        standing_torso_pitch_rad=pitch,
        standing_torso_roll_rad=roll,
        support_polygon_m=convex_hull(corners[:, :2]),
        sole_x_m=foot.sole_x_m,
        sole_y_m=foot.sole_y_m,
        ft_height_m=foot.ft_height_m,
        com_per_pelvis=com_per_pelvis(robot),
        ts=ts,
        joint_torque_limits_nm=robot.joint_torque_limits_nm,
        standing_joint_positions_rad=robot.stand_qpos[robot.joint_qpos].copy(),
        joint_range_rad=robot.joint_range.copy(),
    )


def standing_info(spec: RobotSpec, ts: float) -> RobotInfo:
    """:func:`robot_info` of the spec's own model (as :meth:`~poise.robot.spec.RobotSpec.compile` makes it):
    computed once per process and period ``ts`` (s), a copy each call."""
    return copy.deepcopy(per_spec(spec, ("standing info", float(ts).hex()),
                                  lambda: robot_info(RobotModel(spec, spec.compile()), ts)))
