"""State estimation from encoders, the pelvis IMU and the ankle F/T sensors only.

Never from simulator ground truth: the estimator owns a MuJoCo model of the
robot (the controller's model, which in robustness studies may differ from
the simulated one) and runs its kinematics on the measured joint angles.

- Floating base: orientation from the IMU; position from leg kinematics with
  the loaded feet flat at their anchors (a foot that bears more than
  ``contact_load_n`` anchors the base, weighted by its load). The anchors are
  where the feet stood at :meth:`Estimator.reset`; a foot that lands while the
  other stands is anchored where the kinematics from the standing one put it
  (leg odometry), and the frame moves to stay midway between the anchors.
- Base linear velocity from the same no-slip condition, J_foot·v = 0; angular
  velocity from the gyro; joint velocities from the encoders.
- Whole-body CoM from the kinematics; its velocity J_com·v, then a first-order
  low-pass at ``velocity_cutoff_hz`` (y ← y + (1 − a)(x − y), a = e^{−2π f Ts}).
- ZMP from the two F/T sensors: each foot's CoP p_x = (−τ_y − d·F_x)/F_z,
  p_y = (τ_x − d·F_y)/F_z in its sensor frame (d the sensor height above the
  sole), mapped to the world and averaged weighted by the loads.
- Support polygon: convex hull of the loaded soles' corners, flat at their anchors.
- Torso pitch θ = atan2(z_x, z_z) and roll φ = atan2(−z_y, z_z) of the torso
  body's z axis (pitch positive leaning forward; roll positive about +x, the
  top moving to the robot's right), and their exact rates from the torso's angular velocity.

The world frame is the feet's: origin midway between the anchored sole sites,
on the sole plane, x forward as at reset. Why the frame follows the feet
(measured on COMAN, 2026-12-22): with anchors fixed at reset, feet that have
moved apart no longer agree with their anchors (450 N for 0.1 s forward-left
at the pelvis slides and turns the stance foot while the other is in the
air), and the base, a load-weighted mean over them, moves with the load
shifting between the feet: integrated-ni's CoM estimate jumped 46 mm in one
period at the landing and 72 mm more within 0.4 s; in the open loop's run
the support polygon seen from the CoM was 41 mm off. Re-anchored in a fixed
frame the CoM was right, but the stabilizers, which hold the CoM where it
stood at reset, then held it off the middle of feet that had moved (200 N
for 0.1 s sideways at the pelvis: integrated-ni's CoM settled in 1.03 s
instead of 0.71 s, the feet's loads left at 163 and 139 N). Midway between
the anchors the CoM estimate steps once, by half the landed foot's
displacement, and the rest CoM is again over the middle of the feet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.geometry import convex_hull
from poise.robot.limits import Limits
from poise.robot.model import RobotModel, as_index
from poise.robot.plausibility import Plausibility
from poise.rotations import tilt_rates, torso_angles
from poise.types import RobotState, SensorReadings

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class EstimatorParams:
    """Estimator settings.

    Attributes:
        contact_load_n: a foot is in contact above this load (N); 10 N is the
            floor the compliant stabilizer's authors used.
        velocity_cutoff_hz: low-pass cut-off of the CoM velocity and torso rates (Hz);
            50 Hz keeps the lag near 3 ms, well inside the 5 ms control period.
    """

    contact_load_n: float = 10.0
    velocity_cutoff_hz: float = 50.0


class Estimator:
    """Estimates a :class:`RobotState` from :class:`SensorReadings`.

    Args:
        robot: the controller's model of the robot.
        ts: sample time (s).
        params: settings.
        limits: the physical bounds a plausible reading keeps within (default: the robot spec's).
    """

    def __init__(self, robot: RobotModel, ts: float, params: EstimatorParams | None = None,
                 limits: Limits | None = None) -> None:
        self.robot = robot
        self.params = params or EstimatorParams()
        self.plausibility = Plausibility(robot, limits)
        self.ts = ts
        model = robot.model
        self._data = mujoco.MjData(model)
        self._data.qpos[:] = robot.stand_qpos
        self._jac_p = np.zeros((3, model.nv))
        self._jac_r = np.zeros((3, model.nv))
        self._jac_com = np.zeros((3, model.nv))
        # IMU frame in the pelvis frame: q_pelvis = q_imu ⊗ q_site⁻¹.
        self._site_quat_inv = np.zeros(4)
        mujoco.mju_negQuat(self._site_quat_inv, model.site_quat[robot.imu_site])
        self._filter_a = math.exp(-2.0 * math.pi * self.params.velocity_cutoff_hz * ts)
        self._quat = np.zeros(4)
        self._joint_qpos, self._joint_dof = as_index(robot.joint_qpos), as_index(robot.joint_dof)
        self._sole_sites = [f.sole_site for f in robot.feet]
        self._sole_index = np.array(self._sole_sites)  # an index array: numpy converts a list on every use
        # Views of the working data's arrays (MjData keeps its buffers: one attribute lookup, not one a use).
        self._qpos, self._site_xpos, self._site_xmat = self._data.qpos, self._data.site_xpos, self._data.site_xmat
        self._anchors = np.zeros((2, 3))
        self._anchor_rotations: list[FloatArray] = []
        self._polygons = {}
        self._contact = [True] * len(robot.feet)  # which feet bore a load at the last update
        self._last: RobotState | None = None

    def _kinematics(self, readings: SensorReadings) -> None:
        """Forward kinematics with the base at the origin, oriented by the IMU."""
        robot, data, qpos, quat = self.robot, self._data, self._qpos, self._quat
        q0 = robot.root_qpos
        qpos[q0 : q0 + 3] = 0.0
        mujoco.mju_mulQuat(quat, readings.imu_quat, self._site_quat_inv)
        mujoco.mju_normalize4(quat)
        qpos[q0 + 3 : q0 + 7] = quat
        qpos[self._joint_qpos] = readings.joint_positions_rad
        mujoco.mj_kinematics(robot.model, data)
        mujoco.mj_comPos(robot.model, data)

    def _loads(self, readings: SensorReadings) -> FloatArray:
        return -readings.foot_forces_n[:, 2]

    def reset(self, readings: SensorReadings) -> RobotState:
        """Anchor the feet where they are now and return the first estimate."""
        self._kinematics(readings)
        soles = np.array([self._data.site_xpos[f.sole_site] for f in self.robot.feet])
        offset = soles.mean(axis=0)
        self._anchors = soles - offset
        self._anchor_rotations = [self._data.site_xmat[f.sole_site].reshape(3, 3).copy() for f in self.robot.feet]
        self._polygons: dict[tuple[bool, ...], FloatArray] = {}
        self._contact = [True] * len(self.robot.feet)
        self._last = None
        return self.update(readings)

    def _anchor_landed_feet(self, contact: NDArray[np.bool_], loads: FloatArray, soles: FloatArray) -> None:
        """Anchor each foot that lands while another stands where the standing feet's kinematics put it.

        With b = Σ_s w_s (a_s − s_s) the base from the standing feet s (anchors a,
        sole sites s relative to the base, weights w ∝ load), a landed foot l gets
        a_l = b + s_l in x and y (its height stays on the sole plane); then every
        anchor moves by the same vector to keep the origin midway between them.
        Feet that land together after a flight keep their anchors: nothing stood
        to measure them from. At a landing every loaded foot's anchor also turns
        about the vertical by the yaw its sole turned since then (the IMU sees
        it: a foot that slid also turned, 12° under 450 N forward-left at the
        pelvis, and the polygon of unturned anchors put a corner 25 mm off).

        Args:
            contact: which feet bear more than ``contact_load_n`` now.
            loads: the feet's vertical loads (N).
            soles: the sole sites relative to the base, (2, 3).
        """
        before, now = self._contact, contact.tolist()  # plain bools: this runs every sample, a landing rarely
        self._contact = now
        landed = [n and not b for b, n in zip(before, now)]
        standing = [n and b for b, n in zip(before, now)]
        if not (any(landed) and any(standing)):
            return
        weights = np.where(standing, loads, 0.0)
        base = (weights / weights.sum()) @ (self._anchors - soles)
        mask = np.array(landed)
        self._anchors[mask, :2] = base[:2] + soles[mask, :2]
        self._anchors[:, :2] -= self._anchors[:, :2].mean(axis=0)
        for k in np.flatnonzero(contact).tolist():
            self._anchor_rotations[k] = _yawed(self._anchor_rotations[k],
                                               self._site_xmat[self._sole_sites[k]].reshape(3, 3))
        self._polygons.clear()

    def update(self, readings: SensorReadings) -> RobotState:
        """The estimate for this sample (the last good one, flagged, if the readings are implausible)."""
        last = self._last
        fault = self.plausibility.fault(readings) if last is None else self.plausibility.fault(
            readings, last.joint_positions_rad, max(readings.time_s - last.time_s, self.ts))
        if fault is not None:
            if last is None:
                raise ValueError(f"cannot start the estimator on faulty readings: {fault}")
            return replace(last, time_s=readings.time_s, fault=fault)

        robot, model, data = self.robot, self.robot.model, self._data
        self._kinematics(readings)
        loads = self._loads(readings)
        contact = loads > self.params.contact_load_n
        soles0 = self._site_xpos[self._sole_index]
        self._anchor_landed_feet(contact, loads, soles0)
        weights = np.where(contact, loads, 0.0)
        if weights.sum() <= 0.0:  # nothing loaded (airborne): trust both anchors equally
            weights = np.ones(2)
        weights = weights / weights.sum()
        base = weights @ (self._anchors - soles0)

        # Velocities: v = [base linear (unknown), base angular (gyro), joints (encoders)].
        v = np.zeros(model.nv)
        d0 = robot.root_dof
        v[d0 + 3 : d0 + 6] = readings.imu_gyro_rad_s  # IMU axes = pelvis axes (site quat folded in above)
        v[self._joint_dof] = readings.joint_velocities_rad_s
        base_velocity = np.zeros(3)
        tilt, tilt_rate = [0.0, 0.0], [0.0, 0.0]  # (pitch, roll), plain floats
        for w, site, at_reset in zip(weights.tolist(), self._sole_sites, self._anchor_rotations):
            if w == 0.0:
                continue
            mujoco.mj_jacSite(model, data, self._jac_p, self._jac_r, site)
            base_velocity -= w * (self._jac_p @ v)  # J_lin has I on the base's linear dofs
            turn = self._site_xmat[site].reshape(3, 3) @ at_reset.T  # the sole's turn since reset
            # the base's linear velocity (still zero in v here) does not turn a sole
            for k, (angle, rate) in enumerate(zip(torso_angles(turn), tilt_rates(turn[:, 2], self._jac_r @ v))):
                tilt[k] += w * angle
                tilt_rate[k] += w * rate
        v[d0 : d0 + 3] = base_velocity
        mujoco.mj_jacSubtreeCom(model, data, self._jac_com, robot.pelvis)
        com_velocity = self._jac_com @ v
        mujoco.mj_jacBody(model, data, None, self._jac_r, robot.torso)
        omega = self._jac_r @ v

        torso_rot = data.xmat[robot.torso].reshape(3, 3)
        pitch, roll = torso_angles(torso_rot)
        pitch_rate, roll_rate = tilt_rates(torso_rot[:, 2], omega)
        zmp = self._zmp(readings, loads, contact, base)
        polygon = self._polygon(contact)

        if last is not None and last.fault is None:
            a = self._filter_a
            com_velocity = a * last.com_velocity_m_s + (1.0 - a) * com_velocity
            pitch_rate = a * last.torso_pitch_rate_rad_s + (1.0 - a) * pitch_rate
            roll_rate = a * last.torso_roll_rate_rad_s + (1.0 - a) * roll_rate
        q0 = robot.root_qpos
        state = RobotState(
            time_s=readings.time_s,
            com_m=data.subtree_com[robot.pelvis] + base,
            com_velocity_m_s=com_velocity,
            zmp_m=zmp,
            support_polygon_m=polygon,
            torso_pitch_rad=pitch,
            torso_roll_rad=roll,
            torso_pitch_rate_rad_s=float(pitch_rate),
            torso_roll_rate_rad_s=float(roll_rate),
            pelvis_position_m=base.copy(),
            pelvis_quat=data.qpos[q0 + 3 : q0 + 7].copy(),
            foot_loads_n=loads,
            sole_positions_m=soles0 + base,
            joint_positions_rad=readings.joint_positions_rad.copy(),
            joint_velocities_rad_s=readings.joint_velocities_rad_s.copy(),
            pelvis_velocity_m_s=base_velocity,
            pelvis_angular_velocity_rad_s=readings.imu_gyro_rad_s.copy(),
            support_tilt_rad=np.array(tilt),
            support_tilt_rate_rad_s=np.array(tilt_rate),
        )
        self._last = state
        return state

    def _polygon(self, contact: NDArray[np.bool_]) -> FloatArray:
        """Convex hull of the loaded feet's soles, flat at their anchors (cached per contact pattern)."""
        key = tuple(contact.tolist())
        polygon = self._polygons.get(key)
        if polygon is None:
            corners = [anchor[:2] + foot.sole_corners[:, :2] @ self._anchor_rotations[k][:2, :2].T
                       for k, (foot, anchor) in enumerate(zip(self.robot.feet, self._anchors)) if key[k]]
            polygon = convex_hull(np.concatenate(corners)) if corners else np.zeros((0, 2))
            self._polygons[key] = polygon
        return polygon

    def _zmp(self, readings: SensorReadings, loads: FloatArray, contact: FloatArray, base: FloatArray) -> FloatArray:
        """Load-weighted CoP of the loaded feet, world x-y (NaN if none is loaded)."""
        total, weighted_x, weighted_y = 0.0, 0.0, 0.0
        forces, torques, load = readings.foot_forces_n.tolist(), readings.foot_torques_nm.tolist(), loads.tolist()
        for k, foot in enumerate(self.robot.feet):
            if not contact[k]:
                continue
            force, torque = forces[k], torques[k]
            d = foot.spec.ft_height_m
            cop_local = np.array([(-torque[1] - d * force[0]) / force[2], (torque[0] - d * force[1]) / force[2], -d])
            cop = self._site_xpos[foot.ft_site] + base + self._site_xmat[foot.ft_site].reshape(3, 3) @ cop_local
            cop_x, cop_y = cop[:2].tolist()
            weighted_x += load[k] * cop_x
            weighted_y += load[k] * cop_y
            total += load[k]
        return np.array([weighted_x / total, weighted_y / total]) if total > 0.0 else np.full(2, np.nan)


def _yawed(anchor: FloatArray, now: FloatArray) -> FloatArray:
    """``anchor`` turned about the world vertical by the yaw between it and ``now`` (rotation matrices, 3 × 3).

    Yaw ψ = atan2(R₁₀, R₀₀) of each; the result is R_z(ψ_now − ψ_anchor)·anchor, so the anchor's tilt
    (its flatness on the ground) is kept.
    """
    turn = math.atan2(now[1, 0], now[0, 0]) - math.atan2(anchor[1, 0], anchor[0, 0])
    c, s = math.cos(turn), math.sin(turn)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ anchor
