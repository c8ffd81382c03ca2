"""The data that flows between poise's stages, with no simulator attached.

::

    SensorReadings ─► Estimator ─► RobotState ─┬─► Stabilizer ─► BodyReference ─► IK ─► IkSolution ─┬─► JointTargets
                                               │   (knows RobotInfo)                                │
                                               └─► WholeBodyPlanner ─► JointReference ──────────────┘
                                                   (rolls its candidate plans out: Trajectories)

A stabilizer, a user's own controller or a program driving a real robot
deals only in these; none of them needs MuJoCo (this module imports numpy
alone). World frame: the feet's at the estimator's reset (origin midway
between the sole sites, on the sole plane, x forward); SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # a type only: the spec module needs MuJoCo, this one must not
    from poise.robot.spec import RobotSpec

FloatArray = NDArray[np.float64]

#: How the joints are driven: the robot's own compliant servos, or stiff joint motors (the paper's assumption).
Actuation = Literal["series-elastic", "stiff"]


@dataclass(frozen=True)
class RobotSetup:
    """A robot as a balance pipeline connects to it: what it is and how its joints are driven.

    Attributes:
        spec: the robot's description; the pipeline builds its own model of the robot from it.
        control_dt_s: the control period Ts (s): one reading in, one set of joint targets out.
        physics_dt_s: the joints' update period (s): stiff joints take one reference per physics step.
        actuation: ``series-elastic`` (servo targets that carry the commanded motion's torque) or
            ``stiff`` (joint references tracked by stiff motors).
    """

    spec: RobotSpec
    control_dt_s: float
    physics_dt_s: float
    actuation: Actuation = "series-elastic"

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.control_dt_s / self.physics_dt_s))


@dataclass(frozen=True, eq=False)
class SensorReadings:
    """One sample of every sensor (SI units).

    Attributes:
        time_s: when the sample was taken.
        joint_positions_rad, joint_velocities_rad_s: encoders, actuator order.
        imu_quat: pelvis IMU orientation (w, x, y, z), world from IMU frame.
        imu_gyro_rad_s: angular velocity in the IMU frame.
        imu_acc_m_s2: specific force in the IMU frame.
        foot_forces_n, foot_torques_nm: (2, 3) each, left then right: the
            ankle F/T sensors (force and torque of the foot on the sole plate,
            in the sensor frame; under load the force's z is negative).
    """

    time_s: float
    joint_positions_rad: FloatArray
    joint_velocities_rad_s: FloatArray
    imu_quat: FloatArray
    imu_gyro_rad_s: FloatArray
    imu_acc_m_s2: FloatArray
    foot_forces_n: FloatArray
    foot_torques_nm: FloatArray

    #: The array fields, in the order of :meth:`values`.
    ARRAYS: ClassVar[tuple[str, ...]] = ("joint_positions_rad", "joint_velocities_rad_s", "imu_quat", "imu_gyro_rad_s",
                                         "imu_acc_m_s2", "foot_forces_n", "foot_torques_nm")

    def values(self) -> FloatArray:
        """Every reading but the time in one vector, the fields in :data:`ARRAYS` order (a copy)."""
        return np.concatenate((self.joint_positions_rad, self.joint_velocities_rad_s, self.imu_quat,
                               self.imu_gyro_rad_s, self.imu_acc_m_s2, np.ravel(self.foot_forces_n),
                               np.ravel(self.foot_torques_nm)))

    def check_shapes(self, joints: int) -> None:
        """Raise a one-line ConfigError naming the first field that is no array of numbers of its shape.

        ``joints``: the robot's actuated joints (the encoders' length). A
        reading of the wrong shape or kind is a program's mistake, not a
        sensor's glitch: it is named, not held as a fault.
        """
        from poise.errors import ConfigError, quote  # numpy alone at import (see the module docstring)

        shapes = ((joints,), (joints,), (4,), (3,), (3,), (2, 3), (2, 3))  # in ARRAYS order
        for name, shape in zip(self.ARRAYS, shapes, strict=True):
            value = getattr(self, name)
            array = np.asarray(value) if isinstance(value, (np.ndarray, list, tuple)) else None
            if array is None or array.dtype.kind not in "fiu":
                raise ConfigError(f"readings: {name}: expected an array of numbers of shape {shape};"
                                  f" got {quote(value)}")
            if array.shape != shape:
                raise ConfigError(f"readings: {name}: expected shape {shape}; got shape {array.shape}")

    def first_non_finite(self) -> str | None:
        """The name of the first field holding a NaN or an infinity, or None."""
        if np.isfinite(self.values()).all():  # the common case, one check
            return None
        return next(name for name in self.ARRAYS if not np.isfinite(getattr(self, name)).all())


@dataclass(frozen=True, eq=False)
class RobotState:
    """The robot as the estimator sees it (world frame of the feet, SI units).

    Attributes:
        time_s: sample time.
        com_m, com_velocity_m_s: whole-body CoM and its velocity, (3,).
        zmp_m: the ZMP from the F/T sensors, (2,) (NaN when no foot is loaded).
        support_polygon_m: (k, 2) counter-clockwise vertices.
        torso_pitch_rad, torso_roll_rad: torso inclination.
        torso_pitch_rate_rad_s, torso_roll_rate_rad_s: their rates.
        pelvis_position_m: (3,); pelvis_quat: (4,) w, x, y, z.
        foot_loads_n: (2,) vertical load on each foot, left then right.
        sole_positions_m: (2, 3) sole-site positions.
        joint_positions_rad, joint_velocities_rad_s: encoders, actuator order.
        pelvis_velocity_m_s: (3,) the pelvis origin's velocity from the feet's no-slip condition (world).
        pelvis_angular_velocity_rad_s: (3,) the pelvis's angular velocity in its own frame (the IMU's gyro).
        support_tilt_rad, support_tilt_rate_rad_s: (2,) (pitch, roll) of the
            soles, load-weighted, and their rates: zero while the feet are flat.
            The IK places the body relative to flat feet, so a reference
            realigned to a measured world angle must take the feet's tilt out
            (:meth:`poise.control.attitude.AttitudeController.torso_motion`).
        fault: None, or what was wrong with this sample's readings (the state
            is then the last good one, with this flag and the new time).
    """

    time_s: float
    com_m: FloatArray
    com_velocity_m_s: FloatArray
    zmp_m: FloatArray
    support_polygon_m: FloatArray
    torso_pitch_rad: float
    torso_roll_rad: float
    torso_pitch_rate_rad_s: float
    torso_roll_rate_rad_s: float
    pelvis_position_m: FloatArray
    pelvis_quat: FloatArray
    foot_loads_n: FloatArray
    sole_positions_m: FloatArray
    joint_positions_rad: FloatArray
    joint_velocities_rad_s: FloatArray
    pelvis_velocity_m_s: FloatArray = field(default_factory=lambda: np.zeros(3))
    pelvis_angular_velocity_rad_s: FloatArray = field(default_factory=lambda: np.zeros(3))
    support_tilt_rad: FloatArray = field(default_factory=lambda: np.zeros(2))
    support_tilt_rate_rad_s: FloatArray = field(default_factory=lambda: np.zeros(2))
    fault: str | None = None


@dataclass(frozen=True)
class BodyReference:
    """What a stabilizer asks of the body (world frame of the feet).

    Attributes:
        pelvis_position_m: (3,) pelvis origin.
        torso_pitch_rad, torso_roll_rad: torso inclination (pitch +: leaning forward; roll +: about +x, leaning right).
        pelvis_velocity_m_s, pelvis_acceleration_m_s2: (3,) the motion the
            stabilizer commands through the pelvis (zero: hold).
        torso_pitch_rate_rad_s, torso_roll_rate_rad_s, torso_pitch_acceleration_rad_s2,
        torso_roll_acceleration_rad_s2: likewise for the torso.
        qp_infeasible: the stabilizer's QP had no solution inside its bounds
            this period (the reference is then its best effort).
    """

    pelvis_position_m: FloatArray
    torso_pitch_rad: float = 0.0
    torso_roll_rad: float = 0.0
    pelvis_velocity_m_s: FloatArray = field(default_factory=lambda: np.zeros(3))
    pelvis_acceleration_m_s2: FloatArray = field(default_factory=lambda: np.zeros(3))
    torso_pitch_rate_rad_s: float = 0.0
    torso_roll_rate_rad_s: float = 0.0
    torso_pitch_acceleration_rad_s2: float = 0.0
    torso_roll_acceleration_rad_s2: float = 0.0
    qp_infeasible: bool = False


@dataclass(frozen=True, eq=False)
class JointReference:
    """What a whole-body planner asks of the joints (actuator order): no IK between it and the actuators.

    Like an :class:`IkSolution`, it is the motion the joints should reach at
    the end of the control period; the pipeline's actuation stage turns it into
    servo targets (series-elastic: with the torque the posture needs) or
    tracking references (stiff), as it does the IK's.

    Attributes:
        positions_rad: (nu,) joint positions.
        velocities_rad_s: (nu,) their rates.
    """

    positions_rad: FloatArray
    velocities_rad_s: FloatArray


@dataclass(frozen=True, eq=False)
class Trajectories:
    """What a batch of rollouts did: one row per candidate plan, one column per rollout step.

    Sample ``[s, n]`` is the state after step n of candidate s, at ``(n + 1)·step_s``
    after the start (world frame of the feet, SI units).

    Attributes:
        step_s: the rollout step (s).
        com_m, com_velocity_m_s: (S, N, 3) whole-body CoM and its velocity.
        torso_z_axis: (S, N, 3) the torso's z axis in the world (unit vector).
        pelvis_position_m: (S, N, 3) the pelvis origin.
        sole_positions_m: (S, N, 2, 3) the sole sites, left then right.
        sole_lift_m: (S, N, 2) the height of each sole's lowest corner above the floor: 0 on the floor,
            flat or rocking on an edge; more in the air.
        joint_positions_rad, joint_velocities_rad_s: (S, N, nu) actuated joints, actuator order.
    """

    step_s: float
    com_m: FloatArray
    com_velocity_m_s: FloatArray
    torso_z_axis: FloatArray
    pelvis_position_m: FloatArray
    sole_positions_m: FloatArray
    sole_lift_m: FloatArray
    joint_positions_rad: FloatArray
    joint_velocities_rad_s: FloatArray


@dataclass(frozen=True, eq=False)
class RobotInfo:
    """What a controller knows of the robot (from the controller's model, at rest).

    Attributes:
        mass_kg: total mass m.
        com_height_m: CoM height z_c in the standing posture.
        upper_body_mass_kg: U_B of the three-mass model (pelvis, torso, arms, head).
        leg_mass_kg: L_B, the mass of one leg without its foot, lumped at the hip.
        upper_body_com_from_hip_m: r_com, CoM of U_B relative to the hip centre, (3,).
        standing_pelvis_m: pelvis position in the standing posture, (3,).
        standing_torso_pitch_rad, standing_torso_roll_rad: torso inclination standing.
        support_polygon_m: (k, 2) double-support polygon standing.
        sole_x_m, sole_y_m: one sole's extent about its sole site (m).
        ft_height_m: F/T sensor height above the sole.
        com_per_pelvis: (2,) how far the whole-body CoM moves, in x and y, per
            metre the pelvis moves with the feet and the torso orientation held
            (∂c/∂p_pelvis, dimensionless, < 1: the legs move less than the hips;
            0.75 on COMAN). The paper places the CoM at the hip; its three-mass
            model says (U_B + L_B)/m ≈ 0.71.
        ts: control period (s).
        joint_torque_limits_nm: each actuated joint's motor torque limit, actuator order (N·m).
        standing_joint_positions_rad: (nu,) the actuated joints in the standing posture, actuator order.
        joint_range_rad: (nu, 2) each actuated joint's [low, high] limits, actuator order.
    """

    mass_kg: float
    com_height_m: float
    upper_body_mass_kg: float
    leg_mass_kg: float
    upper_body_com_from_hip_m: FloatArray
    standing_pelvis_m: FloatArray
    standing_torso_pitch_rad: float
    standing_torso_roll_rad: float
    support_polygon_m: FloatArray
    sole_x_m: tuple[float, float]
    sole_y_m: tuple[float, float]
    ft_height_m: float
    com_per_pelvis: FloatArray
    ts: float
    joint_torque_limits_nm: FloatArray
    standing_joint_positions_rad: FloatArray
    joint_range_rad: FloatArray


@dataclass(frozen=True, eq=False)
class IkSolution:
    """The IK's whole answer to a :class:`BodyReference`, on the controller's model, the feet held.

    Attributes:
        qpos: (nq,) the configuration (floating base, then joints) that meets the reference.
        qvel, qacc: (nv,) the motion the reference asks for at that configuration,
            the soles still: J_leg·q̇_leg = −J_base·q̇_base, likewise for q̈ (without J̇·q̇).
        joint_positions_rad: (nu,) the actuated joints of ``qpos``, actuator order.
        position_error_m, orientation_error_rad: the largest foot residuals.
        iterations: Newton iterations used.
        reachable: both residuals within tolerance; if not, ``qpos`` is the
            best effort (the closest pose within the joint limits).
    """

    qpos: FloatArray
    qvel: FloatArray
    qacc: FloatArray
    joint_positions_rad: FloatArray
    position_error_m: float
    orientation_error_rad: float
    iterations: int
    reachable: bool


@dataclass(frozen=True, eq=False)
class StepReport:
    """What one pass of the balance pipeline saw and decided: the log's view of the controller.

    Attributes:
        state: the estimate (``state.fault`` says whether the readings were faulty).
        reference: the stabilizer's reference (``reference.qp_infeasible``: its QP's status), or a whole-body
            planner's joint reference.
        ik: the IK's solution (None for a whole-body planner's joint reference: no IK was solved).
        estimator_us, controller_us, ik_us: wall time of each stage (µs); ``controller_us`` is a planner's
            planning time; ``ik_us`` includes turning the solution into joint targets (all it holds for a
            planner).
    """

    state: RobotState
    reference: BodyReference | JointReference
    ik: IkSolution | None
    estimator_us: float
    controller_us: float
    ik_us: float


@dataclass(frozen=True, eq=False)
class JointTargets:
    """The joint commands of one control period (actuator order).

    Attributes:
        positions_rad: (k, nu): one row held for the whole period (k = 1), or
            one per physics step of the period. Series-elastic joints take
            servo targets that carry the commanded motion's torque; stiff
            joints take the references they track.
        velocities_rad_s: (k, nu) the references' rates (stiff joints), or None (zero).
        report: the pipeline's :class:`StepReport`, or None for commands from elsewhere.
    """

    positions_rad: FloatArray
    velocities_rad_s: FloatArray | None = None
    report: StepReport | None = None
