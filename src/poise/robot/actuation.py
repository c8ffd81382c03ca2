"""Actuation: what drives the joints, the robot's own servos or stiff position servos.

``series-elastic`` (the default) is the robot's model as it is: on COMAN the
leg pitch joints are 300 N·m/rad springs, and the servo command carries the
commanded motion's inverse-dynamics torque (:mod:`poise.robot.servo`).

``stiff`` is the seed paper's simulation assumption: position-controlled joints
that track the IK's joint targets, driven by those targets alone (the paper's
Fig. 1: no torque feed-forward). Every actuator becomes a position servo of
stiffness :data:`STIFF_KP` and critical damping for the joint's own inertia at
the standing posture, k_v = 2·√(k_p·M_ii) (M the joint-space mass matrix), its
torque limit kept: the motors are the robot's.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from poise.robot.model import RobotModel

#: Stiffness of a stiff joint (N·m/rad). 20,000 keeps the tracking error under
#: 0.1° while a joint carries 35 N·m (the ankles under the paper's push), and its
#: stiffest mode (the lightest joint, M_ii ≈ 0.02 kg·m²: ω = 1000 rad/s) inside a
#: 1 ms physics step.
STIFF_KP = 20_000.0

ACTUATIONS = ("series-elastic", "stiff")


def make_stiff(robot: RobotModel) -> None:
    """Turn every actuator of ``robot.model`` into a stiff, critically damped position servo (in place)."""
    model = robot.model
    data = robot.standing_data()
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    for a in range(model.nu):
        dof = int(model.jnt_dofadr[model.actuator_trnid[a, 0]])
        kv = 2.0 * math.sqrt(STIFF_KP * float(mass[dof, dof]))
        model.actuator_gainprm[a, 0] = STIFF_KP
        model.actuator_biasprm[a, 1] = -STIFF_KP
        model.actuator_biasprm[a, 2] = -kv
