"""RobotSpec: what the controllers need to know about a humanoid, by name.

A spec names the bodies, joints, sites and sensors of a MuJoCo model that the
estimator, the stabilizers and the inverse kinematics use. Another humanoid
is another spec, not another code path. :meth:`RobotSpec.check` tells, one
line per problem, what a model lacks.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

import mujoco

from poise.errors import SpecError
from poise.robot.limits import Limits




@dataclass(frozen=True)
class FootSpec:
    """One foot: its sole, its ankle F/T sensor and the leg that carries it.

    Attributes:
        name: "left" or "right".
        sole_body: the body below the F/T sensor that holds the sole geom.
        sole_site: a site on the sole plane (z = 0 of the sole), axes along the foot.
        sole_geom: the sole's collision geom.
        force_sensor, torque_sensor: the ankle F/T sensor (force/torque of the
            foot on the sole body, in the sensor site frame).
        ft_site: the F/T sensor's site.
        ft_height_m: sensor height above the sole plane, d in p_x = (−τ_y − d·F_x)/F_z.
        sole_x_m, sole_y_m: the sole rectangle in the sole-site frame (m).
        leg_joints: the six leg joints from hip to ankle.
    """

    name: str
    sole_body: str
    sole_site: str
    sole_geom: str
    force_sensor: str
    torque_sensor: str
    ft_site: str
    ft_height_m: float
    sole_x_m: tuple[float, float]
    sole_y_m: tuple[float, float]
    leg_joints: tuple[str, ...]


@dataclass(frozen=True)
class PushPoint:
    """A named point where pushes are applied: a site, or a body's CoM if site is None."""

    body: str
    site: str | None = None


