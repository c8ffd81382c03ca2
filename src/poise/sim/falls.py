"""One fall classifier for every controller.

The robot has fallen when (checked each control period, from ground truth):

- a robot geom other than the soles touches the floor (a knee, a hand, the
  pelvis: standing balance is lost even if the robot could get up);
- the pelvis drops below ``min_pelvis_height_ratio`` of its standing height
  (a collapse, even without contact yet);
- the torso tilts past ``max_torso_tilt_deg`` in pitch or roll (beyond any
  recoverable lean with the feet flat);
- the run's duration is over with the robot not at rest on its feet, and it
  does not come to rest within ``rest_wait_s`` more (the run goes on until it
  does, or falls on the way; the fall time is then that wait's end). At rest:
  both soles on the floor, each within ``rest_sole_tilt_deg`` of its standing
  orientation, and the capture point ξ = c + ċ/ω (ω = √(g/c_z), horizontal)
  inside the soles' polygon where they are now (a foot may have slid), so the
  robot stops without tipping. A robot balanced on a sole's edge is on a
  knife edge, not standing, and one rocking across its flat soles toward an
  edge is on its way there: where the run happens to end must not decide the
  outcome.

A fall ends the run early and is reported, never raised.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from poise.geometry import convex_hull, signed_distance
from poise.physics import pendulum_rate
from poise.robot.model import RobotModel
from poise.sim.truth import TrueState, TruthProbe


@dataclass(frozen=True)
class FallLimits:
    """Thresholds of the classifier.

    Attributes:
        min_pelvis_height_ratio: of the standing pelvis height; 0.7 is a 15 cm
            drop on COMAN, well past any crouch the controllers command.
        max_torso_tilt_deg: 45°: the CoM of a 0.5 m pendulum is then 0.35 m
            past its ankle, far outside the 0.2 m foot.
        rest_sole_tilt_deg: a sole turned more than this from its standing
            orientation (its normal's angle) is on an edge, not at rest.
        rest_wait_s: how long a run goes on past its duration for a robot not
            at rest to come to rest (s). Measured on the Unitree G1, 360 N for
            0.1 s sideways at the pelvis (97 % of the feet-flat bound): the
            standing posture came to rest on its outer sole's edge, tipped
            12°, the other foot lifted, about 1 s after the push. Pushed to
            the left it stayed there past a 4 s run's end and fell 4.7 s
            after the push; to the right it came down on both feet 2.1 s
            after it (2026-12-25).
    """

    min_pelvis_height_ratio: float = 0.7
    max_torso_tilt_deg: float = 45.0
    rest_sole_tilt_deg: float = 1.0
    rest_wait_s: float = 6.0


class FallClassifier:
    """Decides, from ground truth, whether and why the robot has fallen.

    Args:
        robot: the simulated robot.
        probe: its ground truth.
        standing: its data standing, kinematics computed: the pelvis height and the soles' orientations that
            the limits are taken from.
        limits: the thresholds (default :class:`FallLimits`).
    """

    def __init__(self, robot: RobotModel, probe: TruthProbe, standing: mujoco.MjData,
                 limits: FallLimits | None = None) -> None:
        self.limits = limits or FallLimits()
        self.probe = probe
        self._soles = {f.sole_geom for f in robot.feet}
        # (foot, its sole site's normal standing): the site's z is the sole's normal (FootSpec)
        self._feet = [(f, standing.site_xmat[f.sole_site].reshape(3, 3)[:, 2].copy()) for f in robot.feet]
        self._rest_cos = math.cos(math.radians(self.limits.rest_sole_tilt_deg))
        standing_pelvis_height_m = float(standing.xpos[robot.pelvis][2])
        self._min_height = self.limits.min_pelvis_height_ratio * standing_pelvis_height_m
        self._max_tilt = math.radians(self.limits.max_torso_tilt_deg)
        self._model = robot.model

    def check(self, data: mujoco.MjData, truth: TrueState,
              contacts: list[tuple[int, int]] | None = None) -> str | None:
        """The reason the robot counts as fallen now, or None (``contacts``: the probe's floor contacts)."""
        for _, geom in self.probe.floor_contacts(data) if contacts is None else contacts:
            if geom not in self._soles:
                name = mujoco.mj_id2name(self._model, mujoco.mjtObj.mjOBJ_GEOM, geom) or f"geom {geom}"
                return f"{name} touched the floor"
        if truth.pelvis_height_m < self._min_height:
            return f"pelvis dropped to {truth.pelvis_height_m:.3f} m"
        tilt = max(abs(truth.torso_pitch_rad), abs(truth.torso_roll_rad))
        if tilt > self._max_tilt:
            return f"torso tilted {np.degrees(tilt):.1f} deg"
        return None

    def unrest(self, data: mujoco.MjData, truth: TrueState, contacts: list[tuple[int, int]]) -> str | None:
        """Why the robot is not at rest on its feet now, or None (see the module docstring).

        A sole's tilt is the angle between its normal now and standing (n · n₀ = cos tilt), so a sole that only
        turned about the vertical is still flat.
        """
        touching = {geom for _, geom in contacts}
        for foot, standing_normal in self._feet:
            if foot.sole_geom not in touching:
                return f"{foot.spec.name} sole off the floor"
            cos_tilt = float(data.site_xmat[foot.sole_site].reshape(3, 3)[:, 2] @ standing_normal)
            if cos_tilt < self._rest_cos:
                return f"{foot.spec.name} sole tipped {math.degrees(math.acos(max(cos_tilt, -1.0))):.1f} deg on an edge"
        corners = np.concatenate([foot.sole_corners_in(data)[:, :2] for foot, _ in self._feet])
        omega = pendulum_rate(float(truth.com_m[2]))
        capture = truth.com_m[:2] + truth.com_velocity_m_s[:2] / omega
        outside = -signed_distance(capture, convex_hull(corners))
        if outside > 0.0:
            return f"capture point {1000 * outside:.0f} mm outside the soles"
        return None
