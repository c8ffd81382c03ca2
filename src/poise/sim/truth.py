"""Ground truth from the simulator, for logging and for checking the estimator.

Nothing here may feed a controller: the controllers see only
:class:`poise.types.SensorReadings` through the estimator.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.rotations import torso_angles
from poise.robot.model import RobotModel

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class TrueState:
    """What really happened this sample (world frame, SI units).

    Attributes:
        com_m, com_velocity_m_s: whole-body CoM of the robot and its velocity.
        zmp_m: centre of pressure of the floor's contact forces on the robot (x, y),
            NaN when nothing touches the floor; on flat ground it is the ZMP.
        torso_pitch_rad, torso_roll_rad: the torso body's inclination.
        pelvis_height_m: pelvis origin above the floor.
        contact_force_z_n: total vertical force of the floor on the robot.
    """

    com_m: FloatArray
    com_velocity_m_s: FloatArray
    zmp_m: FloatArray
    torso_pitch_rad: float
    torso_roll_rad: float
    pelvis_height_m: float
    contact_force_z_n: float

    def with_contact(self, zmp_m: FloatArray, contact_force_z_n: float) -> "TrueState":
        """This state with the contact part of another instant's constraint forces (``dataclasses.replace``
        of the two fields, built directly: it runs every control period)."""
        return TrueState(self.com_m, self.com_velocity_m_s, zmp_m, self.torso_pitch_rad, self.torso_roll_rad,
                         self.pelvis_height_m, contact_force_z_n)


class TruthProbe:
    """Reads :class:`TrueState` from a simulation of a RobotModel."""

    def __init__(self, robot: RobotModel, floor_geom: str = "floor") -> None:
        self.robot = robot
        model = robot.model
        self.floor = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, floor_geom))
        robot_bodies = set(robot.robot_bodies().tolist())
        self._robot_geom = [int(model.geom_bodyid[g]) in robot_bodies for g in range(model.ngeom)]
        self._jac = np.zeros((3, model.nv))
        self._force = np.zeros(6)

    def floor_contacts(self, data: mujoco.MjData) -> list[tuple[int, int]]:
        """(contact index, robot geom) of every contact between the floor and the robot."""
        if data.ncon == 0:
            return []
        floor, robot_geom, hits = self.floor, self._robot_geom, []
        for i, (a, b) in enumerate(data.contact.geom[: data.ncon].tolist()):  # plain ints: a handful of contacts
            other = b if a == floor else a if b == floor else -1
            if other >= 0 and robot_geom[other]:
                hits.append((i, other))
        return hits

    def contact_pressure(self, data: mujoco.MjData,
                         contacts: list[tuple[int, int]] | None = None) -> tuple[FloatArray, float]:
        """(centre of pressure (x, y), total vertical force) of the floor on the robot.

        Call after the constraint forces of the current contacts are computed
        (after ``mj_step2`` or ``mj_forward``); ``contacts`` is
        :meth:`floor_contacts` of the same state if already taken.
        """
        model = self.robot.model
        contacts = self.floor_contacts(data) if contacts is None else contacts
        if not contacts:
            return np.full(2, np.nan), 0.0
        # Read once, as plain floats: each access of data.contact copies, and the sums are a few numbers.
        frames, positions = data.contact.frame.tolist(), data.contact.pos.tolist()
        force = self._force
        total_fz = moment_x = moment_y = 0.0
        for i, _ in contacts:
            mujoco.mj_contactForce(model, data, i, force)
            f0, f1, f2 = force[:3].tolist()
            # World z of the contact force: rows of the frame are normal, tangent 1, tangent 2.
            frame = frames[i]
            fz = abs(frame[2] * f0 + frame[5] * f1 + frame[8] * f2)  # the floor pushes up
            total_fz += fz
            moment_x += fz * positions[i][0]
            moment_y += fz * positions[i][1]
        if total_fz <= 0.0:
            return np.full(2, np.nan), 0.0
        return np.array([moment_x / total_fz, moment_y / total_fz]), total_fz

    def read(self, data: mujoco.MjData, contact: tuple[FloatArray, float] | None = None) -> TrueState:
        """The true state of ``data``'s current kinematics (after ``mj_step1`` or ``mj_forward``).

        Args:
            contact: :meth:`contact_pressure` of the same state, if taken already
                (the control loop takes it after ``mj_step2``); computed here otherwise.
        """
        robot, model = self.robot, self.robot.model
        zmp, total_fz = contact if contact is not None else self.contact_pressure(data)
        mujoco.mj_jacSubtreeCom(model, data, self._jac, robot.pelvis)
        pitch, roll = torso_angles(data.xmat[robot.torso].reshape(3, 3))
        return TrueState(
            com_m=data.subtree_com[robot.pelvis].copy(),
            com_velocity_m_s=self._jac @ data.qvel,
            zmp_m=zmp,
            torso_pitch_rad=pitch,
            torso_roll_rad=roll,
            pelvis_height_m=float(data.xpos[robot.pelvis][2]),
            contact_force_z_n=total_fz,
        )
