"""The Unitree G1 humanoid, built at load time from the URDF that ``example-robot-data`` ships.

The package (``pip install 'poise[robots]'``, i.e. ``example-robot-data``)
holds ``g1_description``: the 29-DOF G1 (rev 1.0, rubber hands, no
dexterous hands) as a URDF with STL meshes, and nothing MuJoCo-specific. The
builder turns it into a poise model, the way ``tools/build_coman_mjcf.py``
turned COMAN's URDF into ``assets/coman.xml``, but in memory and at load time:

- the URDF is read with MuJoCo's importer, keeping the visual meshes
  (``discardvisual`` off, a ``<mujoco><compiler …/></mujoco>`` block injected)
  and every link as its own body (``fusestatic`` off, so the URDF's frames
  survive by name);
- collision: each collision mesh becomes the box of the same inertia
  (MuJoCo's fit of a primitive to a mesh), cheap against the floor; the four
  5 mm foot spheres and the ankle links' collision are replaced by one box sole
  per foot; the visual meshes stay, colliding with nothing; robot geoms contype 2 /
  conaffinity 1 against a floor of contype 1 / conaffinity 2 (COMAN's
  convention: every robot geom can touch the floor, no two robot geoms collide);
- a free joint on the pelvis, a position servo per joint (:data:`G1_DRIVES`),
  the rotor armature of each joint's motor, a pelvis IMU, per foot a sole body
  with its box, an F/T site and a sole site, ``side``/``front`` cameras, and
  the ``stand`` keyframe, solved numerically (:func:`solve_stand`).

The same steps build any URDF humanoid (:func:`outfit`, used by
:mod:`poise.robot.user_robot` for users' robots): the RobotSpec names what to
add, an :class:`Outfit` says where and with which gains.

The G1's numbers (URDF rev 1.0, this model): 33.34 kg, 29 actuated joints
(legs 6 + 6, waist 3, arms 7 + 7), lower body (pelvis and legs) 18.19 kg,
upper body (waist links, torso, head, arms) 15.16 kg; in the ``stand``
keyframe the CoM is 0.66 m above the soles, over their centre, with the
knees bent 0.79 rad (hips −0.385, ankles −0.405 rad), the pelvis 0.743 m high.
Servo gains: :data:`G1_DRIVES`.
"""

from __future__ import annotations

import importlib.metadata
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal
from xml.sax.saxutils import quoteattr

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.errors import install_hint
from poise.rotations import rotation_error
from poise.robot.spec import FootSpec, PushPoint, RobotSpec, SpecError

FloatArray = NDArray[np.float64]

#: Where the wheel puts the description, relative to its site-packages.
_ERD_DIST = "example-robot-data"
_ERD_SHARE = Path("cmeel.prefix") / "share" / "example-robot-data" / "robots"
G1_URDF = "g1_29dof_rev_1_0.urdf"  # 29 DOF, rubber hands (the other file adds the 3-finger hands)
INSTALL_HINT = install_hint("robots")


class RobotDataMissing(SpecError):
    """A robot description package that is not installed; the message says how to install it.

    A SpecError, so the command line reports it on one line like any other robot problem.
    """


def example_robot_data_dir(robot: str) -> Path:
    """The ``robots/<robot>`` folder of the installed ``example-robot-data`` wheel.

    The wheel has no importable module (only data under ``cmeel.prefix``), so
    it is found through its distribution metadata.
    """
    try:
        dist = importlib.metadata.distribution(_ERD_DIST)
    except importlib.metadata.PackageNotFoundError:
        raise RobotDataMissing(
            f"{robot} comes from the example-robot-data package, which is not installed; {INSTALL_HINT}"
        ) from None
    folder = Path(str(dist.locate_file(_ERD_SHARE / robot)))
    if not folder.is_dir():
        raise RobotDataMissing(f"example-robot-data {dist.version} has no {robot} (looked in {folder}); "
                               f"reinstall it; {INSTALL_HINT}")
    return folder


def g1_urdf() -> Path:
    """The G1 URDF of the installed example-robot-data (RobotDataMissing if it is not installed)."""
    return example_robot_data_dir("g1_description") / "urdf" / G1_URDF


# ---------------------------------------------------------------------------
# Building a poise model from a URDF (any humanoid: G1 here, users' robots in user_robot)
# ---------------------------------------------------------------------------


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


def load_urdf(path: Path, meshdir: Path | None = None) -> mujoco.MjSpec:
    """An MjSpec of a URDF with its visual meshes and every link kept.

    MuJoCo's URDF importer discards visuals, fuses fixed links and keeps mesh
    paths as written (``package://…``) unless told otherwise, which a URDF says
    in a ``<mujoco><compiler …/></mujoco>`` block: one is injected here, with
    ``meshdir`` (default: ``../meshes`` next to the URDF's folder, else the
    URDF's own folder) and ``strippath`` so that a mesh resolves by its file name.
    It replaces the URDF's own ``<mujoco>`` block, if it has one.
    """
    path = Path(path)
    if meshdir is None:
        meshdir = path.parent.parent / "meshes"
        if not meshdir.is_dir():
            meshdir = path.parent
    text = path.read_text()
    block = (f'<mujoco><compiler meshdir={quoteattr(str(Path(meshdir).resolve()))} strippath="true" '
             'discardvisual="false" fusestatic="false"/></mujoco>')
    text = re.sub(r"<mujoco>.*?</mujoco>", "", text, flags=re.DOTALL)  # the URDF's own block, if any
    text, n = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + block, text, count=1)
    if n != 1:
        raise SpecError(f"{path}: not a URDF (no <robot> element)")
    return mujoco.MjSpec.from_string(text)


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

    qpos, ctrl = solve_stand(spec.compile(), robot, build)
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


