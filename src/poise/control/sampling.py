"""SamplingPlanner: sampling-based predictive control of the whole body on joint splines.

Every ``replan_every`` control periods, from the estimated state:

1. the nominal plan is the last plan shifted to now (:meth:`JointSpline.shifted`);
2. S candidates: the nominal itself, the return to the standing posture (what
   the open loop commands), and S − 2 perturbed nominals Q + σ·N_q·ε, ε ~ N(0, I)
   per knot from the planner's own seeded generator, N_q the joint directions
   that keep both soles still (:meth:`RolloutModel.stance_basis`: independent
   noise on every joint makes the legs fight, the feet slide, and no draw
   beat standing still, measured after a 180 N push), each clipped to the
   joints' ranges. Every candidate starts at the nominal's first knot, the
   reference commanded now: the servo targets never jump at a new plan (a
   jump of σ on every joint at every plan, 15 N·m through a 300 N·m/rad
   spring, made the robot hop under a 150 N push);
3. each candidate is rolled out over the horizon on the controller's model
   (:class:`~poise.control.whole_body.RolloutModel`) and scored by the stand
   task's cost (:class:`~poise.control.stand_cost.StandCost`);
4. the plan becomes what the subclass makes of the candidates and their costs
   (:class:`~poise.control.predictive_sampling.PredictiveSampling`: the best;
   :class:`~poise.control.mppi.Mppi`: their cost-weighted mean).

Between plans the joints follow the plan: the reference of period i is the
plan at the period's end, the moment a rollout step of the plan took it at.

The rollouts are the cost of it: S × (N + 1) model steps per plan (16 × 81
at the defaults), far more than the 5 ms control period allows: on this
project's 2-vCPU machine, measured while it ran other jobs (load average
6–9, 2026-12-15), a plan took 125 ms (median wall time; 73 ms at the 10th
percentile) and about 75 ms of CPU, and a 3 s run 42 s (23 s of CPU). The
simulator waits for the plan, so the closed loop is what it would be on a
machine fast enough to run it in real time: an *offline baseline*, not a
controller this machine could run on a robot at this rate. Its planning
time is each planning tick's ``controller_us`` in the log
(``controller_time_max_us`` in the metrics).

Seeded: the generator restarts from ``seed`` at every reset, so a run
repeats bit for bit (the rollouts do not depend on their thread count).
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from poise.control.joint_spline import JointSpline
from poise.control.stand_cost import StandCost, StandWeights
from poise.control.whole_body import WholeBodyPlanner
from poise.types import JointReference, RobotInfo, RobotState

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SamplingParams:
    """A sampling planner's settings.

    Attributes:
        horizon_s: T (s); 0.4 s is almost twice COMAN's pendulum time 1/ω = √(z_c/g) ≈ 0.22 s: the
            capture point's motion after a push is in view.
        knots: K, knots of the joint spline over T (4: one every 0.13 s, a move per pendulum time).
        samples: S, candidates per plan (the nominal and the return to standing among them).
        noise_rad: σ, the standard deviation of a knot's perturbation along each stance direction (rad; the
            directions are orthonormal over the floating base and the joints together, so a joint's own
            deviation is at most σ, 3°).
        replan_every: control periods from one plan to the next (2: a plan every 10 ms at 5 ms; measured on
            COMAN under 170 N for 0.1 s at the neck, a plan every 20 ms fell where one every 10 ms stood).
        seed: of the candidates' generator, restarted at every reset.
        cost: the stand task's scales and weights.
    """

    horizon_s: float = 0.4
    knots: int = 4
    samples: int = 16
    noise_rad: float = 0.05
    replan_every: int = 2
    seed: int = 0
    cost: StandWeights = field(default_factory=StandWeights)

    def __post_init__(self) -> None:
        if self.samples < 3:
            raise ValueError(f"samples must be at least 3 (the nominal, the standing posture, one draw); got"
                             f" {self.samples}")
        if self.replan_every < 1:
            raise ValueError(f"replan_every must be at least 1 control period; got {self.replan_every}")
        if not self.noise_rad >= 0.0:
            raise ValueError(f"noise_rad must be ≥ 0; got {self.noise_rad}")


class SamplingPlanner(WholeBodyPlanner):
    """Sampling-based MPC over joint splines (see the module docstring); subclasses choose the update.

    Args:
        params: settings (default SamplingParams()).

    Attributes:
        knots: (K, nu) the current plan (rad).
        last_costs: (S,) the candidates' costs at the last plan (the nominal first, the standing posture second).
        plans: plans made so far this run.
    """

    def __init__(self, params: SamplingParams | None = None) -> None:
        super().__init__()
        self.params = params or SamplingParams()

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        p = self.params
        self.spline = JointSpline(p.horizon_s, p.knots, self.rollouts.step_s)
        self.cost = StandCost(info, state.com_m[:2], p.cost)
        self._rng = np.random.default_rng(p.seed)
        self._standing = np.tile(info.standing_joint_positions_rad, (p.knots, 1))
        self._low, self._high = info.joint_range_rad[:, 0], info.joint_range_rad[:, 1]
        self.knots = self._standing.copy()
        self._plan_time_s = state.time_s
        self._periods_since_plan = p.replan_every  # the first step plans
        self.last_costs = np.zeros(p.samples)
        self.plans = 0

    def _step(self, state: RobotState) -> JointReference:
        if self._periods_since_plan >= self.params.replan_every:
            self._plan(state)
            self._periods_since_plan = 0
        self._periods_since_plan += 1
        assert self.info is not None
        position, rate = self.spline.at(self.knots, state.time_s - self._plan_time_s + self.info.ts)
        return JointReference(position, rate)

    def candidates(self, nominal: FloatArray, basis: FloatArray) -> FloatArray:
        """(S, K, nu): the nominal, the return to the standing posture, and S − 2 nominals perturbed along
        ``basis`` (nu, m), within the joints' ranges; all start at the nominal's first knot (the reference now)."""
        p = self.params
        noise = self._rng.standard_normal((p.samples - 2, nominal.shape[0] - 1, basis.shape[1]))
        batch = np.repeat(nominal[None], p.samples, axis=0)
        batch[1, 1:] = self._standing[1:]
        batch[2:, 1:] += p.noise_rad * np.einsum("jm,skm->skj", basis, noise)
        return np.minimum(np.maximum(batch, self._low), self._high)

    def _plan(self, state: RobotState) -> None:
        nominal = self.spline.shifted(self.knots, state.time_s - self._plan_time_s)
        batch = self.candidates(nominal, self.rollouts.stance_basis(state))
        positions, rates = self.spline.evaluate(batch)
        trajectories = self.rollouts.rollout(state, positions, rates)
        self.last_costs = self.cost(trajectories, batch, state)
        self.knots = self.update(batch, self.last_costs)
        self._plan_time_s = state.time_s
        self.plans += 1

    @abstractmethod
    def update(self, candidates: FloatArray, costs: FloatArray) -> FloatArray:
        """The new (K, nu) plan from the (S, K, nu) candidates and their (S,) costs."""
