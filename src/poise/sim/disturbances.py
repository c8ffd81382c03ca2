"""Disturbances: pushes (a force profile on a point) and balls (free bodies that collide).

A push applies F(t)·d at a point of a body, d = (cos θ, sin θ, 0) with θ the
direction (0 pushes the robot forward, 90 to its left), through
``xfrc_applied`` as the force and its moment about the body's CoM.
A ball is a free sphere added to the model before it is compiled; it flies
straight (gravity compensated) and reaches the aimed point at its impact time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.config import BallConfig, PushConfig
from poise.errors import UnknownNameError
from poise.geometry import cross3
from poise.robot.spec import RobotSpec

FloatArray = NDArray[np.float64]
BALL_BODY = "poise_ball"
#: The ball starts this long before its impact time (s), at rest until then.
BALL_LEAD_S = 0.1


class UnknownPushPoint(UnknownNameError):
    """A push or ball target that the robot does not have; the message lists the robot's points and bodies."""


def horizontal_direction(direction_deg: float) -> FloatArray:
    """Unit vector (cos θ, sin θ, 0)."""
    theta = math.radians(direction_deg)
    return np.array([math.cos(theta), math.sin(theta), 0.0])


@dataclass(frozen=True)
class PointOnBody:
    """A point fixed in a body: ``offset`` in the body frame (m)."""

    body: int
    offset: FloatArray

    def world(self, data: mujoco.MjData) -> FloatArray:
        """The point's world position."""
        return data.xpos[self.body] + data.xmat[self.body].reshape(3, 3) @ self.offset


def resolve_point(model: mujoco.MjModel, spec: RobotSpec, name: str | None, field: str) -> PointOnBody:
    """A named push point of the spec, or a body's CoM; errors list what exists."""
    name = name or spec.default_push_point
    point = spec.push_points.get(name)
    if point is not None:
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, point.body)
        if point.site is None:
            return PointOnBody(body, model.body_ipos[body].copy())
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, point.site)
        return PointOnBody(body, model.site_pos[site].copy())
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body <= 0 or name == BALL_BODY:
        bodies = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(1, model.nbody)]
        choices = sorted(spec.push_points) + [b for b in bodies if b != BALL_BODY and b not in spec.push_points]
        raise UnknownPushPoint(field, "body", name, choices)
    return PointOnBody(body, model.body_ipos[body].copy())


class Push:
    """A horizontal force with a time profile on a point of the robot."""

    def __init__(self, config: PushConfig, point: PointOnBody) -> None:
        self.config = config
        self.point = point
        self.direction = horizontal_direction(config.direction_deg)
        points = np.array(config.profile if config.profile else [[0.0, 0.0]], dtype=float)
        self._profile = (points[:, 0], points[:, 1])

    def magnitude(self, time_s: float) -> float:
        """|F| at ``time_s`` (N)."""
        c = self.config
        tau = time_s - c.at_s
        if tau < 0.0 or tau >= c.duration_s:
            return 0.0
        if c.shape == "half-sine":
            return c.peak_n * math.sin(math.pi * tau / c.duration_s)
        if c.shape == "profile":
            times, fractions = self._profile
            return c.peak_n * float(np.interp(tau, times, fractions, left=0.0, right=0.0))
        if c.ramp_s > 0.0:
            return c.peak_n * min(1.0, tau / c.ramp_s, (c.duration_s - tau) / c.ramp_s)
        return c.peak_n

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData) -> FloatArray:
        """Write the force for ``data.time`` into ``xfrc_applied``; returns it (N)."""
        magnitude = self.magnitude(float(data.time))
        body = self.point.body
        if magnitude == 0.0:
            data.xfrc_applied[body] = 0.0
            return np.zeros(3)
        force = magnitude * self.direction
        lever = self.point.world(data) - data.xipos[body]
        data.xfrc_applied[body, :3] = force
        data.xfrc_applied[body, 3:] = cross3(lever, force)
        return force


def add_ball(spec: mujoco.MjSpec, config: BallConfig) -> None:
    """Add the ball to a model spec (before compiling): a free sphere.

    Contact: contype 1 and conaffinity 0 make it collide with the robot's
    geoms (conaffinity 1) but not with the floor; solref (5 ms, damping ratio
    0.2) makes the impact partly elastic, like a rubber ball. Gravity
    compensation keeps its flight straight and level.
    """
    body = spec.worldbody.add_body(name=BALL_BODY, pos=[0.0, 0.0, -5.0], gravcomp=1.0)
    # Explicit inertia (the robot's models may not infer it from geoms): a solid sphere, 2/5·m·r².
    body.explicitinertial = True
    body.ipos = [0.0, 0.0, 0.0]  # must be set: left alone, the compiler put the CoM at -pos
    body.mass = config.mass_kg
    body.inertia = [0.4 * config.mass_kg * config.radius_m**2] * 3
    body.add_freejoint(name=f"{BALL_BODY}_joint")
    body.add_geom(
        name=f"{BALL_BODY}_geom", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[config.radius_m, 0.0, 0.0],
        rgba=[0.85, 0.15, 0.1, 1.0], contype=1, conaffinity=0, condim=3,
        solref=[0.005, 0.2], friction=[0.5, 0.005, 0.0001],
    )
    for key in spec.keys:
        key.qpos = list(key.qpos) + [0.0, 0.0, -5.0, 1.0, 0.0, 0.0, 0.0]
        key.qvel = list(key.qvel) + [0.0] * 6


class Ball:
    """Launches the ball so that its centre would reach the aimed point at its impact time."""

    def __init__(self, config: BallConfig, model: mujoco.MjModel, target: PointOnBody) -> None:
        self.config = config
        self.target = target
        self.direction = horizontal_direction(config.direction_deg)
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, BALL_BODY)
        joint = int(model.body_jntadr[body])
        self.body = body
        self._qpos = int(model.jnt_qposadr[joint])
        self._dof = int(model.jnt_dofadr[joint])
        self.launched = False

    @property
    def launch_time_s(self) -> float:
        """When the ball starts flying."""
        return self.config.at_s - BALL_LEAD_S

    def place(self, data: mujoco.MjData) -> None:
        """Put the ball at rest at its launch point (the aimed point as it is now, minus the flight)."""
        start = self.target.world(data) - self.direction * self.config.speed_m_s * BALL_LEAD_S
        data.qpos[self._qpos : self._qpos + 3] = start
        data.qpos[self._qpos + 3 : self._qpos + 7] = [1.0, 0.0, 0.0, 0.0]
        data.qvel[self._dof : self._dof + 6] = 0.0

    def update(self, data: mujoco.MjData) -> None:
        """Launch when the time has come."""
        if not self.launched and data.time >= self.launch_time_s - 1e-12:
            data.qvel[self._dof : self._dof + 3] = self.direction * self.config.speed_m_s
            self.launched = True

    def momentum(self, data: mujoco.MjData) -> FloatArray:
        """The ball's linear momentum (N·s)."""
        return self.config.mass_kg * data.qvel[self._dof : self._dof + 3]
