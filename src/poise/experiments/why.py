"""Why a number of ours differs from the paper's: the measured facts of the run behind it.

Every sentence is built from the run's log and the physical bounds of
:mod:`poise.physics`, never written by hand: how and when a robot fell (it
rocked onto one edge of its feet, then over the other), how much of a
torso's turn was the whole body rocking on its soles, whether the feet
still rocked heel to toe when the run ended, how close the
disturbance came to what feet-flat balance can take, what the ball passed to
the robot, and whether the joints needed more torque than the motors have.
"""

from __future__ import annotations

import math
from functools import lru_cache

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.experiments.capacity import SupportGeometry, support_geometry
from poise.experiments.metrics import contact_onset_s
from poise.experiments.run import RunOutcome
from poise.physics import GRAVITY_M_S2, inelastic_landing_share
from poise.sim.simulator import build_models

FloatArray = NDArray[np.float64]


@lru_cache(maxsize=None)
def _geometry(robot: str, body: str | None) -> SupportGeometry:
    return support_geometry(robot, body)


def _after_onset(outcome: RunOutcome) -> slice:
    log, scenario = outcome.result.log, outcome.result.scenario
    onset = contact_onset_s(log, scenario.disturbance_onset_s)
    return slice(int(np.searchsorted(log["time_s"], onset - 1e-9)), None)


def fall_story(outcome: RunOutcome) -> str:
    """How the robot fell: the largest forward and backward torso pitch and which came first."""
    log, result = outcome.result.log, outcome.result
    after = _after_onset(outcome)
    pitch = np.degrees(log["torso_pitch_true_rad"][after] - log["torso_pitch_true_rad"][after.start])
    final = "forward" if pitch[-1] > 0 else "backward"
    first = pitch[min(int(np.argmax(pitch)), int(np.argmin(pitch)))]  # the extreme reached first
    story = f"fell {final} at {result.fall_time_s:.2f} s ({result.fall_reason})"
    if abs(first) > 1.0 and (first > 0) != (pitch[-1] > 0):
        story += (f" after turning {abs(first):.1f}° {'forward' if first > 0 else 'backward'} first: it came back"
                  f" and went over the other edge of its feet ({rebound_energy(outcome)})")
    return story


#: How long before the torso passes upright the energy a landing brings is read (s): the soles are flat then, so
#: it is nearly all kinetic, and the heel has not yet struck (measured on the stiff open loop: 0.22 J of 3.61 J
#: potential, the landing's loss already under way at the crossing).
BEFORE_LANDING_S = 0.01

#: How long after the torso passes upright what the landing left is read (s): the impact is over by then.
AFTER_LANDING_S = 0.015


def _energies(outcome: RunOutcome, model: mujoco.MjModel) -> tuple[FloatArray, FloatArray]:
    """(time (s), mechanical energy above the first sample's (J)) from the logged configurations, in the
    run's simulated ``model``."""
    log = outcome.result.log
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    qpos, time_s = log["qpos"], log["time_s"]
    energy = np.zeros(len(time_s) - 2)
    velocity = np.zeros(model.nv)
    for i in range(1, len(time_s) - 1):  # velocities by central differences of the configurations
        mujoco.mj_differentiatePos(model, velocity, time_s[i + 1] - time_s[i - 1], qpos[i - 1], qpos[i + 1])
        data.qpos[:], data.qvel[:] = qpos[i], velocity
        mujoco.mj_forward(model, data)
        energy[i - 1] = data.energy[0] + data.energy[1]
    return time_s[1:-1], energy - energy[0]


