"""StandCost: the standing task's cost of a rollout, what a sampling planner minimises.

For rollout s of N steps (sample n the state after step n, world frame of
the feet, SI units), with every residual divided by its scale (the size
that costs 1):

.. math::

    J_s = \\frac1N \\sum_n \\Big[
          w_ξ \\frac{‖ξ_n − ξ^*‖^2}{s_ξ^2}
        + w_o \\frac{‖d(ξ_n)‖^2}{s_o^2}
        + w_θ \\frac{(θ_n − θ^*)^2 + (φ_n − φ^*)^2}{s_θ^2}
        + w_h \\frac{\\max(0, h^* − h_n)^2}{s_h^2}
        + w_q \\frac{\\overline{(q_n − q^*)^2}}{s_q^2}
        + w_v \\frac{\\overline{\\dot q_n^2}}{s_v^2}
        + w_f \\frac{\\overline{‖p_{f,n} − p_{f,0}‖_{xy}^2 + l_{f,n}^2}}{s_f^2} \\Big]
        + w_u \\frac{\\overline{(Q − q^*)^2}}{s_u^2}

- ξ = c_xy + ċ_xy/ω, ω = √(g/z_c): the instantaneous capture point, where
  the CoM's ground projection comes to rest (the linear inverted pendulum).
  Its target ξ* is where the CoM stood at the planner's start, as the ZMP
  controller's (:mod:`poise.control.zmp`: the centre of COMAN's feet is 3 cm
  ahead of its ankles, and standing there costs that much forward margin).
- d(ξ): how far ξ lies outside the standing support polygon's box: a capture
  point there means the feet-flat robot falls, whatever it does next; its
  scale is 5 mm so that leaving the feet outweighs every other term.
- θ, φ: the torso's pitch and roll (from its z axis, as the estimator's),
  to their standing values θ*, φ*; h: the pelvis height, penalised below
  its standing height h* only (the fall: a collapse).
- q: the joints, to the standing posture q*; q̇ their rates (damping the plan);
  bars are means over the joints.
- p_f, l_f: each sole site's horizontal position, to where it was at the
  rollout's start, and the height of the sole's lowest corner: the task is
  standing balance, the feet stay put (the estimator assumes it: it anchors
  the base at the loaded feet), so a foot that slides, lifts or steps costs
  as much as 5 mm of it does (a planner left free to do it hopped a foot 4 cm
  aside under a 150 N push at the neck, which the estimator then could not
  follow). Rocking is free: a foot on its toe or heel has a corner on the floor.
- Q: the plan's knots, to the standing posture (effort: the targets' excursion).

The default scales are the sizes a standing robot tolerates: 2 cm of
capture point (a tenth of COMAN's 20 cm foot), 3° of torso tilt, 2 cm of
pelvis drop, 0.2 rad of posture and effort, 2 rad/s of joint speed, 5 mm of
foot motion; every weight is 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.physics import capture_point, pendulum_rate
from poise.types import RobotInfo, RobotState, Trajectories

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StandWeights:
    """Scales (the residual that costs 1, SI units) and weights (dimensionless) of :class:`StandCost`'s terms."""

    capture_point_m: float = 0.02
    outside_support_m: float = 0.005
    tilt_rad: float = math.radians(3.0)
    pelvis_drop_m: float = 0.02
    posture_rad: float = 0.2
    joint_speed_rad_s: float = 2.0
    feet_motion_m: float = 0.005
    effort_rad: float = 0.2
    capture_point: float = 1.0
    outside_support: float = 1.0
    tilt: float = 1.0
    pelvis_drop: float = 1.0
    posture: float = 1.0
    joint_speed: float = 1.0
    feet_motion: float = 1.0
    effort: float = 1.0


class StandCost:
    """The stand task's cost of a batch of rollouts (see the module docstring).

    Args:
        info: what the planner knows of the robot (standing posture, support polygon, CoM height).
        com_target_m: ξ*, (2,) where the capture point should rest (m).
        weights: scales and weights of the terms.
    """

    def __init__(self, info: RobotInfo, com_target_m: FloatArray, weights: StandWeights | None = None) -> None:
        self.weights = weights or StandWeights()
        self.info = info
        self.target = np.asarray(com_target_m, dtype=float)[:2].copy()
        self.omega = pendulum_rate(info.com_height_m)
        polygon = info.support_polygon_m
        self.support_box = np.array([polygon.min(axis=0), polygon.max(axis=0)])

    def terms(self, trajectories: Trajectories, knots: FloatArray, start: RobotState) -> dict[str, FloatArray]:
        """Each weighted term, (S,) per name; their sum is the cost.

        Args:
            trajectories: the rollouts of the S candidates.
            knots: (S, K, nu) the candidates' knots.
            start: the estimate the rollouts started from.
        """
        w, info, traj = self.weights, self.info, self.trajectories_check(trajectories, knots)
        xi = capture_point(traj.com_m[..., :2], traj.com_velocity_m_s[..., :2], self.omega)
        low, high = self.support_box
        outside = np.maximum(xi - high, 0.0) + np.maximum(low - xi, 0.0)
        z = traj.torso_z_axis
        pitch = np.arctan2(z[..., 0], z[..., 2]) - info.standing_torso_pitch_rad
        roll = np.arctan2(-z[..., 1], z[..., 2]) - info.standing_torso_roll_rad
        drop = np.maximum(info.standing_pelvis_m[2] - traj.pelvis_position_m[..., 2], 0.0)
        standing = info.standing_joint_positions_rad
        posture = np.mean((traj.joint_positions_rad - standing) ** 2, axis=-1)
        speed = np.mean(traj.joint_velocities_rad_s**2, axis=-1)
        slide = traj.sole_positions_m[..., :2] - start.sole_positions_m[:, :2]  # horizontal: a foot may rock
        feet = np.mean(np.sum(slide**2, axis=-1) + np.maximum(traj.sole_lift_m, 0.0) ** 2, axis=-1)
        return {
            "capture_point": w.capture_point * np.mean(np.sum((xi - self.target) ** 2, axis=-1), axis=1)
            / w.capture_point_m**2,
            "outside_support": w.outside_support * np.mean(np.sum(outside**2, axis=-1), axis=1)
            / w.outside_support_m**2,
            "tilt": w.tilt * np.mean(pitch**2 + roll**2, axis=1) / w.tilt_rad**2,
            "pelvis_drop": w.pelvis_drop * np.mean(drop**2, axis=1) / w.pelvis_drop_m**2,
            "posture": w.posture * np.mean(posture, axis=1) / w.posture_rad**2,
            "joint_speed": w.joint_speed * np.mean(speed, axis=1) / w.joint_speed_rad_s**2,
            "feet_motion": w.feet_motion * np.mean(feet, axis=1) / w.feet_motion_m**2,
            "effort": w.effort * np.mean((knots - standing) ** 2, axis=(1, 2)) / w.effort_rad**2,
        }

    def __call__(self, trajectories: Trajectories, knots: FloatArray, start: RobotState) -> FloatArray:
        """J_s, (S,): the candidates' costs (dimensionless)."""
        return sum(self.terms(trajectories, knots, start).values())

    @staticmethod
    def trajectories_check(trajectories: Trajectories, knots: FloatArray) -> Trajectories:
        """``trajectories``, if they hold one rollout per candidate plan (else a ValueError)."""
        if trajectories.com_m.shape[0] != knots.shape[0]:
            raise ValueError(f"{trajectories.com_m.shape[0]} rollouts for {knots.shape[0]} candidate plans")
        return trajectories
