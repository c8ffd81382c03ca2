"""Model mismatch: the simulated robot made different from the controller's model.

Applied to the simulator's compiled model only; the estimator, the IK, the
servo commands and the stabilizers keep the nominal model and are not told.
"""

from __future__ import annotations

import mujoco
import numpy as np

from poise.config import MismatchConfig
from poise.robot.model import RobotModel


def apply_mismatch(robot: RobotModel, mismatch: MismatchConfig) -> None:
    """Scale the simulated model in place (see :class:`poise.config.MismatchConfig`); no factor off 1: nothing."""
    scales = (mismatch.mass_scale, mismatch.com_height_scale, mismatch.friction_scale, mismatch.stiffness_scale)
    if all(scale == 1.0 for scale in scales):
        return
    model = robot.model
    bodies = robot.robot_bodies()
    if mismatch.mass_scale != 1.0:
        model.body_mass[bodies] *= mismatch.mass_scale
        model.body_inertia[bodies] *= mismatch.mass_scale
    if mismatch.com_height_scale != 1.0:
        # Raise each body's CoM along its own z axis by (s − 1)·(its height above the soles),
        # the body frames being nearly upright in the standing posture.
        data = robot.standing_data()
        sole = np.mean([data.site_xpos[f.sole_site][2] for f in robot.feet])
        for b in bodies:
            height = data.xipos[b][2] - sole
            world_shift = np.array([0.0, 0.0, (mismatch.com_height_scale - 1.0) * height])
            model.body_ipos[b] += data.xmat[b].reshape(3, 3).T @ world_shift
    if mismatch.friction_scale != 1.0:
        model.geom_friction[:, 0] *= mismatch.friction_scale
    if mismatch.stiffness_scale != 1.0:
        s = mismatch.stiffness_scale
        model.actuator_gainprm[:, 0] *= s
        model.actuator_biasprm[:, 1] *= s
        model.actuator_biasprm[:, 2] *= s
    mujoco.mj_setConst(model, mujoco.MjData(model))  # derived quantities (subtree masses, …)