#: The soles start this far into the floor: both feet in contact from the first step
#: (exactly on z = 0, rounding leaves one foot 1e-16 m above it, out of contact, and the
#: first F/T sample then reads one foot carrying everything).
_SINK_M = 1e-6


def solve_stand(model: mujoco.MjModel, robot: RobotSpec, build: Outfit) -> tuple[FloatArray, FloatArray]:
    """(qpos, ctrl) of the standing keyframe.

    The pelvis is upright, the waist and arms at ``build.stand.posture``. The
    twelve leg joints solve twelve equations by Newton's method (a
    finite-difference Jacobian of MuJoCo's kinematics): each sole flat and facing
    +x (3 + 3), each sole site at its zero-posture lateral position (the URDF's
    stance width, 1 + 1), each sole's x under the CoM less ``com_x_m`` (1 + 1),
    the soles level (1) and the CoM ``com_height_m`` above them (1). The base is
    then shifted so that the soles' midpoint is the origin on z = 0 (1 µm below it).
    ``ctrl`` is the joint angles, in actuator order.
    """
    stand = build.stand
    data = mujoco.MjData(model)
    pelvis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.pelvis_body)
    root = int(model.jnt_qposadr[model.body_jntadr[pelvis]])
    qpos = model.qpos0.copy()
    qpos[root : root + 7] = [0, 0, 0, 1, 0, 0, 0]
    for name, angle in stand.posture.items():
        qpos[_qadr(model, name, f"robot '{robot.name}': build.stand.posture")] = angle
    leg_names = [j for foot in robot.feet for j in foot.leg_joints]
    legs = np.array([_qadr(model, j, f"robot '{robot.name}': leg_joints") for j in leg_names])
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


def _qadr(model: mujoco.MjModel, joint: str, what: str) -> int:
    j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    if j < 0:
        raise SpecError(f"{what}: joint '{joint}' not in the model")
    return int(model.jnt_qposadr[j])


# ---------------------------------------------------------------------------
# The G1
# ---------------------------------------------------------------------------

LEG_JOINTS = ("hip_pitch", "hip_roll", "hip_yaw", "knee", "ankle_pitch", "ankle_roll")

#: The rotor inertia of G1's motors reflected through their gears (kg·m²): Unitree's
#: figures as published with BeyondMimic / mjlab's G1 (7520-14: hip pitch and yaw,
#: waist yaw; 7520-22: hip roll, knee; 5020: shoulders, elbows, wrist roll; two 5020s
#: through the parallel linkage: ankles, waist roll and pitch; 4010: wrist pitch and yaw).
ARMATURE_7520_14 = 0.010177520
ARMATURE_7520_22 = 0.025101925
ARMATURE_5020 = 0.003609725
ARMATURE_4010 = 0.00425

#: Servo stiffness: each joint reaches its URDF torque limit at this tracking error
#: (kp = effort / 0.1 rad), and its damping is kv = 0.05 s · kp (see :data:`G1_DRIVES`).
SATURATION_ERROR_RAD = 0.1
SERVO_TIME_CONSTANT_S = 0.05


def _g1_drive(effort: float, armature: float) -> Drive:
    kp = effort / SATURATION_ERROR_RAD
    return Drive(kp=kp, kv=SERVO_TIME_CONSTANT_S * kp, armature=armature, effort=effort)