def _inertia_about_com(model: mujoco.MjModel, qpos: FloatArray, direction_deg: float) -> float:
    """The robot's moment of inertia about its CoM (kg·m²) for the horizontal axis u across ``direction_deg``
    (the axis it rocks about under a push that way, exact for a push square to the feet's edge), in configuration
    ``qpos``: uᵀ·I·u, I the sum of MuJoCo's composite inertias (``cinert``, each about its tree's CoM) over the
    robot's bodies (its floating base's subtree, not a ball beside it)."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    root = int(model.jnt_bodyid[0])  # the robot's floating base comes first (a ball is added after it)
    xx, yy, zz, xy, xz, yz = data.cinert[model.body_rootid == root, :6].sum(axis=0)
    inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    angle = math.radians(direction_deg)
    axis = np.array([-math.sin(angle), math.cos(angle), 0.0])
    return float(axis @ inertia @ axis)


def rebound_energy(outcome: RunOutcome) -> str:
    """The rocking's energy: above standing at its first turn, what the landing on the other edge took, and
    what tipping over that edge costs from standing, m·g·(√(z² + d²) − z), d from the CoM to that edge; and what
    a rigid body landing there without a bounce keeps of what it brings (:func:`inelastic_landing_share`, the
    energy :data:`BEFORE_LANDING_S` before the torso passes upright), so whether any landing of a rigid posture
    could stop it."""
    log, scenario, info = outcome.result.log, outcome.result.scenario, outcome.result.info
    model = build_models(scenario)[0].model
    time_s, energy = _energies(outcome, model)
    after = _after_onset(outcome)
    pitch = (log["torso_pitch_true_rad"] - log["torso_pitch_true_rad"][after.start])[1:-1]
    start = max(after.start - 1, 0)
    window = pitch[start:]
    first = start + min(int(np.argmax(window)), int(np.argmin(window)))
    sign = np.sign(pitch[first])
    landing = first + int(np.argmax(np.sign(pitch[first:]) != sign))
    settled = min(landing + int(round(AFTER_LANDING_S / scenario.control_dt_s)), len(energy) - 1)
    body = scenario.push.body if scenario.push is not None else scenario.ball.body
    geometry = _geometry(scenario.robot, body)
    away = scenario.disturbance_direction_deg + (180.0 if sign > 0 else 0.0)
    z, d = info.com_height_m, geometry.reach_m(away)
    barrier = info.mass_kg * GRAVITY_M_S2 * (math.hypot(z, d) - z)
    lost = energy[first] - energy[settled]
    way_back = (f"the way back and the landing on its soles took {lost:.2f} J" if lost >= 0.0 else
                f"on the way back its motors added {-lost:.2f} J")
    before = max(landing - int(round(BEFORE_LANDING_S / scenario.control_dt_s)), first)
    # energy[i] is the configuration qpos[i + 1]'s (central differences)
    inertia = _inertia_about_com(model, log["qpos"][before + 1], scenario.disturbance_direction_deg)
    share = inelastic_landing_share(inertia, info.mass_kg, z, geometry.reach_m(away + 180.0), d)
    story = (f"at its first turn it had {energy[first]:.2f} J above standing; {way_back} and left "
             f"{energy[settled]:.2f} J, against the {barrier:.2f} J that tips it over the other edge, "
             f"{100 * d:.0f} cm from the CoM; a rigid body landing there without a bounce keeps "
             f"{100 * share:.0f} % of the {energy[before]:.2f} J it brings, {share * energy[before]:.2f} J")
    if energy[settled] < barrier:  # it went over all the same: its joints put the rest in
        peak = settled + int(np.argmax(energy[settled:]))
        story += f"; then its joints raised the energy to {energy[peak]:.2f} J by {time_s[peak]:.2f} s"
    return story


def rocking_share(outcome: RunOutcome) -> str:
    """Of the torso's largest pitch, how much was the soles tilting (the body rocking on a foot edge)."""
    log = outcome.result.log
    after = _after_onset(outcome)
    pitch = np.degrees(log["torso_pitch_true_rad"][after] - log["torso_pitch_true_rad"][after.start])
    peak = int(np.argmax(np.abs(pitch)))
    tilt = math.degrees(float(log["support_tilt_est_rad"][after][peak, 0]))
    return (f"at its peak the torso had turned {pitch[peak]:+.1f}°, of which {tilt:+.1f}° was the soles tilting "
            f"(the whole body rocking on its feet)")


#: Soles that swing less than this (deg, half their peak-to-peak tilt) are still.
STILL_SOLES_DEG = 0.25


def late_rocking(outcome: RunOutcome, window_s: float = 1.0) -> str:
    """How the soles moved in the run's last ``window_s``: their tilt's half peak-to-peak in pitch and roll
    (the estimator's ``support_tilt_est_rad``) and its frequency (crossings of the window's mean)."""
    log = outcome.result.log
    time = log["time_s"]
    last = time >= time[-1] - window_s
    tilt = np.degrees(log["support_tilt_est_rad"][last])
    swing = 0.5 * (tilt.max(axis=0) - tilt.min(axis=0))
    if swing.max() < STILL_SOLES_DEG:
        return f"in the run's last {window_s:g} s its soles were still (within ±{STILL_SOLES_DEG:g}°)"
    axis = int(np.argmax(swing))
    centred = tilt[:, axis] - tilt[:, axis].mean()
    crossings = int(np.count_nonzero(np.signbit(centred[1:]) != np.signbit(centred[:-1])))
    window = time[last]
    span = float(window[-1] - window[0])
    return (f"in the run's last {window_s:g} s its soles still rocked ±{swing[0]:.1f}° in pitch and "
            f"±{swing[1]:.1f}° in roll at {0.5 * crossings / span:.1f} Hz (the whole body on the edges of its feet)")


