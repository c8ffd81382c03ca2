"""Validated configuration of every user-facing input (pydantic).

A scenario is one simulated run: the robot, the controller, the timing and
the disturbances. It comes from a YAML file, command-line flags, or both
(flags override the file). Every error names the field and what it accepts,
on one line (:mod:`poise.validation`); ranges that
depend on each other (a push inside the run, a run of at least one control
period) are checked with the fields they join and named by field.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Literal

from pydantic import BaseModel, Field, ValidationError, field_validator, model_validator

from poise.errors import ConfigError, quote
from poise.validation import MAX_SEED, FieldProblem, Real, StrictModel, Whole, one_line_error



class PushConfig(StrictModel):
    """A horizontal force on a point of the robot.

    ``direction_deg``: 0 pushes the robot forward (+x), 90 to its left (+y),
    180 backward. ``half-sine``: F(t) = peak·sin(π (t − at)/duration);
    ``constant``: peak for the duration, with linear ramps of ``ramp_s`` at
    both ends (inside the duration); ``profile``: any time profile, the
    force interpolated linearly through ``profile`` = [[τ, f], …] with τ in
    seconds from the onset and f as a fraction of ``peak_n`` (zero outside).
    """

    peak_n: Real = Field(gt=0, le=5000, description="peak force (N)")
    duration_s: Real = Field(gt=0, le=60, description="how long the force acts (s)")
    shape: Literal["half-sine", "constant", "profile"] = "half-sine"
    body: str | None = Field(default=None, min_length=1,
                             description="push point or body name (default: the robot's, e.g. the neck)")
    at_s: Real = Field(default=1.0, ge=0, description="onset time (s)")
    direction_deg: Real = Field(default=0.0, ge=-360, le=360)
    ramp_s: Real = Field(default=0.02, ge=0, description="ramp time of a constant push (s)")
    profile: list[tuple[Real, Real]] | None = Field(
        default=None, description="[[τ (s from onset), fraction of peak_n], …] for shape 'profile'")

    @model_validator(mode="after")
    def _shape_fits(self) -> "PushConfig":
        if self.shape == "constant" and 2 * self.ramp_s > self.duration_s:
            raise FieldProblem("ramp_s", f"must be at most half of duration_s: in [0, {self.duration_s / 2:g}] s"
                                         f" (got {self.ramp_s:g})")
        if self.shape == "profile":
            points = self.profile or []
            times = [t for t, _ in points]
            if len(points) < 2 or times != sorted(times) or times[0] < 0 or times[-1] > self.duration_s:
                raise FieldProblem("profile", "must list at least two [τ, fraction] points, τ increasing in"
                                              f" [0, duration_s] = [0, {self.duration_s:g}] s")
            if any(not (0.0 <= f <= 1.0) for _, f in points):
                raise FieldProblem("profile", "fractions must be in [0, 1] (the force is fraction × peak_n)")
        elif self.profile is not None:
            raise FieldProblem("profile", "is only used with shape 'profile'")
        return self

    @property
    def impulse_ns(self) -> float:
        """∫F dt (N·s)."""
        if self.shape == "half-sine":
            return 2.0 * self.peak_n * self.duration_s / math.pi
        if self.shape == "profile":
            points = self.profile or []
            return self.peak_n * sum(0.5 * (f0 + f1) * (t1 - t0) for (t0, f0), (t1, f1) in zip(points, points[1:]))
        return self.peak_n * (self.duration_s - self.ramp_s)


class BallConfig(StrictModel):
    """A ball thrown horizontally at the robot (a free body that really collides).

    It flies straight (no gravity on it) and reaches the aimed point at ``at_s``.
    """

    mass_kg: Real = Field(gt=0, le=100, description="ball mass (kg)")
    speed_m_s: Real = Field(gt=0, le=100, description="ball speed (m/s)")
    at_s: Real = Field(default=1.0, ge=0.1, description="impact time (s)")
    direction_deg: Real = Field(default=0.0, ge=-360, le=360, description="direction of the ball's velocity")
    body: str | None = Field(default=None, min_length=1,
                             description="aimed point or body (default: the robot's push point)")
    radius_m: Real = Field(default=0.06, gt=0.005, le=0.5, description="ball radius (m)")


def _registered(name: str, what: Literal["robot", "controller"]) -> str:
    """A controller's ``name`` if one is registered; a robot as a scenario stores it
    (:func:`poise.robot.registry.robot_reference`: a built-in's name, a spec file's absolute path);
    else a ValueError listing the valid ones."""
    if what == "robot":
        from poise.robot.registry import UnknownRobot, robot_reference

        try:
            return robot_reference(name)
        except UnknownRobot as error:
            raise ValueError(error.reason) from None
    from poise.control.registry import CONTROLLERS

    if name not in CONTROLLERS:
        raise ValueError(f"unknown {what} {quote(name)}; available: {', '.join(CONTROLLERS)}")
    return name


def registered_name(name: str, what: Literal["robot", "controller"], flag: str) -> str:
    """:func:`_registered`'s answer; else a one-line :class:`ConfigError` naming ``flag`` (``--robot``)."""
    try:
        return _registered(name, what)
    except ValueError as error:
        raise ConfigError(f"{flag}: {error}") from None


