"""The reference a stabilizer hands the servos: its own plan, pulled toward the measured state.

The paper makes each next reference from the *measured* state,
x_ref = x + ẋ·Ts + a·Ts²/2 (reference/epsac.md): with stiff position servos
the robot is where its last reference put it, and the controller only adds
the step its acceleration a asks for. COMAN's leg joints are springs. A
reference remade from the measured state every period leaves the springs
nothing to push against: the robot becomes a pure torque source driven by
the controller's simple model, and loses the posture's own instant
resistance to a push (measured: a controller that moved only the CoM fell
under pushes the standing posture survived, at the neck and at the pelvis).

A :class:`ReferencePlan` keeps the stabilizer's own trajectory instead and
lets it relax toward the measured one with a time constant τ:

.. math::

    x_p \\leftarrow \\beta\\,(x_p + \\dot x_p T_s + a T_s^2/2) + (1 - \\beta)(x + \\dot x T_s + a T_s^2/2),
    \\qquad \\dot x_p \\leftarrow \\beta(\\dot x_p + a T_s) + (1 - \\beta)(\\dot x + a T_s),

β = e^{−Ts/τ}. For motions faster than τ the servos hold the plan as the
standing posture holds itself; slower ones the plan accepts, which is the
paper's compliance. τ = 0 is the paper's rule exactly. The plan never leads
the measured state by more than ``max_lead``, and on that bound it moves with
the measured state: a joint that cannot follow (a torque limit, a push held
for long) must not wind the plan up. (Measured: with the position bounded but
the velocity free, a push held sideways on the G1 wound the plan's velocity
up until the servos' damping threw the robot over.)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


class ReferencePlan:
    """A planned position and velocity per axis, relaxing toward the measured ones.

    Args:
        time_constant_s: τ (s), ≥ 0; 0 makes every reference from the measured state.
        ts: control period (s), > 0.
        max_lead: the largest |x_p − x_ref(measured)| kept, in the axis' unit (> 0; inf for no limit).
        saturated_time_constant_s: τ for the steps its caller marks ``saturated``
            (a stabilizer: while its ankles are saturated,
            :meth:`~poise.control.base.Stabilizer.ankles_saturated`), ≥ 0;
            None: τ always.
    """

    def __init__(self, time_constant_s: float, ts: float, max_lead: float,
                 saturated_time_constant_s: float | None = None) -> None:
        for name, value in (("time_constant_s", time_constant_s),
                            ("saturated_time_constant_s", saturated_time_constant_s)):
            if value is not None and not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0; got {value!r}")
        if not max_lead > 0.0:
            raise ValueError(f"max_lead must be > 0; got {max_lead!r}")
        self.ts = ts
        self.memory = self._memory(time_constant_s)
        self.saturated_memory = self.memory if saturated_time_constant_s is None else self._memory(
            saturated_time_constant_s)
        self.max_lead = max_lead
        self._position: list[float] | None = None  # the plan, one entry per axis
        self._velocity: list[float] | None = None

    def _memory(self, time_constant_s: float) -> float:
        """β = e^{−Ts/τ} (0 for τ = 0)."""
        return math.exp(-self.ts / time_constant_s) if time_constant_s > 0.0 else 0.0

    def reset(self) -> None:
        """Forget the plan: the next step starts from the measured state."""
        self._position = self._velocity = None

    def step(self, position: FloatArray, velocity: FloatArray, acceleration: FloatArray,
             saturated: bool = False) -> tuple[FloatArray, FloatArray]:
        """The reference (position, velocity) one period ahead under ``acceleration``.

        Plain floats per axis (the axes are one to three numbers, and numpy's
        small-array calls cost more than the arithmetic); the same operations
        in the same order as the formulas above, so the same roundings.

        Args:
            position, velocity: the measured state, one entry per axis.
            acceleration: what the stabilizer applies now, one entry per axis.
            saturated: relax with the saturated time constant this step.
        """
        ts, beta, lead_limit = self.ts, self.saturated_memory if saturated else self.memory, self.max_lead
        plan = None if beta == 0.0 or self._position is None else zip(self._position, self._velocity)
        new_position, new_velocity = [], []
        positions = np.asarray(position, dtype=float).tolist()
        accelerations = np.asarray(acceleration, dtype=float).tolist()  # one per axis, or one for all
        if not isinstance(accelerations, list) or len(accelerations) != len(positions):
            accelerations = np.broadcast_to(accelerations, (len(positions),)).tolist()  # (or numpy's error)
        for x, v, a in zip(positions, np.asarray(velocity, dtype=float).tolist(), accelerations):
            measured_position = x + v * ts + 0.5 * a * ts * ts
            measured_velocity = v + a * ts
            if plan is None:
                new_position.append(measured_position)
                new_velocity.append(measured_velocity)
                continue
            planned_x, planned_v = next(plan)
            planned_position = planned_x + planned_v * ts + 0.5 * a * ts * ts
            planned_velocity = planned_v + a * ts
            lead = (beta * planned_position + (1.0 - beta) * measured_position) - measured_position
            bounded = min(max(lead, -lead_limit), lead_limit)
            new_position.append(measured_position + bounded)
            # at the bound: as measured
            new_velocity.append(measured_velocity if bounded != lead else
                                beta * planned_velocity + (1.0 - beta) * measured_velocity)
        self._position, self._velocity = new_position, new_velocity
        return np.array(new_position), np.array(new_velocity)
