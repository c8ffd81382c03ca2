"""Rollouts of joint plans on the controller's own model of the robot, from the estimated state.

:class:`ModelRollouts` is the :class:`~poise.control.whole_body.RolloutModel`
a :class:`~poise.pipeline.BalancePipeline` binds to a whole-body planner.
It rolls candidate joint plans out open loop with MuJoCo's multi-threaded
``mujoco.rollout`` on a model compiled from the robot's spec (the pipeline's
nominal model: in a robustness study the simulated robot differs from it
and nothing here is told), never on the simulator's model or data.

The start state: what the estimator made of the readings, nothing else.

- qpos: the pelvis position of the estimate (leg kinematics from the feet's
  anchors), its orientation (the IMU), the joint encoders.
- qvel: the pelvis's linear velocity from the feet's no-slip condition, its
  angular velocity (the gyro), the encoder rates.
- The floor is the model's plane z = 0, and the estimate's world frame is
  the model's: the estimator anchors the soles where they stood at its reset
  (or, for a foot that landed since, where it landed), on the plane z = 0 of
  its frame, so the *assumption* is that the feet stood flat on the floor then
  and the loaded ones have not slipped since (the estimator's own). One correction: the estimator holds a loaded sole's site
  at its anchor even when the foot rocks on its toe or heel (its tilt is in
  the estimate, the lift is not), which would sink that edge into the floor
  (1 cm at 5° on COMAN's 13 cm toe); the robot is raised until its lowest
  sole corner touches the floor, the edge a rocking foot pivots on.
- Contact forces, the feet's penetration and the solver's warm start are not
  measured: each rollout starts with MuJoCo's, from rest (zero warm start).

The joints are driven as the pipeline drives the robot's: each step's joint
reference (q*, q̇*) becomes the servo target q* + (τ + k_v q̇*)/k_p of
:meth:`poise.robot.servo.ServoCommand.command`, τ the torque that holds the
estimated posture on both feet (:meth:`~poise.robot.servo.ServoCommand.joint_torques`
at the start state, held over the horizon; the pipeline recomputes it at each
period's reference, a difference of the gravity torques' change over the
plan's posture change, over k_p). One rollout step is one control period,
so the command a rollout applies in step n is the one the pipeline sends in
period n (one MuJoCo step of the period instead of the simulator's several).

Deterministic: every rollout starts from the same full physics state with
a zero warm start, whichever thread runs it, so the results do not depend on
the number of threads (tested bit for bit).
"""

from __future__ import annotations

import mujoco
import mujoco.rollout
import numpy as np
from numpy.typing import NDArray

from poise.errors import ConfigError
from poise.robot.model import FootIndex, RobotModel, as_index
from poise.robot.servo import ServoCommand
from poise.types import Actuation, RobotState, Trajectories

FloatArray = NDArray[np.float64]

_SENSOR = mujoco.mjtSensor
_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


