"""What poise adds to a bare model (a URDF's, or an MJCF without them) to make it a poise robot.

A spec file's ``build`` section is an :class:`Outfit`; :func:`outfit` applies
it to the MjSpec under the names the RobotSpec gives:

- collision: each collision mesh becomes the box of the same inertia
  (MuJoCo's fit of a primitive to a mesh), cheap against the floor, or is kept
  or dropped; the collision geoms of the bodies the last two leg joints move
  (the ankle's) are replaced by one box sole per foot; the visual meshes stay,
  colliding with nothing; robot geoms contype 2 / conaffinity 1 against a
  floor of contype 1 / conaffinity 2 (every robot geom can touch the floor, no
  two robot geoms collide);
- a free joint on the pelvis, a position servo per hinge (:class:`Drive`: τ =
  kp (target − q) − kv q̇, clipped to ±effort) with the rotor armature of its
  motor, a pelvis IMU, per foot a sole body with its box, an F/T site and a
  sole site, push sites, ``side``/``front`` cameras, and the ``stand``
  keyframe, solved numerically (:func:`poise.robot.stand.solve_stand`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from poise.errors import SpecError
from poise.robot.spec import FootSpec, RobotSpec
from poise.robot.stand import StandBuild, solve_stand


@dataclass(frozen=True)
class Drive:
    """A joint's position servo: τ = kp (target − q) − kv q̇, clipped to ±effort.

    Attributes:
        kp: stiffness (N·m/rad); kv: damping (N·m·s/rad).
        armature: reflected rotor inertia added to the joint (kg·m²).
        effort: torque limit (N·m); None takes the URDF's ``effort``.
        damping, frictionloss: passive joint viscous (N·m·s/rad) and dry (N·m) friction.
    """

    kp: float
    kv: float
    armature: float = 0.0
    effort: float | None = None
    damping: float = 0.0
    frictionloss: float = 0.0


@dataclass(frozen=True)
class SoleBuild:
    """Where a foot's sole goes: its plane in the ankle body's frame.

    The sole body is attached without a joint to ``ankle_body`` at
    (site_x_m, site_y_m, plane_z_m), axes along the ankle body's; it holds the
    sole site (its origin), the F/T site ``ft_height_m`` above it (the
    FootSpec's) and a box spanning the FootSpec's sole rectangle, from the
    plane up by ``thickness_m``.

    Attributes:
        ankle_body: the body the last leg joint moves.
        plane_z_m: the sole plane's height in that body's frame (below the ankle: negative).
        site_x_m, site_y_m: the sole site in that frame (default: right below the ankle).
        thickness_m: the sole box's thickness.
    """

    ankle_body: str
    plane_z_m: float
    site_x_m: float = 0.0
    site_y_m: float = 0.0
    thickness_m: float = 0.02


@dataclass(frozen=True)
class Outfit:
    """What :func:`outfit` adds to a model to make it a poise robot.

    Attributes:
        drives: ``(regex, Drive)`` pairs; a joint takes the first whose regex
            matches its whole name, and every hinge must match one.
        soles: left then right.
        imu_pos_m: the IMU site's position in the pelvis body (axes = the pelvis's).
        push_sites: site name → position (m) in the body of the RobotSpec push
            point that names the site.
        stand: the keyframe.
        collision_meshes: "box" replaces every collision mesh by the box of the
            same inertia (MuJoCo's fit of a primitive to a mesh), "keep" leaves
            it, "drop" deletes it. The visual meshes are kept either way.
        timestep_s: the physics step.
    """

    drives: tuple[tuple[str, Drive], ...]
    soles: tuple[SoleBuild, SoleBuild]
    imu_pos_m: tuple[float, float, float]
    stand: StandBuild
    push_sites: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)
    collision_meshes: Literal["box", "keep", "drop"] = "box"
    timestep_s: float = 0.001

    def drive(self, joint: str) -> Drive | None:
        """The drive of ``joint`` (first matching pattern), or None."""
        return next((d for pattern, d in self.drives if re.fullmatch(pattern, joint)), None)


#: Robot geoms against the floor, COMAN's contact parameters (assets/coman.xml).
_FRICTION = [1.0, 0.005, 0.0001]
_SOLREF = [0.005, 1.0]
_SOLIMP = [0.95, 0.99, 0.001, 0.5, 2.0]


def _contact(geom: mujoco.MjsGeom) -> None:
    geom.contype, geom.conaffinity, geom.condim = 2, 1, 3
    geom.friction, geom.solref, geom.solimp = _FRICTION, _SOLREF, _SOLIMP


def _joint_body(spec: mujoco.MjSpec, joint: str, what: str) -> mujoco.MjsBody:
    element = spec.joint(joint)
    if element is None:
        raise SpecError(f"{what}: joint '{joint}' not in the model")
    return element.parent


def _subtree(body: mujoco.MjsBody) -> list[mujoco.MjsBody]:
    return [body, *body.find_all(mujoco.mjtObj.mjOBJ_BODY)]


def outfit(spec: mujoco.MjSpec, robot: RobotSpec, build: Outfit) -> mujoco.MjSpec:
    """Add to ``spec`` (edited in place and returned) what ``robot`` names and ``build`` places.

    Floor, free joint on ``robot.pelvis_body``, collision primitives, soles
    with their sites and F/T sensors, the IMU and its sensors, push sites,
    position servos with armature, cameras, and the solved ``stand`` keyframe.
    """
    spec.compiler.fitaabb = False  # a primitive replacing a mesh has the mesh's inertia (MuJoCo's default fit)
    spec.option.timestep = build.timestep_s
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    pelvis = spec.body(robot.pelvis_body)
    if pelvis is None:
        raise SpecError(f"robot '{robot.name}': pelvis_body '{robot.pelvis_body}' not in the model")
    if not pelvis.joints:
        pelvis.add_freejoint(name="root")

    # Collision: the soles replace the feet's collision geoms; meshes become primitives.
    ankle_bodies = {b.name for foot in robot.feet for j in foot.leg_joints[4:]
                    for b in _subtree(_joint_body(spec, j, f"robot '{robot.name}': feet.{foot.name}.leg_joints"))}
    for geom in list(spec.geoms):
        if (geom.contype == 0 and geom.conaffinity == 0) or geom.parent.name == spec.worldbody.name:
            continue  # visual, or not the robot's
        if geom.parent.name in ankle_bodies:
            spec.delete(geom)
            continue
        if geom.type == mujoco.mjtGeom.mjGEOM_MESH:
            if build.collision_meshes == "drop":
                spec.delete(geom)
                continue
            if build.collision_meshes == "box":
                geom.type = mujoco.mjtGeom.mjGEOM_BOX  # the compiler fits it to the mesh
        _contact(geom)
        geom.group = 3

    for foot, sole in zip(robot.feet, build.soles):
        _add_sole(spec, robot, foot, sole)
    floor = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                                    rgba=[0.62, 0.64, 0.66, 1])
    floor.contype, floor.conaffinity, floor.condim = 1, 2, 3
    floor.friction, floor.solref, floor.solimp = _FRICTION, _SOLREF, _SOLIMP

    pelvis.add_site(name=robot.imu_site, pos=list(build.imu_pos_m), size=[0.01, 0, 0], group=4)
    obj = mujoco.mjtObj.mjOBJ_SITE
    spec.add_sensor(name=robot.imu_quat_sensor, type=mujoco.mjtSensor.mjSENS_FRAMEQUAT, objtype=obj,
                    objname=robot.imu_site)
    spec.add_sensor(name=robot.imu_gyro_sensor, type=mujoco.mjtSensor.mjSENS_GYRO, objtype=obj, objname=robot.imu_site)
    spec.add_sensor(name=robot.imu_acc_sensor, type=mujoco.mjtSensor.mjSENS_ACCELEROMETER, objtype=obj,
                    objname=robot.imu_site)
    for foot in robot.feet:
        spec.add_sensor(name=foot.force_sensor, type=mujoco.mjtSensor.mjSENS_FORCE, objtype=obj, objname=foot.ft_site)
        spec.add_sensor(name=foot.torque_sensor, type=mujoco.mjtSensor.mjSENS_TORQUE, objtype=obj,
                        objname=foot.ft_site)

    bodies = {p.site: p.body for p in robot.push_points.values() if p.site is not None}
    for site, pos in build.push_sites.items():
        if site not in bodies:
            raise SpecError(f"robot '{robot.name}': build.push_sites: '{site}' is no push point's site")
        body = spec.body(bodies[site])
        if body is None:
            raise SpecError(f"robot '{robot.name}': build.push_sites: push point body '{bodies[site]}' "
                            "not in the model")
        body.add_site(name=site, pos=list(pos), size=[0.01, 0, 0], group=4)

    _add_drives(spec, robot, build)
    # Cameras that follow the CoM (poise.experiments.video films "side"); COMAN's look.
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 720
    spec.visual.headlight.ambient, spec.visual.headlight.diffuse = [0.35] * 3, [0.55] * 3
    pelvis.add_camera(name="side", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM, pos=[0, 2.4, 0],
                      quat=_quat_xyaxes([-1, 0, 0], [0, 0, 1]), fovy=45)
    pelvis.add_camera(name="front", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM, pos=[2.4, 0, 0],
                      quat=_quat_xyaxes([0, 1, 0], [0, 0, 1]), fovy=45)

    qpos, ctrl = solve_stand(spec.compile(), robot, build.stand)
    spec.add_key(name=robot.keyframe, qpos=qpos.tolist(), ctrl=ctrl.tolist())
    return spec


def _quat_xyaxes(x: list[float], y: list[float]) -> list[float]:
    rotation = np.column_stack([x, y, np.cross(x, y)]).astype(float)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rotation.ravel())
    return quat.tolist()


def _add_sole(spec: mujoco.MjSpec, robot: RobotSpec, foot: FootSpec, sole: SoleBuild) -> None:
    """A jointless sole body below the ankle: box, sole site at its origin, F/T site above."""
    ankle = spec.body(sole.ankle_body)
    if ankle is None:
        raise SpecError(f"robot '{robot.name}': build.soles.{foot.name}.ankle_body '{sole.ankle_body}' "
                        "not in the model")
    body = ankle.add_body(name=foot.sole_body, pos=[sole.site_x_m, sole.site_y_m, sole.plane_z_m])
    (x0, x1), (y0, y1) = foot.sole_x_m, foot.sole_y_m
    geom = body.add_geom(name=foot.sole_geom, type=mujoco.mjtGeom.mjGEOM_BOX,
                         pos=[(x0 + x1) / 2, (y0 + y1) / 2, sole.thickness_m / 2],
                         size=[(x1 - x0) / 2, (y1 - y0) / 2, sole.thickness_m / 2],
                         rgba=[0.9, 0.55, 0.15, 0.5], density=0.0)  # massless: the URDF's foot carries the mass
    _contact(geom)
    geom.group = 3
    body.add_site(name=foot.sole_site, pos=[0, 0, 0], size=[0.01, 0, 0], group=4)
    body.add_site(name=foot.ft_site, pos=[0, 0, foot.ft_height_m], size=[0.012, 0, 0], group=4)


def _add_drives(spec: mujoco.MjSpec, robot: RobotSpec, build: Outfit) -> None:
    """A position servo per hinge, named like its joint, with the joint's armature and friction."""
    unmatched = []
    for joint in spec.joints:
        if joint.type != mujoco.mjtJoint.mjJNT_HINGE:
            continue
        drive = build.drive(joint.name)
        if drive is None:
            unmatched.append(joint.name)
            continue
        joint.armature, joint.frictionloss = drive.armature, drive.frictionloss
        joint.damping = [drive.damping, 0.0, 0.0]  # MuJoCo 4: [linear, and two nonlinear terms]
        effort = drive.effort
        if effort is None:  # the URDF's effort, which MuJoCo's importer puts in actfrcrange
            effort = float(max(abs(joint.actfrcrange[0]), abs(joint.actfrcrange[1])))
            if effort <= 0:
                raise SpecError(f"robot '{robot.name}': joint '{joint.name}' has no effort limit in the model; "
                                "give its drive (build.drives) an effort")
        actuator = spec.add_actuator(name=joint.name, target=joint.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        actuator.set_to_position(kp=drive.kp, kv=drive.kv)
        if joint.range[0] < joint.range[1]:  # targets within the joint's limits
            actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            actuator.ctrlrange = list(joint.range)
        actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.forcerange = [-effort, effort]
    if unmatched:
        raise SpecError(f"robot '{robot.name}': build.drives: no drive matches joint(s) {', '.join(unmatched)}")