class SensorFaultConfig(StrictModel):
    """A sensor glitch: for ``duration_s`` from ``at_s`` one reading is NaN or jumps.

    ``reading`` names a field of :class:`poise.types.SensorReadings`;
    ``spike`` adds ``magnitude`` to every entry of it.
    """

    reading: Literal["joint_positions_rad", "joint_velocities_rad_s", "imu_quat", "imu_gyro_rad_s",
                     "imu_acc_m_s2", "foot_forces_n", "foot_torques_nm"] = "imu_gyro_rad_s"
    kind: Literal["nan", "spike"] = "nan"
    at_s: Real = Field(default=1.0, ge=0)
    duration_s: Real = Field(default=0.05, gt=0, le=60)
    magnitude: Real = Field(default=1.0, description="added by a spike, in the reading's unit")


class MismatchConfig(StrictModel):
    """How the simulated robot differs from the controller's model (the controller is not told).

    Each factor scales the simulated model only: ``mass_scale`` every robot
    body's mass and inertia; ``com_height_scale`` the height of every body's
    CoM above the soles in the standing posture (a robot carrying its weight
    higher or lower); ``friction_scale`` the floor's and soles' friction;
    ``stiffness_scale`` the joint servos' stiffness and damping.
    """

    mass_scale: Real = Field(default=1.0, ge=0.3, le=3.0)
    com_height_scale: Real = Field(default=1.0, ge=0.5, le=1.5)
    friction_scale: Real = Field(default=1.0, ge=0.05, le=5.0)
    stiffness_scale: Real = Field(default=1.0, ge=0.2, le=10.0)


class SensorNoiseConfig(StrictModel):
    """Gaussian noise (standard deviations) on every sample, and a delay, of the readings."""

    encoder_rad: Real = Field(default=0.0, ge=0, le=0.1)
    encoder_velocity_rad_s: Real = Field(default=0.0, ge=0, le=5.0)
    imu_angle_rad: Real = Field(default=0.0, ge=0, le=0.1, description="orientation error per axis")
    gyro_rad_s: Real = Field(default=0.0, ge=0, le=1.0)
    force_n: Real = Field(default=0.0, ge=0, le=50.0)
    torque_nm: Real = Field(default=0.0, ge=0, le=5.0)
    delay_s: Real = Field(default=0.0, ge=0, le=0.1, description="every reading arrives this late (s)")


class Scenario(StrictModel):
    """One run."""


    name: str = "run"
    description: str = ""
    robot: str = Field(default="coman", description="a built-in robot's name or a robot spec file's path;"
                                                    " stored as the file's absolute path")
    controller: str = "open-loop"
    duration_s: Real = Field(default=5.0, gt=0, le=600,
                             description="simulated time (s); a robot not at rest on its feet then goes on until it"
                                         " is, or falls (poise.sim.falls.FallLimits.rest_wait_s)")
    physics_dt_s: Real = Field(default=0.001, gt=0, le=0.005, description="physics time step (s)")
    control_dt_s: Real = Field(default=0.005, gt=0, le=0.05, description="control period (s)")
    push: PushConfig | None = None
    ball: BallConfig | None = None
    sensor_fault: SensorFaultConfig | None = None
    robust_strength: Real | None = Field(default=None, ge=0.0, le=1.0,
                                          description="override of the EPSAC controllers' SVD-extension strength")
    robust_mode: Literal["robust", "nominal", "matched"] | None = Field(
        default=None,
        description="every EPSAC loop robust (the SVD extension at robust_strength, default 1), nominal (strength 0)"
                    " or matched (the nominal G with the move penalty that gives the robust loop's first move);"
                    " unset: each loop's own setting")
    actuation: Literal["series-elastic", "stiff"] = Field(
        default="series-elastic",
        description="the joints: the robot's own servos carrying the commanded motion's torque, or stiff position "
                    "servos tracking the IK's joint targets alone (the paper's simulation assumption)")
    mismatch: MismatchConfig = Field(default_factory=MismatchConfig)
    sensors: SensorNoiseConfig = Field(default_factory=SensorNoiseConfig)
    seed: Whole = Field(default=0, ge=0, le=MAX_SEED)

    @field_validator("robot")
    @classmethod
    def _known_robot(cls, name: str) -> str:
        return _registered(name, "robot")

    @field_validator("controller")
    @classmethod
    def _known_controller(cls, name: str) -> str:
        return _registered(name, "controller")

    @model_validator(mode="after")
    def _periods(self) -> "Scenario":
        ratio = self.control_dt_s / self.physics_dt_s
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise FieldProblem(
                "control_dt_s",
                f"must be a whole multiple of physics_dt_s ({self.physics_dt_s:g} s) (got {self.control_dt_s:g})",
            )
        if self.duration_s < self.control_dt_s:
            raise FieldProblem("duration_s", f"must hold at least one control period: in [{self.control_dt_s:g}, 600] s"
                                             f" with control_dt_s = {self.control_dt_s:g} s (got {self.duration_s:g})")
        return self

    @model_validator(mode="after")
    def _controller_drives_these_joints(self) -> "Scenario":
        from poise.control.registry import CONTROLLERS

        accepted = CONTROLLERS[self.controller].actuations
        if self.actuation not in accepted:
            raise FieldProblem("actuation", f"controller {quote(self.controller)} drives {' or '.join(accepted)}"
                                            f" joints only (got {quote(self.actuation)})")
        return self

    @model_validator(mode="after")
    def _robust_settings_agree(self) -> "Scenario":
        if self.robust_mode == "nominal" and self.robust_strength is not None:
            raise FieldProblem("robust_strength", "is not used with robust_mode 'nominal' (strength 0 in every loop);"
                                                  " leave it out, or use robust_mode 'robust' or 'matched'")
        return self

    @model_validator(mode="after")
    def _disturbances_inside_the_run(self) -> "Scenario":
        for name in ("push", "ball", "sensor_fault"):
            section = getattr(self, name)
            if section is not None and section.at_s >= self.duration_s:
                low = _lower_bound(type(section), "at_s")
                raise FieldProblem(f"{name}.at_s", f"must be before the run ends: in [{low:g}, {self.duration_s:g})"
                                                   f" s with duration_s = {self.duration_s:g} s (got {section.at_s:g})")
        return self

    @property
    def substeps(self) -> int:
        """Physics steps per control period."""
        return int(round(self.control_dt_s / self.physics_dt_s))

    @property
    def disturbance_direction_deg(self) -> float:
        """The direction metrics are measured along: the push's, else the ball's, else 0."""
        if self.push is not None:
            return self.push.direction_deg
        if self.ball is not None:
            return self.ball.direction_deg
        return 0.0

    @property
    def disturbance_onset_s(self) -> float:
        """When the first disturbance starts (the run's start if there is none)."""
        onsets = [d.at_s for d in (self.push, self.ball) if d is not None]
        return min(onsets) if onsets else 0.0


