"""Tests of poise.robot.rollouts: the estimate as the rollouts' start, the stance directions, thread-free results."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import poise
from poise.control.joint_spline import JointSpline
from poise.robot.rollouts import ModelRollouts


@pytest.fixture(scope="module")
def standing() -> tuple[poise.BalancePipeline, poise.RobotState]:
    """A pipeline on COMAN and its estimate of the robot standing, after 0.1 s."""
    sim = poise.Simulator(poise.Scenario(duration_s=0.1))
    pipeline = poise.BalancePipeline(sim.robot, "open-loop")
    readings, targets = sim.reset(), None
    while not sim.done:
        targets = pipeline.step(readings)
        readings = sim.step(targets)
    return pipeline, targets.report.state


def test_the_rollouts_start_from_the_estimate_on_the_floor(standing) -> None:  # type: ignore[no-untyped-def]
    """qpos is the estimated pelvis pose and the encoders; the lowest sole corner on the plane z = 0."""
    pipeline, state = standing
    rollouts = ModelRollouts(pipeline.model, 0.005, threads=0)
    _, qpos = rollouts.start_state(state)
    model = pipeline.model
    np.testing.assert_allclose(qpos[model.root_qpos : model.root_qpos + 2], state.pelvis_position_m[:2])
    assert abs(qpos[model.root_qpos + 2] - state.pelvis_position_m[2]) < 1e-4  # feet flat: a tiny correction
    np.testing.assert_array_equal(qpos[model.joint_qpos], state.joint_positions_rad)
    data = mujoco.MjData(rollouts.model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(rollouts.model, data)
    assert abs(rollouts._lowest_sole_corner_m(data)) < 1e-12


def test_holding_the_standing_posture_stays_standing_and_threads_change_nothing(standing) -> None:  # type: ignore[no-untyped-def]
    """0.4 s of the standing posture from standing: the CoM within 1 mm, the soles on the floor, the torso
    upright; random plans give the same bits on two threads as on the calling thread."""
    pipeline, state = standing
    spline = JointSpline(0.4, 4, 0.005)
    knots = np.tile(pipeline.info.standing_joint_positions_rad, (3, 4, 1))
    knots[1:, 1:] += 0.05 * np.random.default_rng(1).standard_normal(knots[1:, 1:].shape)
    positions, rates = spline.evaluate(knots)
    one = ModelRollouts(pipeline.model, 0.005, threads=0).rollout(state, positions, rates)
    two = ModelRollouts(pipeline.model, 0.005, threads=2).rollout(state, positions, rates)
    assert one.com_m.shape == (3, 80, 3) and one.sole_positions_m.shape == (3, 80, 2, 3)
    assert np.abs(one.com_m[0, :, :2] - state.com_m[:2]).max() < 1e-3
    assert np.abs(one.sole_lift_m[0]).max() < 1e-3
    assert np.abs(one.torso_z_axis[0, :, 2] - 1.0).max() < 1e-4
    for name in ("com_m", "com_velocity_m_s", "torso_z_axis", "pelvis_position_m", "sole_positions_m", "sole_lift_m",
                 "joint_positions_rad", "joint_velocities_rad_s"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name), err_msg=name)


def test_the_stance_directions_keep_both_soles_still(standing) -> None:  # type: ignore[no-untyped-def]
    """Every joint direction of the basis comes with a base motion that holds both soles: J_c·δv = 0."""
    pipeline, state = standing
    rollouts = ModelRollouts(pipeline.model, 0.005, threads=0)
    basis = rollouts.stance_basis(state)
    model, robot = rollouts.model, pipeline.model
    assert basis.shape == (model.nu, model.nv - 12)  # 31 velocities less 2 × 6 sole constraints
    data = mujoco.MjData(model)
    data.qpos[:] = rollouts.start_state(state)[1]
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    jacobian = np.zeros((12, model.nv))
    for k, foot in enumerate(robot.feet):
        mujoco.mj_jacSite(model, data, jacobian[6 * k : 6 * k + 3], jacobian[6 * k + 3 : 6 * k + 6], foot.sole_site)
    base = slice(robot.root_dof, robot.root_dof + 6)
    joints = jacobian[:, robot.joint_dof] @ basis
    motion, *_ = np.linalg.lstsq(jacobian[:, base], -joints, rcond=None)  # the base motion each direction needs
    assert np.abs(jacobian[:, base] @ motion + joints).max() < 1e-9
    leg = [robot.joint_dof.tolist().index(d) for d in robot.feet[0].leg_dof]
    assert np.abs(basis[leg]).max() > 0.1  # the legs do move along it


def test_stiff_joints_are_not_modelled() -> None:
    sim = poise.Simulator(poise.Scenario(duration_s=0.1))
    model = poise.BalancePipeline(sim.robot, "open-loop").model
    with pytest.raises(poise.ConfigError, match="actuation 'stiff' is not modelled"):
        ModelRollouts(model, 0.005, actuation="stiff")