class ModelRollouts:
    """Open-loop rollouts of joint references on a model compiled from the controller's robot spec.

    Args:
        robot: the controller's model of the robot (the pipeline's); its spec is compiled again with the
            rollout step and the sensors the planner reads, and the robot's own sensors left out (sensors
            change no physics).
        step_s: the rollout step (s): the control period.
        actuation: how the pipeline drives the joints; only ``series-elastic`` (the robot's own servos) is
            modelled.
        threads: threads of MuJoCo's rollout pool (0: the calling thread); the results do not depend on it.

    Raises:
        ConfigError: ``actuation`` is not modelled, or ``step_s`` or ``threads`` is out of range.
    """

    #: The sensors the rollouts record, in this order: what the planner's cost reads (the soles' positions and
    #: their x and y axes, left then right).
    SENSORS = ("com", "com_velocity", "torso_z", "sole_0", "sole_1", "sole_0_x", "sole_1_x", "sole_0_y", "sole_1_y")

    def __init__(self, robot: RobotModel, step_s: float, actuation: Actuation = "series-elastic",
                 threads: int = 2) -> None:
        if actuation != "series-elastic":
            raise ConfigError(f"ModelRollouts: actuation {actuation!r} is not modelled: the rollouts drive the robot's"
                              " own servos (series-elastic); MuJoCo's rollout cannot move stiff joints' constraint"
                              " targets step by step")
        if not 0.0 < step_s <= 0.05:
            raise ConfigError(f"ModelRollouts: step_s must be in (0, 0.05] s (got {step_s!r})")
        if not isinstance(threads, int) or threads < 0:
            raise ConfigError(f"ModelRollouts: threads must be a whole number ≥ 0 (got {threads!r})")
        self.robot = robot
        self.step_s = float(step_s)
        self.model = self._compile(robot, self.step_s)
        self.servo = ServoCommand(robot)  # the same robot: the same k_p, k_v and dynamics as self.model
        self.threads = threads
        self._pool = mujoco.rollout.Rollout(nthread=threads)
        self._workers = [mujoco.MjData(self.model) for _ in range(max(threads, 1))]
        self._data = mujoco.MjData(self.model)
        self._start = np.zeros(mujoco.mj_stateSize(self.model, _FULL))
        self._joint_dof = as_index(robot.joint_dof)
        adr, dim = self.model.sensor_adr, self.model.sensor_dim
        self._sensors = {name: slice(int(adr[k]), int(adr[k] + dim[k])) for k, name in enumerate(self.SENSORS)}

    @classmethod
    def _compile(cls, robot: RobotModel, step_s: float) -> mujoco.MjModel:
        """The rollout model: the robot's spec at the rollout step, with the planner's sensors only."""
        model_spec = robot.spec.model_spec()
        model_spec.option.timestep = step_s
        for sensor in list(model_spec.sensors):
            model_spec.delete(sensor)
        body, frame, site = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_XBODY, mujoco.mjtObj.mjOBJ_SITE
        pelvis = robot.spec.pelvis_body  # the pelvis subtree: the whole robot
        kinds = {"com": (_SENSOR.mjSENS_SUBTREECOM, body, pelvis),
                 "com_velocity": (_SENSOR.mjSENS_SUBTREELINVEL, body, pelvis),
                 "torso_z": (_SENSOR.mjSENS_FRAMEZAXIS, frame, robot.spec.torso_body)}  # the body frame, as estimated
        for k, foot in enumerate(robot.feet):
            kinds[f"sole_{k}"] = (_SENSOR.mjSENS_FRAMEPOS, site, foot.spec.sole_site)
            kinds[f"sole_{k}_x"] = (_SENSOR.mjSENS_FRAMEXAXIS, site, foot.spec.sole_site)
            kinds[f"sole_{k}_y"] = (_SENSOR.mjSENS_FRAMEYAXIS, site, foot.spec.sole_site)
        for name in cls.SENSORS:
            kind, objtype, objname = kinds[name]
            model_spec.add_sensor(name=f"rollout:{name}", type=kind, objtype=objtype, objname=objname)
        return model_spec.compile()

    def start_state(self, state: RobotState) -> tuple[FloatArray, FloatArray]:
        """(MuJoCo's full physics state, (nq,) qpos) the rollouts start from: the estimate as the model's state."""
        robot, data = self.robot, self._data
        mujoco.mj_resetData(self.model, data)
        q0, d0 = robot.root_qpos, robot.root_dof
        robot.place(data.qpos, state.pelvis_position_m, state.pelvis_quat, state.joint_positions_rad)
        mujoco.mj_kinematics(self.model, data)
        data.qpos[q0 + 2] -= self._lowest_sole_corner_m(data)
        data.qvel[d0 : d0 + 3] = state.pelvis_velocity_m_s
        data.qvel[d0 + 3 : d0 + 6] = state.pelvis_angular_velocity_rad_s
        data.qvel[self._joint_dof] = state.joint_velocities_rad_s
        mujoco.mj_getState(self.model, data, self._start, _FULL)
        return self._start.copy(), data.qpos.copy()

    def _lowest_sole_corner_m(self, data: mujoco.MjData) -> float:
        """The height of the lowest corner of either sole (m), the kinematics of ``data`` computed."""
        return min(float(self._lowest_corner(data.site_xpos[foot.sole_site][2], data.site_xmat[foot.sole_site][6],
                                             data.site_xmat[foot.sole_site][7], foot))
                   for foot in self.robot.feet)

    @staticmethod
    def _lowest_corner(site_z: FloatArray | float, x_axis_z: FloatArray | float, y_axis_z: FloatArray | float,
                       foot: FootIndex) -> FloatArray:
        """The height of a sole's lowest corner (m): the site's height plus the lowest corner's rise,
        c_x·x̂_z + c_y·ŷ_z over the corners (c_x, c_y) in the site frame (x̂, ŷ the site's axes); any shape."""
        corners = foot.sole_corners
        rises = np.stack([cx * np.asarray(x_axis_z) + cy * np.asarray(y_axis_z) for cx, cy in corners[:, :2]])
        return np.asarray(site_z) + rises.min(axis=0)

    def stance_basis(self, state: RobotState) -> FloatArray:
        """(nu, m) joint directions that keep both soles still at the estimated configuration.

        The joint rows N_q of an orthonormal basis N of the null space of the
        soles' stacked 6-D Jacobians J_c (12 × nv), taken over the whole
        generalised velocity (floating base and joints), by SVD: any joint
        change δq = N_q ε comes with the base motion of N ε, under which
        J_c·δv = 0 to first order (:meth:`poise.control.whole_body.RolloutModel.stance_basis`).
        """
        self.start_state(state)  # the working data at the start configuration
        data, model = self._data, self.model
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        jacobian = np.zeros((6 * len(self.robot.feet), model.nv))
        for k, foot in enumerate(self.robot.feet):
            mujoco.mj_jacSite(model, data, jacobian[6 * k : 6 * k + 3], jacobian[6 * k + 3 : 6 * k + 6], foot.sole_site)
        _, singular, rows = np.linalg.svd(jacobian)
        rank = int(np.count_nonzero(singular > 1e-9 * singular[0]))
        return rows[rank:].T[self.robot.joint_dof]

    def rollout(self, state: RobotState, positions_rad: FloatArray, velocities_rad_s: FloatArray) -> Trajectories:
        """Roll every candidate out from ``state`` (:meth:`poise.control.whole_body.RolloutModel.rollout`).

        One step more than the references are long is taken (the last command
        held): MuJoCo records each step's sensors at its start, so the extra
        step's are those of the state after the last one.
        """
        candidates, steps, joints = positions_rad.shape
        start, qpos = self.start_state(state)
        controls = np.empty((candidates, steps + 1, joints))
        controls[:, :steps] = self.servo.command(positions_rad, velocities_rad_s, self.servo.joint_torques(qpos))
        controls[:, steps] = controls[:, steps - 1]
        states, sensors = self._pool.rollout(self.model, self._workers, start, controls)
        states, sensors = states[:, :steps], sensors[:, 1:]  # both: after steps 0 … N − 1
        q, v = 1, 1 + self.model.nq  # the full physics state: time, qpos, qvel, …
        robot = self.robot
        qposes, qvels = states[:, :, q : q + self.model.nq], states[:, :, v : v + self.model.nv]
        at = self._sensors
        feet = list(enumerate(robot.feet))
        soles = np.stack([sensors[:, :, at[f"sole_{k}"]] for k, _ in feet], axis=2)
        lift = np.stack([self._lowest_corner(soles[:, :, k, 2], sensors[:, :, at[f"sole_{k}_x"]][..., 2],
                                             sensors[:, :, at[f"sole_{k}_y"]][..., 2], foot) for k, foot in feet],
                        axis=2)
        return Trajectories(
            step_s=self.step_s,
            com_m=sensors[:, :, at["com"]],
            com_velocity_m_s=sensors[:, :, at["com_velocity"]],
            torso_z_axis=sensors[:, :, at["torso_z"]],
            pelvis_position_m=qposes[:, :, robot.root_qpos : robot.root_qpos + 3],
            sole_positions_m=soles,
            sole_lift_m=lift,
            joint_positions_rad=qposes[:, :, robot.joint_qpos],
            joint_velocities_rad_s=qvels[:, :, robot.joint_dof],
        )

    def close(self) -> None:
        """Stop the rollout threads (they also stop when this object is collected)."""
        self._pool.close()