@dataclass(frozen=True)
class RobotSpec:
    """A humanoid as poise sees it.

    Attributes:
        name: the robot's registry name.
        model_file: its MJCF file, or None when ``builder`` makes the model.
        builder: makes the model's MjSpec at load time (e.g. from a URDF that
            a package ships, adding actuators and sensors); None for a file.
        keyframe: the standing posture.
        pelvis_body: the floating base (its free joint is the root).
        torso_body: the body whose orientation the attitude controller regulates.
        imu_site: the pelvis IMU's site; orientation and gyro are in its frame.
        imu_quat_sensor, imu_gyro_sensor, imu_acc_sensor: its sensors.
        feet: left then right.
        waist_joints: the joints from the pelvis to the torso, pelvis side first (any number, none included).
        leg_root_bodies: the first body of each leg (its subtree is the leg).
        upper_mass_kg, lower_mass_kg: the documented mass split
            (upper: torso, arms, head; lower: pelvis and legs).
        push_points: named push targets; any body name is a push target too.
        default_push_point: where a push goes by default.
        limits: the physical bounds of its readings and joint targets (the estimator's plausibility
            check, the last guard on the targets).
    """

    name: str
    model_file: Path | None
    keyframe: str
    pelvis_body: str
    torso_body: str
    imu_site: str
    imu_quat_sensor: str
    imu_gyro_sensor: str
    imu_acc_sensor: str
    feet: tuple[FootSpec, FootSpec]
    waist_joints: tuple[str, ...]
    leg_root_bodies: tuple[str, ...]
    upper_mass_kg: float
    lower_mass_kg: float
    push_points: dict[str, PushPoint] = field(default_factory=dict)
    default_push_point: str = "neck"
    limits: Limits = field(default_factory=Limits)
    builder: Callable[[], mujoco.MjSpec] | None = None

    def model_spec(self) -> mujoco.MjSpec:
        """A fresh, editable MjSpec of the robot's model."""
        if self.builder is not None:
            return self.builder()
        if self.model_file is None:
            raise SpecError(f"robot '{self.name}': neither model_file nor builder is set")
        return mujoco.MjSpec.from_file(str(self.model_file))

    def compile(self) -> mujoco.MjModel:
        """The robot's compiled model: a fresh copy of the one compiled once per process (:func:`per_spec`)."""
        return copy.copy(per_spec(self, "model", lambda: self.model_spec().compile()))

    def check(self, model: mujoco.MjModel) -> None:
        """Raise SpecError listing every name the model lacks."""
        problems: list[str] = []

        def need(kind: mujoco.mjtObj, name: str | None, what: str) -> None:
            if name is not None and mujoco.mj_name2id(model, kind, name) < 0:
                problems.append(f"{what} '{name}' not in the model")

        body, site, sensor, joint, geom = (mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE,
                                           mujoco.mjtObj.mjOBJ_SENSOR, mujoco.mjtObj.mjOBJ_JOINT,
                                           mujoco.mjtObj.mjOBJ_GEOM)
        need(body, self.pelvis_body, "pelvis_body")
        need(body, self.torso_body, "torso_body")
        need(site, self.imu_site, "imu_site")
        for attr in ("imu_quat_sensor", "imu_gyro_sensor", "imu_acc_sensor"):
            need(sensor, getattr(self, attr), attr)
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, self.keyframe) < 0:
            problems.append(f"keyframe '{self.keyframe}' not in the model")
        for foot in self.feet:
            need(body, foot.sole_body, f"feet.{foot.name}.sole_body")
            need(site, foot.sole_site, f"feet.{foot.name}.sole_site")
            need(geom, foot.sole_geom, f"feet.{foot.name}.sole_geom")
            need(site, foot.ft_site, f"feet.{foot.name}.ft_site")
            need(sensor, foot.force_sensor, f"feet.{foot.name}.force_sensor")
            need(sensor, foot.torque_sensor, f"feet.{foot.name}.torque_sensor")
            if len(foot.leg_joints) != 6:
                problems.append(f"feet.{foot.name}.leg_joints must name 6 joints; got {len(foot.leg_joints)}")
            for j in foot.leg_joints:
                need(joint, j, f"feet.{foot.name}.leg_joints")
        for j in self.waist_joints:
            need(joint, j, "waist_joints")
        for b in self.leg_root_bodies:
            need(body, b, "leg_root_bodies")
        for name, point in self.push_points.items():
            need(body, point.body, f"push_points.{name}.body")
            need(site, point.site, f"push_points.{name}.site")
        if self.default_push_point not in self.push_points:
            need(body, self.default_push_point, "default_push_point")
        if not problems:  # every name is there: check how the joints connect them
            problems = self._layout_problems(model)
        if problems:
            raise SpecError(f"robot '{self.name}': " + "; ".join(problems))

    def _layout_problems(self, model: mujoco.MjModel) -> list[str]:
        """Where the named joints are not the chains poise assumes: each foot's ``leg_joints`` must be
        the six hinges from the pelvis to its sole, hip first; ``waist_joints`` the hinges from the
        pelvis to the torso (any number, none for a torso rigid on the pelvis), pelvis side first; each
        leg root on one foot's chain. Any order of joint axes along a chain is accepted."""
        body = mujoco.mjtObj.mjOBJ_BODY
        pelvis = mujoco.mj_name2id(model, body, self.pelvis_body)
        problems = []

        def chain(name: str) -> tuple[list[int], list[str]] | None:
            """(bodies, joint names) from below the pelvis down to body ``name``; None if not below it."""
            b, bodies, joints = mujoco.mj_name2id(model, body, name), [], []
            while b != pelvis:
                if b == 0:
                    return None
                bodies.append(b)
                joints += [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.body_jntadr[b]) + k)
                           for k in reversed(range(model.body_jntnum[b]))]
                b = int(model.body_parentid[b])
            return bodies[::-1], joints[::-1]

        def hinges(names: tuple[str, ...], what: str) -> None:
            hinge = mujoco.mjtJoint.mjJNT_HINGE
            problems.extend(f"{what}: '{j}' is not a hinge" for j in names
                            if model.jnt_type[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j)] != hinge)

        roots = {mujoco.mj_name2id(model, body, b): b for b in self.leg_root_bodies}
        for foot in self.feet:
            found = chain(foot.sole_body)
            what = f"feet.{foot.name}.leg_joints"
            if found is None:
                problems.append(f"feet.{foot.name}.sole_body '{foot.sole_body}' is not below pelvis_body")
                continue
            bodies, joints = found
            if tuple(joints) != foot.leg_joints:
                problems.append(f"{what} must be the joints from the pelvis to the sole, hip first: "
                                f"[{', '.join(joints)}] (got [{', '.join(foot.leg_joints)}])")
            hinges(foot.leg_joints, what)
            if len(roots.keys() & set(bodies)) != 1:
                problems.append(f"leg_root_bodies: name one body of the {foot.name} leg (its first, below the pelvis)"
                                f" (got {', '.join(self.leg_root_bodies)})")
        found = chain(self.torso_body)
        if found is None:
            problems.append(f"torso_body '{self.torso_body}' is not below pelvis_body")
        elif tuple(found[1]) != self.waist_joints:
            problems.append(f"waist_joints must be the joints from the pelvis to the torso, pelvis side first: "
                            f"[{', '.join(found[1])}] (got [{', '.join(self.waist_joints)}])")
        hinges(self.waist_joints, "waist_joints")
        return problems

    def actuated_joints(self, model: mujoco.MjModel) -> list[str]:
        """Names of the joints driven by actuators, in actuator order."""
        return [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.actuator_trnid[a, 0]))
                for a in range(model.nu)]


T = TypeVar("T")

#: What :func:`per_spec` built in this process: (the spec's id, a key) → (the spec, what was built).
_PER_SPEC: dict[tuple[int, Hashable], tuple[RobotSpec, object]] = {}
#: The most entries kept (the oldest goes first): a process runs a handful of robots and variants.
_PER_SPEC_ENTRIES = 64


def per_spec(spec: RobotSpec, key: Hashable, build: Callable[[], T]) -> T:
    """``build()`` once per process for ``spec`` and ``key``, then the same object: share it read-only, or copy it.

    For what depends only on the spec (its compiled models, the standing
    facts of one): a study compiles the same robot run after run. The spec is
    kept with the entry, so that its id stays its own; a changed spec file is
    another spec (:func:`poise.robot.registry.load_robot`).
    """
    entry = (id(spec), key)
    found = _PER_SPEC.get(entry)
    if found is None:
        if len(_PER_SPEC) >= _PER_SPEC_ENTRIES:
            del _PER_SPEC[next(iter(_PER_SPEC))]
        found = _PER_SPEC[entry] = (spec, build())
    return found[1]  # type: ignore[return-value]