def disturbance_share(outcome: RunOutcome) -> str:
    """The disturbance against feet-flat balance at its height: impulse bound or held-force bound."""
    scenario, info = outcome.result.scenario, outcome.result.info
    if scenario.push is not None:
        push = scenario.push
        geometry = _geometry(scenario.robot, push.body)
        if push.shape == "constant":
            held, held_far = geometry.held_force_bounds_n(push.direction_deg)
            return (f"{push.peak_n:g} N held at the {push.body} is {push.peak_n / held:.0%} of the static limit "
                    f"there with the CoM over the ankles ({held:.0f} N; {held_far:.0f} N with the CoM at the far "
                    f"edge)")
        _, _, bound = geometry.impulse_bounds_ns(push.direction_deg, push.duration_s)
        return (f"the {push.impulse_ns:.1f} N·s push at the {push.body} is {push.impulse_ns / bound:.0%} of the "
                f"feet-flat capture bound at its height ({bound:.1f} N·s)")
    transferred, restitution = ball_transfer(outcome)
    geometry = _geometry(scenario.robot, scenario.ball.body)
    _, bound, _ = geometry.impulse_bounds_ns(scenario.ball.direction_deg, 0.1)
    return (f"the ball passed {transferred:.1f} N·s to the robot (restitution {restitution:.2f}), "
            f"{transferred / bound:.0%} of the feet-flat capture bound at its height ({bound:.1f} N·s for an "
            f"impulse at once; robot {info.mass_kg:.1f} kg)")


def ball_transfer(outcome: RunOutcome) -> tuple[float, float]:
    """(impulse the ball passed to the robot (N·s), restitution e = −v_after/v_before along its flight)."""
    log, ball = outcome.result.log, outcome.result.scenario.ball
    theta = math.radians(ball.direction_deg)
    direction = np.array([math.cos(theta), math.sin(theta), 0.0])
    momentum = log["ball_momentum_ns"] @ direction
    onset = int(np.searchsorted(log["time_s"], contact_onset_s(log, ball.at_s) - 1e-9))
    before = float(momentum[max(onset - 1, 0)])
    after = float(momentum[-1])
    return before - after, -after / before if before else math.nan


def torque_note(outcome: RunOutcome) -> str:
    """A clause if the joints needed more than their motors' torque (stiff joints can), else ''."""
    ratio = float(outcome.metrics.get("joint_torque_peak_ratio", math.nan))
    if not ratio > 1.0:
        return ""
    return f"; its joints needed up to {ratio:.1f}× their motors' torque limit"


def why(metric: str, paper: float | bool, outcome: RunOutcome) -> str:
    """The measured cause of a ``differs`` verdict on ``metric`` of ``outcome`` (the paper says ``paper``)."""
    result, m = outcome.result, outcome.metrics
    facts = []
    if result.fell:
        facts.append(fall_story(outcome))
    elif metric == "fell":
        facts.append(f"stayed up: torso pitch at most {m['torso_pitch_max_deg']:.1f}°, CoM within "
                     f"{100 * m['com_dev_max_m']:.1f} cm")
    elif metric == "torso_pitch_max_deg":
        facts.append(rocking_share(outcome))
    elif metric == "com_settling_time_s":
        margin = 1000 * m["zmp_margin_min_m"]
        edge = f"{margin:.0f} mm inside" if margin >= 0 else f"{-margin:.0f} mm beyond"
        facts.append(f"the CoM moved up to {100 * m['com_dev_max_m']:.1f} cm and the measured ZMP came {edge} the "
                     f"polygon's edge; settled in {m['com_settling_time_s']:.2f} s")
        facts.append(late_rocking(outcome))
    elif metric == "com_final_offset_m":
        facts.append(f"final CoM offset {1000 * m['com_final_offset_m']:+.1f} mm")
    else:
        facts.append(f"the CoM moved up to {100 * m['com_dev_max_m']:.1f} cm")
    facts.append(disturbance_share(outcome))
    return "; ".join(facts) + torque_note(outcome)
