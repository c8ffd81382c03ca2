"""Robot spec files: the YAML that makes a RobotSpec from an MJCF or a URDF.

Every robot is one: the built-in ``coman`` and ``g1`` (``poise/robot/specs/``)
as much as a user's, all read by :func:`load_robot_spec` (through
:func:`poise.robot.registry.load_robot`, which also takes a built-in's name).
The file names what poise needs (the fields of :class:`~poise.robot.spec.RobotSpec`)
and points at the model, relative to the file::

    name: my-robot
    model: my_robot.xml            # .xml (MJCF) or .urdf; or example-robot-data:<robot>/urdf/<file>.urdf
    pelvis_body: pelvis
    ...
    build:                         # optional for an MJCF, required for a URDF
      drives: [{joints: ".*_knee_joint", kp: 1390, kv: 69.5, armature: 0.025}, ...]
      ...

An MJCF is used as it is: it must already have what poise needs (a floor,
a free joint, position servos, the IMU and F/T sensors, the keyframe; see
docs/adding-a-robot.md). A URDF has none of that; ``build`` says where to put
it, and :func:`poise.robot.outfit.outfit` adds it under the names the file
gives (a URDF read by :func:`poise.robot.urdf.load_urdf`, its meshes resolved
as it gives them). Either way the model is compiled once here and
:meth:`RobotSpec.check` lists, on one line, whatever it still lacks.

Errors are one line: a malformed file names every missing or wrong field
(``robot.yaml: torso_body: Field required; feet.left.ft_height_m: Input
should be greater than 0 (got -0.02)``), a model that lacks something names
each missing element.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from pathlib import Path
from typing import Annotated, Literal

import mujoco
from pydantic import Field, StringConstraints, ValidationError, field_validator, model_validator

from poise.errors import ConfigError, clip
from poise.validation import Name, Real, StrictModel, load_yaml, one_line_error
from poise.robot.limits import Limits
from poise.robot.outfit import Drive, Outfit, SoleBuild, outfit
from poise.robot.robot_data import example_robot_data_dir
from poise.robot.spec import FootSpec, PushPoint, RobotSpec, SpecError
from poise.robot.stand import StandBuild
from poise.robot.urdf import load_urdf

#: ``model: example-robot-data:<robot>/<path>`` resolves inside the installed example-robot-data.
ERD_PREFIX = "example-robot-data:"
#: The model files a spec can name, by suffix: an MJCF or a URDF.
MODEL_SUFFIXES = (".xml", ".urdf")
#: A path in a spec file: 1 to 4,096 characters (Linux's PATH_MAX).
PathText = Annotated[str, StringConstraints(min_length=1, max_length=4096)]


class ImuFields(StrictModel):
    """The pelvis IMU: its site (axes = the pelvis's) and its three sensors."""

    site: Name
    quat_sensor: Name
    gyro_sensor: Name
    acc_sensor: Name


class FootFields(StrictModel):
    """One foot (see :class:`~poise.robot.spec.FootSpec`)."""

    sole_body: Name
    sole_site: Name
    sole_geom: Name
    force_sensor: Name
    torque_sensor: Name
    ft_site: Name
    ft_height_m: Real = Field(gt=0, le=0.5, description="F/T sensor height above the sole plane (m)")
    sole_x_m: tuple[Real, Real] = Field(description="sole extent along the foot about the sole site (m)")
    sole_y_m: tuple[Real, Real] = Field(description="sole extent across the foot about the sole site (m)")
    leg_joints: tuple[Name, Name, Name, Name, Name, Name] = Field(description="the six leg joints, hip to ankle")

    @field_validator("sole_x_m", "sole_y_m")
    @classmethod
    def _ordered(cls, extent: tuple[float, float]) -> tuple[float, float]:
        if not extent[0] < extent[1]:
            raise ValueError("must be [low, high] with low < high")
        return extent


class FeetFields(StrictModel):
    """Left then right."""

    left: FootFields
    right: FootFields


class PushPointFields(StrictModel):
    """A push target: a site of a body, or the body's CoM."""

    body: Name
    site: Name | None = None


class DriveFields(StrictModel):
    """A position servo for every joint whose name matches ``joints`` (a regular expression)."""

    joints: str = Field(min_length=1, max_length=1000, description="a regular expression of joint names")
    kp: Real = Field(gt=0, description="stiffness (N·m/rad)")
    kv: Real = Field(ge=0, description="damping (N·m·s/rad)")
    armature: Real = Field(default=0.0, ge=0, description="reflected rotor inertia (kg·m²)")
    effort: Real | None = Field(default=None, gt=0, description="torque limit (N·m); default the URDF's")
    damping: Real = Field(default=0.0, ge=0)
    frictionloss: Real = Field(default=0.0, ge=0)

    @field_validator("joints")
    @classmethod
    def _regex(cls, pattern: str) -> str:
        try:
            re.compile(pattern)
        except re.error as error:
            raise ValueError(f"not a regular expression: {error}") from None
        return pattern


class SoleFields(StrictModel):
    """Where poise puts a foot's sole (see :class:`~poise.robot.outfit.SoleBuild`)."""

    ankle_body: Name
    plane_z_m: Real = Field(le=0, description="sole plane in the ankle body's frame (m, below: negative)")
    site_x_m: Real = 0.0
    site_y_m: Real = 0.0
    thickness_m: Real = Field(default=0.02, gt=0, le=0.2)


class SolesFields(StrictModel):
    """Left then right."""

    left: SoleFields
    right: SoleFields


class StandFields(StrictModel):
    """The keyframe to solve (see :class:`~poise.robot.stand.StandBuild`)."""

    com_height_m: Real = Field(gt=0, le=3)
    posture: dict[Name, Real] = Field(default_factory=dict)
    guess: dict[Name, Real] = Field(default_factory=dict)
    com_x_m: Real | None = None


class BuildFields(StrictModel):
    """What poise adds to the model (see :class:`~poise.robot.outfit.Outfit`)."""

    drives: list[DriveFields] = Field(min_length=1)
    soles: SolesFields
    imu_pos_m: tuple[Real, Real, Real] = (0.0, 0.0, 0.0)
    push_sites: dict[Name, tuple[Real, Real, Real]] = Field(default_factory=dict)
    stand: StandFields
    collision_meshes: Literal["box", "keep", "drop"] = "box"
    timestep_s: Real = Field(default=0.001, gt=0, le=0.005)

    def outfit(self) -> Outfit:
        """The Outfit these fields describe."""
        return Outfit(
            drives=tuple((d.joints, Drive(kp=d.kp, kv=d.kv, armature=d.armature, effort=d.effort,
                                          damping=d.damping, frictionloss=d.frictionloss)) for d in self.drives),
            soles=(SoleBuild(**self.soles.left.model_dump()), SoleBuild(**self.soles.right.model_dump())),
            imu_pos_m=self.imu_pos_m,
            push_sites=dict(self.push_sites),
            stand=StandBuild(**self.stand.model_dump()),
            collision_meshes=self.collision_meshes,
            timestep_s=self.timestep_s,
        )


class LimitsFields(StrictModel):
    """The robot's plausibility bounds (:class:`poise.robot.limits.Limits`); each omitted one keeps its default."""

    joint_range_tolerance_rad: Real = Field(default=Limits.joint_range_tolerance_rad, ge=0, le=1.0)
    max_joint_speed_rad_s: Real = Field(default=Limits.max_joint_speed_rad_s, gt=0, le=1000.0)
    max_gyro_rad_s: Real = Field(default=Limits.max_gyro_rad_s, gt=0, le=1000.0)
    max_acc_m_s2: Real = Field(default=Limits.max_acc_m_s2, gt=0, le=10000.0)
    max_foot_force_weights: Real = Field(default=Limits.max_foot_force_weights, gt=0, le=1000.0)
    quat_norm_tolerance: Real = Field(default=Limits.quat_norm_tolerance, gt=0, le=0.5)


class RobotFile(StrictModel):
    """A robot spec file."""

    name: Name = Field(pattern=r"^[A-Za-z0-9_.-]+$")
    model: PathText = Field(description="MJCF (.xml) or URDF (.urdf), relative to the spec file")
    meshdir: PathText | None = Field(default=None, description="URDF: where relative mesh paths start (default: its folder)")
    packages: dict[Name, PathText] = Field(default_factory=dict,
                                        description="URDF: package name → folder, for package:// mesh paths")
    keyframe: Name = "stand"
    pelvis_body: Name
    torso_body: Name
    imu: ImuFields
    feet: FeetFields
    waist_joints: list[Name] = Field(default_factory=list)
    leg_root_bodies: tuple[Name, Name]
    upper_mass_kg: Real | None = Field(default=None, gt=0, description="default: from the model")
    lower_mass_kg: Real | None = Field(default=None, gt=0, description="default: from the model")
    push_points: dict[Name, PushPointFields] = Field(default_factory=dict)
    default_push_point: Name
    build: BuildFields | None = None
    limits: LimitsFields = Field(default_factory=LimitsFields)

    @model_validator(mode="after")
    def _urdf_needs_build(self) -> RobotFile:
        if self.model.lower().endswith(".urdf") and self.build is None:
            raise ValueError("build is required for a URDF model (a URDF has no servos, sensors, floor or keyframe)")
        return self

    @field_validator("model")
    @classmethod
    def _model_format(cls, model: str) -> str:
        if Path(model).suffix.lower() not in MODEL_SUFFIXES:  # MuJoCo guesses a format from the suffix, on stderr
            raise ValueError("must name an MJCF (.xml) or a URDF (.urdf) file")
        return model


def resolve_model_path(model: str, base: Path) -> Path:
    """The model file: ``example-robot-data:<robot>/<path>``, absolute, or relative to ``base``."""
    if model.startswith(ERD_PREFIX):
        robot, _, rest = model[len(ERD_PREFIX):].partition("/")
        return example_robot_data_dir(robot) / rest
    path = Path(model).expanduser()
    return path if path.is_absolute() else (base / path)


def _build_from_urdf(urdf: Path, packages: dict[str, Path], meshdir: Path | None, robot: RobotSpec,
                     build: Outfit) -> mujoco.MjSpec:
    return outfit(load_urdf(urdf, packages, meshdir), robot, build)


def _build_from_mjcf(mjcf: Path, robot: RobotSpec, build: Outfit) -> mujoco.MjSpec:
    return outfit(mujoco.MjSpec.from_file(str(mjcf)), robot, build)


def _mass_split(model: mujoco.MjModel, robot: RobotSpec) -> tuple[float, float]:
    """(upper, lower) body mass: the upper body is the subtree of the first waist joint's body
    (the torso's, if there is no waist joint); the lower body the rest (pelvis and legs)."""
    if robot.waist_joints:
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, robot.waist_joints[0])
        upper_root = int(model.jnt_bodyid[joint])
    else:
        upper_root = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.torso_body)
    pelvis = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.pelvis_body)
    upper = float(model.body_subtreemass[upper_root])
    return upper, float(model.body_subtreemass[pelvis]) - upper


