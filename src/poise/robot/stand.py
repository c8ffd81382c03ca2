"""The standing keyframe of a URDF humanoid, solved numerically.

A URDF has no keyframe: :func:`solve_stand` finds the leg angles that put
both soles flat on the floor with the CoM at the height a spec file asks for
(:class:`StandBuild`), the rest of the body at a given posture.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.errors import SpecError
from poise.robot.ik import rotation_error
from poise.robot.spec import RobotSpec

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StandBuild:
    """The ``stand`` keyframe to solve.

    Attributes:
        com_height_m: whole-body CoM height above the soles (the knees bend to reach it).
        posture: angles of the joints that are not leg joints (rad; others 0).
        guess: a starting point for the leg joints, which picks the knee's bending
            direction (rad; others 0).
        com_x_m: the CoM's x in the sole-site frame (None: the sole rectangle's centre).
    """

    com_height_m: float
    posture: Mapping[str, float] = field(default_factory=dict)
    guess: Mapping[str, float] = field(default_factory=dict)
    com_x_m: float | None = None


#: The soles start this far into the floor: both feet in contact from the first step
#: (exactly on z = 0, rounding leaves one foot 1e-16 m above it, out of contact, and the
#: first F/T sample then reads one foot carrying everything).
_SINK_M = 1e-6


def solve_stand(model: mujoco.MjModel, robot: RobotSpec, stand: StandBuild) -> tuple[FloatArray, FloatArray]:
    """(qpos, ctrl) of the standing keyframe.

    The pelvis is upright, the waist and arms at ``stand.posture``. The
    twelve leg joints solve twelve equations by Newton's method (a
    finite-difference Jacobian of MuJoCo's kinematics): each sole flat and facing
    +x (3 + 3), each sole site at its zero-posture lateral position (the URDF's
    stance width, 1 + 1), each sole's x under the CoM less ``com_x_m`` (1 + 1),
    the soles level (1) and the CoM ``com_height_m`` above them (1). The base is
    then shifted so that the soles' midpoint is the origin on z = 0 (1 µm below it).
    ``ctrl`` is the joint angles, in actuator order.
    """
    data = mujoco.MjData(model)
    pelvis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.pelvis_body)
    root = int(model.jnt_qposadr[model.body_jntadr[pelvis]])
    qpos = model.qpos0.copy()
    qpos[root : root + 7] = [0, 0, 0, 1, 0, 0, 0]
    for name, angle in stand.posture.items():
        qpos[_qadr(model, name, f"robot '{robot.name}': build.stand.posture")] = angle
    leg_names = [j for foot in robot.feet for j in foot.leg_joints]
    legs = np.array([_qadr(model, j, f"robot '{robot.name}': leg_joints") for j in leg_names])
    at_limits = _at_limits(model, qpos, set(leg_names))
    if at_limits:
        raise SpecError(f"robot '{robot.name}': build.stand.posture: {', '.join(at_limits)} at or past the joint's"
                        " limit (0 unless given); give each an angle inside its range, so that the servo holding it"
                        " is not pushed against the limit")
    ranges = np.array([model.jnt_range[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] for j in leg_names])
    sites = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f.sole_site) for f in robot.feet]

    def kinematics(q: FloatArray) -> None:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)

    kinematics(qpos)
    widths = [float(data.site_xpos[s][1]) for s in sites]
    offsets = [stand.com_x_m if stand.com_x_m is not None else 0.5 * sum(f.sole_x_m) for f in robot.feet]
    for name, angle in stand.guess.items():
        qpos[_qadr(model, name, f"robot '{robot.name}': build.stand.guess")] = angle

    def residual(q: FloatArray) -> FloatArray:
        kinematics(q)
        com = data.subtree_com[pelvis]
        r = []
        for site, width, offset in zip(sites, widths, offsets):
            rotation = data.site_xmat[site].reshape(3, 3)
            r.extend(rotation_error(np.eye(3), rotation))
            r.append(data.site_xpos[site][1] - width)
            r.append(data.site_xpos[site][0] + offset - com[0])
        z = [data.site_xpos[s][2] for s in sites]
        r.append(z[0] - z[1])
        r.append(com[2] - 0.5 * (z[0] + z[1]) - stand.com_height_m)
        return np.array(r)

    for _ in range(50):
        r = residual(qpos)
        if np.abs(r).max() < 1e-10:
            break
        jac = np.zeros((12, 12))
        for k, adr in enumerate(legs):
            q = qpos.copy()
            q[adr] += 1e-7
            jac[:, k] = (residual(q) - r) / 1e-7
        step = np.linalg.lstsq(jac, -r, rcond=None)[0]
        step *= min(1.0, 0.2 / max(np.abs(step).max(), 1e-300))
        qpos[legs] = np.clip(qpos[legs] + step, ranges[:, 0], ranges[:, 1])
    r = residual(qpos)
    if np.abs(r).max() > 1e-8:
        raise SpecError(f"robot '{robot.name}': no standing posture with the CoM {stand.com_height_m} m high "
                        f"(residual {np.abs(r).max():.2g}); change build.stand.com_height_m or build.stand.guess")
    soles = np.array([data.site_xpos[s] for s in sites])
    qpos[root : root + 3] -= soles.mean(axis=0)
    qpos[root + 2] -= _SINK_M
    ctrl = np.array([qpos[model.jnt_qposadr[model.actuator_trnid[a, 0]]] for a in range(model.nu)])
    return qpos, ctrl


def _at_limits(model: mujoco.MjModel, qpos: FloatArray, legs: set[str]) -> list[str]:
    """The actuated joints other than ``legs`` whose angle in ``qpos`` is not strictly inside their range."""
    names = []
    for a in range(model.nu):
        joint = int(model.actuator_trnid[a, 0])
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
        low, high = model.jnt_range[joint]
        angle = qpos[model.jnt_qposadr[joint]]
        if name not in legs and model.jnt_limited[joint] and not low < angle < high:
            names.append(f"{name} = {angle:g} rad (range [{low:g}, {high:g}])")
    return names


def _qadr(model: mujoco.MjModel, joint: str, what: str) -> int:
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    if j < 0:
        raise SpecError(f"{what}: joint '{joint}' not in the model")
    return int(model.jnt_qposadr[j])