#: The G1's position servos. Efforts are the URDF's limits (hip pitch and yaw, waist
#: yaw 88 N·m; hip roll and knee 139; ankles and waist roll/pitch 35; shoulders, elbows
#: and wrist roll 25; wrist pitch/yaw 5). Unitree's own PD gains (unitree_rl_gym's G1
#: deployment: hips 100, knee 150, ankles 40 N·m/rad, kd 2–4) are those its learned
#: walking policies run on; they leave balance to the policy: two ankles give
#: 2 × 40 = 80 N·m/rad against the m·g·z_c = 33.3 × 9.81 × 0.66 ≈ 216 N·m/rad that
#: gravity takes from a robot tipping about its ankles, so a posture held by them
#: topples (measured: with them poise's open loop fell backward after 4.9 s, unpushed). poise's
#: controllers, like COMAN's stiff-enough joints (2 × 300 against 150 N·m/rad), need
#: servos that hold the standing posture by themselves: kp = effort / 0.1 rad uses
#: each motor's full torque at 5.7° of error and gives the ankles 2 × 350 = 700 N·m/rad,
#: 3.2 × m·g·z_c. kv = 0.05 s · kp is the ratio of Unitree's ankle gains (2/40);
#: with the hips and knees it damps the whole-body sway mode (k ≈ 700 − 216 N·m/rad,
#: I ≈ m·z_c² ≈ 14.5 kg·m², 0.9 Hz) well below critically, as COMAN's.
G1_DRIVES: tuple[tuple[str, Drive], ...] = (
    (r".*_hip_pitch_joint", _g1_drive(88.0, ARMATURE_7520_14)),
    (r".*_hip_roll_joint", _g1_drive(139.0, ARMATURE_7520_22)),
    (r".*_hip_yaw_joint", _g1_drive(88.0, ARMATURE_7520_14)),
    (r".*_knee_joint", _g1_drive(139.0, ARMATURE_7520_22)),
    (r".*_ankle_(pitch|roll)_joint", _g1_drive(35.0, 2 * ARMATURE_5020)),
    (r"waist_yaw_joint", _g1_drive(88.0, ARMATURE_7520_14)),
    (r"waist_(roll|pitch)_joint", _g1_drive(35.0, 2 * ARMATURE_5020)),
    (r".*_(shoulder_(pitch|roll|yaw)|elbow|wrist_roll)_joint", _g1_drive(25.0, ARMATURE_5020)),
    (r".*_wrist_(pitch|yaw)_joint", _g1_drive(5.0, ARMATURE_4010)),
)


#: The sole: the URDF's foot collision is four 5 mm spheres at x = −0.05 and 0.12,
#: y = ±0.025 (heel) and ±0.03 (toe), z = −0.03 in the ankle roll link; their outer
#: extent is the sole rectangle below, and their bottom (z = −0.035) the sole plane
#: (the foot mesh's own bottom is at −0.0354; its outline, 0.208 × 0.076 m, is the
#: rubber foot including the rounded toe and heel that the spheres leave out).
G1_SOLE_X_M = (-0.055, 0.125)
G1_SOLE_Y_M = (-0.035, 0.035)
G1_SOLE_PLANE_Z_M = -0.035
#: The (virtual) ankle F/T sensor: at the ankle roll axis, 0.035 m above the sole.
G1_FT_HEIGHT_M = 0.035

G1_OUTFIT = Outfit(
    drives=G1_DRIVES,
    soles=(SoleBuild("left_ankle_roll_link", G1_SOLE_PLANE_Z_M), SoleBuild("right_ankle_roll_link", G1_SOLE_PLANE_Z_M)),
    imu_pos_m=(0.04525, 0.0, -0.08339),  # the URDF's imu_in_pelvis frame (axes = the pelvis's)
    push_sites={"neck_push": (0.0039635, 0.0, 0.30)},  # torso_link: above the shoulders, below the head
    stand=StandBuild(
        com_height_m=0.66,
        posture={"left_shoulder_roll_joint": 0.2, "right_shoulder_roll_joint": -0.2,
                 "left_elbow_joint": 0.6, "right_elbow_joint": 0.6},
        guess={f"{s}_{j}_joint": a for s in ("left", "right")
               for j, a in (("hip_pitch", -0.3), ("knee", 0.6), ("ankle_pitch", -0.3))},
    ),
)


def _g1_foot(side: str) -> FootSpec:
    return FootSpec(
        name=side,
        sole_body=f"{side}_sole",
        sole_site=f"{side}_sole_site",
        sole_geom=f"{side}_sole_geom",
        force_sensor=f"{side}_ft_force",
        torque_sensor=f"{side}_ft_torque",
        ft_site=f"{side}_ft",
        ft_height_m=G1_FT_HEIGHT_M,
        sole_x_m=G1_SOLE_X_M,
        sole_y_m=G1_SOLE_Y_M,
        leg_joints=tuple(f"{side}_{j}_joint" for j in LEG_JOINTS),
    )


def build_g1() -> mujoco.MjSpec:
    """The G1's MjSpec: example-robot-data's URDF with poise's additions (see the module docstring)."""
    return outfit(load_urdf(g1_urdf()), G1, G1_OUTFIT)


G1 = RobotSpec(
    name="g1",
    model_file=None,
    builder=build_g1,
    keyframe="stand",
    pelvis_body="pelvis",
    torso_body="torso_link",
    imu_site="imu",
    imu_quat_sensor="imu_quat",
    imu_gyro_sensor="imu_gyro",
    imu_acc_sensor="imu_acc",
    feet=(_g1_foot("left"), _g1_foot("right")),
    waist_joints=("waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint"),
    leg_root_bodies=("left_hip_pitch_link", "right_hip_pitch_link"),
    upper_mass_kg=15.1551,  # URDF: waist_yaw_link's subtree (waist links, torso, logo, head, arms, hands)
    lower_mass_kg=18.1860,  # URDF: pelvis (with its contour link) and legs
    push_points={
        "neck": PushPoint(body="torso_link", site="neck_push"),
        "pelvis": PushPoint(body="pelvis"),  # at the pelvis's CoM
    },
    default_push_point="neck",
)