def _lower_bound(model: type[BaseModel], field: str) -> float:
    """The ``ge`` bound of a model's field (0 if it has none)."""
    return next((m.ge for m in model.model_fields[field].metadata if getattr(m, "ge", None) is not None), 0.0)


def as_scenario(scenario: object, source: str = "scenario") -> Scenario:
    """A :class:`Scenario` as it is; a mapping of its fields validated (one line naming ``source``); else a ConfigError."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, Mapping):
        return build_scenario(dict(scenario), source)
    raise ConfigError(f"{source}: expected a poise.Scenario or a mapping of its fields, got {type(scenario).__name__}")


def build_scenario(fields: dict, source: str) -> Scenario:
    """Validate a scenario, turning pydantic's report into one line."""
    try:
        return Scenario.model_validate(fields)
    except ValidationError as error:
        raise one_line_error(error, source, Scenario) from None


def _parse_flag(text: str, flag: str, positional: tuple[str, ...], keys: dict[str, str]) -> dict:
    """Parse ``A,B[,key=value…]`` into scenario fields, naming the flag on error."""
    parts = [p.strip() for p in text.split(",") if p.strip()]
    usage = f"{flag}: expected {','.join(p.upper() for p in positional)}[,{'][,'.join(k + '=…' for k in keys)}]"
    if len(parts) < len(positional) or any("=" in p for p in parts[: len(positional)]):
        raise ConfigError(f"{usage}; got {quote(text)}")
    fields: dict[str, object] = {}
    for name, value in zip(positional, parts):
        fields[name] = value
    for part in parts[len(positional) :]:
        key, sep, value = part.partition("=")
        if not sep or key not in keys:
            raise ConfigError(f"{flag}: unknown option {quote(part)}; options: {', '.join(keys)}")
        if keys[key] in fields:
            raise ConfigError(f"{flag}: option '{key}' given twice; give each of {', '.join(keys)} at most once")
        fields[keys[key]] = value
    return fields


def parse_push_flag(text: str) -> dict:
    """``--push PEAK_N,DURATION_S[,shape=half-sine|constant][,body=NAME][,at=T_S][,direction=DEG]``."""
    return _parse_flag(text, "--push", ("peak_n", "duration_s"),
                       {"shape": "shape", "body": "body", "at": "at_s", "direction": "direction_deg", "ramp": "ramp_s"})
    # (a time profile has too many numbers for a flag: give it in a scenario file)


def parse_ball_flag(text: str) -> dict:
    """``--ball MASS_KG,SPEED_M_S[,at=T_S][,direction=DEG][,body=NAME][,radius=M]``."""
    return _parse_flag(text, "--ball", ("mass_kg", "speed_m_s"),
                       {"at": "at_s", "direction": "direction_deg", "body": "body", "radius": "radius_m"})
