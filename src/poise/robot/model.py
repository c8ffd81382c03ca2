"""RobotModel: a MuJoCo model with a spec's names resolved to indices."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.robot.spec import FootSpec, RobotSpec

IntArray = NDArray[np.int64]
FloatArray = NDArray[np.float64]


def as_index(addresses: IntArray) -> slice | IntArray:
    """``addresses`` as an index: a slice when they are consecutive and increasing (indexing with it is
    a view, no copy; the same elements as the array), else the array itself."""
    if len(addresses) and np.array_equal(addresses, np.arange(addresses[0], addresses[0] + len(addresses))):
        return slice(int(addresses[0]), int(addresses[0]) + len(addresses))
    return addresses


def _id(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    return int(mujoco.mj_name2id(model, kind, name))


@dataclass(frozen=True, eq=False)
class FootIndex:
    """Indices of one foot in a model."""

    spec: FootSpec
    sole_body: int
    sole_site: int
    sole_geom: int
    ft_site: int
    force_adr: int  # sensordata slice start (3 values)
    torque_adr: int
    leg_qpos: IntArray  # qpos addresses of the six leg joints
    leg_dof: IntArray  # dof addresses of the six leg joints
    leg_range: FloatArray  # (6, 2) joint limits (rad)

    @cached_property
    def sole_corners(self) -> FloatArray:
        """(4, 3) corners of the sole rectangle in the sole-site frame (z = 0)."""
        (x0, x1), (y0, y1) = self.spec.sole_x_m, self.spec.sole_y_m
        return np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])

    def sole_corners_in(self, data: mujoco.MjData) -> FloatArray:
        """(4, 3) the sole's corners in the world (m), the kinematics of ``data`` computed: p + R·c per corner c,
        p and R the sole site's position and orientation."""
        return data.site_xpos[self.sole_site] + self.sole_corners @ data.site_xmat[self.sole_site].reshape(3, 3).T


class RobotModel:
    """A spec bound to a compiled MuJoCo model.

    Args:
        spec: the robot's spec.
        model: a model containing the robot (possibly with extra bodies such as a ball).
    """

    def __init__(self, spec: RobotSpec, model: mujoco.MjModel) -> None:
        spec.check(model)
        self.spec = spec
        self.model = model
        obj = mujoco.mjtObj
        self.pelvis = _id(model, obj.mjOBJ_BODY, spec.pelvis_body)
        self.torso = _id(model, obj.mjOBJ_BODY, spec.torso_body)
        self.imu_site = _id(model, obj.mjOBJ_SITE, spec.imu_site)
        self.root_qpos = int(model.jnt_qposadr[model.body_jntadr[self.pelvis]])
        self.root_dof = int(model.jnt_dofadr[model.body_jntadr[self.pelvis]])
        self.imu_quat_adr = self._sensor_adr(spec.imu_quat_sensor)
        self.imu_gyro_adr = self._sensor_adr(spec.imu_gyro_sensor)
        self.imu_acc_adr = self._sensor_adr(spec.imu_acc_sensor)
        self.actuated_joints = spec.actuated_joints(model)
        joint_ids = [_id(model, obj.mjOBJ_JOINT, j) for j in self.actuated_joints]
        self.joint_qpos: IntArray = np.array([model.jnt_qposadr[j] for j in joint_ids])
        self.joint_dof: IntArray = np.array([model.jnt_dofadr[j] for j in joint_ids])
        self.joint_range: FloatArray = np.array([model.jnt_range[j] for j in joint_ids])
        self.feet = tuple(self._foot(f) for f in spec.feet)
        self.waist_qpos: IntArray = np.array(
            [model.jnt_qposadr[_id(model, obj.mjOBJ_JOINT, j)] for j in spec.waist_joints], dtype=int
        )
        key = _id(model, obj.mjOBJ_KEY, spec.keyframe)
        self.stand_qpos: FloatArray = model.key_qpos[key].copy()
        self.stand_ctrl: FloatArray = model.key_ctrl[key].copy()

    def place(self, qpos: FloatArray, pelvis_position_m: FloatArray, pelvis_quat: FloatArray,
              joint_positions_rad: FloatArray) -> FloatArray:
        """Write a configuration into ``qpos`` (this model's layout; other entries left): the pelvis at
        ``pelvis_position_m`` (m) turned by ``pelvis_quat`` (w, x, y, z), the actuated joints at
        ``joint_positions_rad`` (actuator order). Returns ``qpos``."""
        q0 = self.root_qpos
        qpos[q0 : q0 + 3] = pelvis_position_m
        qpos[q0 + 3 : q0 + 7] = pelvis_quat
        qpos[self.joint_qpos] = joint_positions_rad
        return qpos

    @property
    def mass_kg(self) -> float:
        """The robot's total mass (the pelvis subtree), kg."""
        return float(self.model.body_subtreemass[self.pelvis])

    @property
    def joint_torque_limits_nm(self) -> FloatArray:
        """Each actuator's motor torque limit (N·m), actuator order; inf where the model sets none."""
        model = self.model
        return np.where(model.actuator_forcelimited.astype(bool), np.abs(model.actuator_forcerange).max(axis=1),
                        np.inf)

    def _sensor_adr(self, name: str) -> int:
        return int(self.model.sensor_adr[_id(self.model, mujoco.mjtObj.mjOBJ_SENSOR, name)])

    def _foot(self, foot: FootSpec) -> FootIndex:
        model, obj = self.model, mujoco.mjtObj
        joints = [_id(model, obj.mjOBJ_JOINT, j) for j in foot.leg_joints]
        return FootIndex(
            spec=foot,
            sole_body=_id(model, obj.mjOBJ_BODY, foot.sole_body),
            sole_site=_id(model, obj.mjOBJ_SITE, foot.sole_site),
            sole_geom=_id(model, obj.mjOBJ_GEOM, foot.sole_geom),
            ft_site=_id(model, obj.mjOBJ_SITE, foot.ft_site),
            force_adr=self._sensor_adr(foot.force_sensor),
            torque_adr=self._sensor_adr(foot.torque_sensor),
            leg_qpos=np.array([model.jnt_qposadr[j] for j in joints]),
            leg_dof=np.array([model.jnt_dofadr[j] for j in joints]),
            leg_range=np.array([model.jnt_range[j] for j in joints]),
        )

    def robot_bodies(self) -> IntArray:
        """Ids of every body in the robot's tree (the pelvis subtree)."""
        ids = [self.pelvis]
        for b in range(self.model.nbody):
            parent = b
            while parent not in (0, self.pelvis):
                parent = int(self.model.body_parentid[parent])
            if parent == self.pelvis and b != self.pelvis:
                ids.append(b)
        return np.array(sorted(ids))

    def standing_data(self) -> mujoco.MjData:
        """A fresh MjData at the standing keyframe, kinematics computed."""
        data = mujoco.MjData(self.model)
        data.qpos[:] = self.stand_qpos
        data.ctrl[:] = self.stand_ctrl
        mujoco.mj_forward(self.model, data)
        return data