def servo_problems(model: mujoco.MjModel, robot: RobotSpec) -> list[str]:
    """What poise's servo command and IK would refuse: an actuator that is not a
    position servo on a joint, a leg or waist joint without one."""
    problems, actuated = [], set()
    for a in range(model.nu):
        kp = model.actuator_gainprm[a, 0]
        if model.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT or kp <= 0 or model.actuator_biasprm[a, 1] != -kp:
            name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
            problems.append(f"actuator '{name}' is not a <position> servo (kp > 0) on a joint")
        else:
            actuated.add(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.actuator_trnid[a, 0])))
    chains = [*((f"feet.{foot.name}.leg_joints", foot.leg_joints) for foot in robot.feet),
              ("waist_joints", robot.waist_joints)]
    for what, joints in chains:
        problems += [f"{what}: '{j}' has no position servo" for j in joints if j not in actuated]
    return problems


def load_robot_spec(path: Path | str) -> RobotSpec:
    """The RobotSpec a spec file describes, its model compiled once and checked.

    Raises:
        ConfigError: the file is unreadable, not YAML, or has missing or wrong
            fields (all named, on one line).
        SpecError: the model does not compile or lacks what the file names.
        RobotDataMissing: the model is in example-robot-data, which is not installed.
    """
    path = Path(path)
    try:
        fields = RobotFile.model_validate(load_yaml(path, "robot spec fields"))
    except ValidationError as error:
        raise one_line_error(error, clip(str(path), 200), RobotFile, every=True) from None
    base = path.resolve().parent
    model_path = resolve_model_path(fields.model, base).resolve()
    try:
        found = model_path.is_file()
    except OSError:  # a name the system refuses (too long)
        found = False
    if not found:
        raise ConfigError(f"{clip(str(path), 200)}: model: no such file {clip(str(model_path), 200)}")
    is_urdf = model_path.suffix.lower() == ".urdf"

    robot = RobotSpec(
        name=fields.name,
        model_file=None if is_urdf else model_path,
        keyframe=fields.keyframe,
        pelvis_body=fields.pelvis_body,
        torso_body=fields.torso_body,
        imu_site=fields.imu.site,
        imu_quat_sensor=fields.imu.quat_sensor,
        imu_gyro_sensor=fields.imu.gyro_sensor,
        imu_acc_sensor=fields.imu.acc_sensor,
        feet=tuple(FootSpec(name=side, **getattr(fields.feet, side).model_dump())  # type: ignore[arg-type]
                   for side in ("left", "right")),
        waist_joints=tuple(fields.waist_joints),
        leg_root_bodies=tuple(fields.leg_root_bodies),
        upper_mass_kg=fields.upper_mass_kg or 0.0,
        lower_mass_kg=fields.lower_mass_kg or 0.0,
        push_points={k: PushPoint(body=p.body, site=p.site) for k, p in fields.push_points.items()},
        default_push_point=fields.default_push_point,
        limits=Limits(**fields.limits.model_dump()),
    )
    if fields.build is not None:
        build = fields.build.outfit()
        if is_urdf:
            meshdir = None if fields.meshdir is None else resolve_model_path(fields.meshdir, base).resolve()
            packages = {name: resolve_model_path(folder, base).resolve() for name, folder in fields.packages.items()}
            builder = functools.partial(_build_from_urdf, model_path, packages, meshdir, robot, build)
        else:
            builder = functools.partial(_build_from_mjcf, model_path, robot, build)
        robot = dataclasses.replace(robot, builder=builder)

    try:
        model = robot.compile()
    except SpecError as error:
        raise SpecError(f"{path}: {error}") from None
    except ValueError as error:  # MuJoCo's compiler
        raise SpecError(f"{path}: model {model_path.name}: {' '.join(str(error).split())}") from None
    try:
        robot.check(model)
    except SpecError as error:
        raise SpecError(f"{path}: {error}") from None
    problems = servo_problems(model, robot)
    if problems:
        raise SpecError(f"{path}: robot '{robot.name}': " + "; ".join(problems))
    if fields.upper_mass_kg is None or fields.lower_mass_kg is None:
        upper, lower = _mass_split(model, robot)
        robot = dataclasses.replace(robot, upper_mass_kg=fields.upper_mass_kg or upper,
                                    lower_mass_kg=fields.lower_mass_kg or lower)
    return robot
