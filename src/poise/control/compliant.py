"""`compliant`: COMAN's admittance-based "active compliant stabilizer" (the seed's baseline).

The law of refs [21], [22] of the seed (Li, Tsagarakis, Caldwell; Zhou, Li,
Wang, Tsagarakis, Caldwell, "Stabilization of bipedal walking based on
compliance control", Autonomous Robots 40, 2016), as reference/compliant-stabilizer.md
states it, every control period:

1. each foot's CoP from its ankle F/T sensor, clipped to the foot;
2. the ZMP error ΔZMP = Σ_i (CoP_i − ZMP_d)·Fz_i / (Fz_l + Fz_r), each Fz
   floored at 10 N;
3. ΔZMP through a first-order low-pass at 10 Hz; its derivative the weighted
   average of the last 50 finite differences of the filtered ΔZMP, the newest
   weighted most (linear weights 50, 49, …, 1);
4. the load factor n₁ = Σ FzF_i / (0.9·m·g), clipped to [0, 1.2], with each
   foot's filtered load FzF_i ← FzF_i + (Fz_i − 10 − FzF_i)·Ts;
5. the CoM correction Δx = n₁·(Kx·ΔZMPx + Cx·dΔZMPx/dt),
   Δy = n₁·(Ky·ΔZMPy + Cy·dΔZMPy/dt), clipped to the limits;
6. the commanded hip (pelvis) position is the standing one plus Δ, the torso
   upright; the inverse kinematics does the rest.

What poise's state offers, and how the law is fitted to it:

- Per-foot CoPs: :class:`~poise.types.RobotState` carries the
  combined ZMP (the load-weighted CoP of the feet bearing more than 10 N) and
  the two loads, not each foot's CoP. With both feet above 10 N the
  combination is exact: Σ_i (CoP_i − ZMP_d)·Fz_i / ΣFz = ZMP − ZMP_d. A foot
  below 10 N is left out of the measured ZMP; the law counts it with its load
  floored at 10 N and its (ill-conditioned, hence clipped) CoP: here that CoP
  is taken at the centre of the foot's sole (feet facing +x), the point of the
  sole nearest an unknown CoP on average. The clipping of each CoP to its foot
  becomes the clipping of the combined ZMP to the loaded soles' bounding box
  (exact in x for feet side by side when both CoPs leave their soles past the
  same edge, as a push makes them; a bound that a ZMP measured inside the
  support polygon never reaches otherwise).
- ZMP_d: the ZMP of the robot standing still at reset. The law takes the ZMP
  reference of a walking pattern; standing, the ZMP at rest is the reference
  that makes ΔZMP zero before any push. It is taken as the CoM's ground
  projection at reset (the static ZMP, p = c when c̈ = 0) rather than the
  first F/T sample: that sample precedes any physics step and reads the feet
  unsettled (84 N each of COMAN's 306 N, the ZMP 3.9 mm ahead of where it
  settles within 15 ms); the CoM projection is within 0.6 mm of the settled
  F/T ZMP.
- The load filter starts at its fixed point for a robot standing on both feet,
  FzF_i = m·g/2 − 10 (n₁ ≈ 1.04), as if the stabilizer had been running while
  the robot stood (the reset sample's loads are unsettled, as above): from
  zero, its 1 s time constant (the gain Ts per period) would leave the
  stabilizer at ~80 % of its strength for a push 1.5 s in.
- Pelvis velocity and acceleration are zero: the law commands positions, as
  on COMAN, and the servos hold each commanded posture with the gravity
  torques of that posture (:mod:`poise.robot.servo`); the corrections are
  millimetres. Finite differences of Δ do not work here: Δ follows the
  measured ZMP within a period, and the ankle torques its rates' feed-forward
  makes move that ZMP at once (the CoP shifts by τ/(m·g), and the cart-table's
  own −z_c/g·c̈ term), a loop with a gain ≫ 1 through 1/Ts and 1/Ts².
  Measured without any push: with both differences (velocity and
  acceleration) the robot fell in 0.7 s; with the first difference alone its feet
  chattered off the ground (loads to 0 N) and it crept 4 cm forward in the
  1.5 s before the push.
- The optional vertical admittance (C_z·ż + K_z·z = 1 − ΣFz/(m·g)) is not
  implemented: the pelvis is held at its standing height.

What the law does to a held push (:func:`held_force_share`): the hip moves
*toward* the ZMP error, so a force held at height h, whose moment puts the
ZMP F·h/(m·g) ahead of the CoM, also moves the CoM that way. At rest,
Δ = n₁·K·(p − p_d) and the CoM follows the hip by κ = ∂c/∂p_pelvis, so
p − p_d = (s + h/(m·g))·F / (1 − n₁·K·κ) for a posture that itself yields
s metres per newton: the ZMP reaches the sole's edge at (1 − n₁·K·κ) of the
force that the same posture without the law holds. On COMAN (κ = 0.75,
n₁ = 1.04) that is 0.92 of the open loop's held force forward and backward
(K_x = 0.1) and 0.84 sideways (K_y = 0.2); measured at the pelvis, 2 s
(docs/capacity/coman-held-pelvis-compliant.json, 2026-12-25): 0.92, 0.91 and 0.82. The
authors' gains make it yield by design; the no-harm study's held-push rows
where it falls and the open loop stands are this.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from poise.control.base import Stabilizer
from poise.physics import GRAVITY_M_S2
from poise.types import BodyReference, RobotInfo, RobotState

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CompliantParams:
    """Settings of the compliant stabilizer: the authors' defaults (reference/compliant-stabilizer.md).

    Attributes:
        kx, ky: admittance gains on ΔZMP (dimensionless, below 1 for negative
            feedback): the authors' 0.1 and 0.2.
        cx, cy: gains on dΔZMP/dt (s): the authors' −0.005 and −0.01.
        dx_limits_m, dy_limits_m: the authors' bounds on the correction Δ.
        zmp_cutoff_hz: the authors' 10 Hz low-pass on ΔZMP.
        derivative_window: the authors' 50 finite differences in the derivative.
        load_floor_n: the authors' 10 N floor on each foot's load.
        load_reference_fraction: n₁ = 1 at this fraction of the weight (the authors' 0.9).
        load_factor_max: the authors' upper clip of n₁, 1.2.
    """

    kx: float = 0.1
    ky: float = 0.2
    cx: float = -0.005
    cy: float = -0.01
    dx_limits_m: tuple[float, float] = (-0.2, 0.3)
    dy_limits_m: tuple[float, float] = (-0.15, 0.15)
    zmp_cutoff_hz: float = 10.0
    derivative_window: int = 50
    load_floor_n: float = 10.0
    load_reference_fraction: float = 0.9
    load_factor_max: float = 1.2


def standing_load_factor(params: CompliantParams, mass_kg: float) -> float:
    """n₁ at the load filter's fixed point for a robot standing on both feet: (m·g − 2·floor)/(f·m·g), clipped."""
    weight = mass_kg * GRAVITY_M_S2
    return min(max((weight - 2.0 * params.load_floor_n) / (params.load_reference_fraction * weight), 0.0),
               params.load_factor_max)


def held_force_share(params: CompliantParams, info: RobotInfo) -> tuple[float, float]:
    """(x, y): the share 1 − n₁·K·κ of a held force that the law leaves the posture (see the module docstring).

    The largest force held with the ZMP inside the feet, over the same
    posture's without the law: the steady ZMP offset grows by 1/(1 − n₁·K·κ).
    """
    n1 = standing_load_factor(params, info.mass_kg)
    kappa = info.com_per_pelvis
    return 1.0 - n1 * params.kx * float(kappa[0]), 1.0 - n1 * params.ky * float(kappa[1])


class CompliantStabilizer(Stabilizer):
    """The admittance "active compliant stabilizer" of COMAN's authors, x and y.

    After each step, ``zmp_error_filtered`` (m), ``zmp_error_rate`` (m/s),
    ``load_factor`` (n₁) and ``correction_m`` (Δ, m) hold the law's terms.
    """

    name = "compliant"

    def __init__(self, params: CompliantParams | None = None) -> None:
        super().__init__()
        self.params = params or CompliantParams()
        p = self.params
        # Linear weights, newest (row 0) weighted most: window, window − 1, …, 1.
        weights = np.arange(p.derivative_window, 0, -1, dtype=float)
        self._weights = weights / weights.sum()

    def _start(self, state: RobotState, info: RobotInfo) -> None:
        p = self.params
        self._a = math.exp(-2.0 * math.pi * p.zmp_cutoff_hz * info.ts)
        self.zmp_desired = state.com_m[:2].copy()  # the static ZMP at rest (see the module docstring)
        self._sole_centre = (0.5 * (info.sole_x_m[0] + info.sole_x_m[1]), 0.5 * (info.sole_y_m[0] + info.sole_y_m[1]))
        self._box_of: FloatArray | None = None
        self._box = (0.0, 0.0, 0.0, 0.0)
        self.zmp_error_filtered = np.zeros(2)
        self._diffs = np.zeros((p.derivative_window, 2))  # newest first; at rest, no change
        self.zmp_error_rate = np.zeros(2)
        weight = info.mass_kg * GRAVITY_M_S2
        self.filtered_loads_n = np.full(2, 0.5 * weight - p.load_floor_n)  # the filter's fixed point standing
        self._reference_load_n = p.load_reference_fraction * weight
        self.load_factor = 0.0
        self.correction_m = np.zeros(2)
        pelvis = info.standing_pelvis_m
        self._standing = (float(pelvis[0]), float(pelvis[1]), float(pelvis[2]))

    def _bounding_box(self, polygon: FloatArray) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the polygon (the estimator reuses one array per contact pattern)."""
        if polygon is not self._box_of:
            low, high = polygon.min(axis=0), polygon.max(axis=0)
            self._box_of, self._box = polygon, (float(low[0]), float(high[0]), float(low[1]), float(high[1]))
        return self._box

    def zmp_error(self, state: RobotState) -> tuple[float, float]:
        """ΔZMP (steps 1–2): Σ_i (CoP_i − ZMP_d)·max(Fz_i, 10) / Σ_i max(Fz_i, 10), x and y (m).

        The loaded feet's CoPs enter as their load-weighted mean, the measured
        ZMP, clipped to their soles' bounding box; an unloaded foot's CoP is
        its sole's centre (see the module docstring).
        """
        floor = self.params.load_floor_n
        zx, zy = float(self.zmp_desired[0]), float(self.zmp_desired[1])
        ex = ey = total = loaded_load = 0.0
        loads = state.foot_loads_n
        zmp = state.zmp_m
        measured = math.isfinite(zmp[0]) and math.isfinite(zmp[1])
        for k in range(2):
            load = float(loads[k])
            if load > floor and measured:
                loaded_load += load
                total += load
            else:
                sole = state.sole_positions_m[k]
                ex += (float(sole[0]) + self._sole_centre[0] - zx) * floor
                ey += (float(sole[1]) + self._sole_centre[1] - zy) * floor
                total += floor
        if loaded_load > 0.0:
            polygon = state.support_polygon_m if len(state.support_polygon_m) else self.info.support_polygon_m
            x_min, x_max, y_min, y_max = self._bounding_box(polygon)
            px = min(max(float(zmp[0]), x_min), x_max)
            py = min(max(float(zmp[1]), y_min), y_max)
            ex += (px - zx) * loaded_load
            ey += (py - zy) * loaded_load
        return ex / total, ey / total

    def _step(self, state: RobotState) -> BodyReference:
        p, info = self.params, self.info
        ts = info.ts
        # Step 3: the 10 Hz low-pass, then the weighted mean of the last finite differences.
        ex, ey = self.zmp_error(state)
        previous = self.zmp_error_filtered
        gain = 1.0 - self._a
        filtered = np.array([previous[0] + gain * (ex - previous[0]), previous[1] + gain * (ey - previous[1])])
        self._diffs[1:] = self._diffs[:-1]
        self._diffs[0] = (filtered - previous) / ts
        self.zmp_error_filtered = filtered
        rate = self._weights @ self._diffs
        self.zmp_error_rate = rate
        # Step 4: the load factor from the filtered loads.
        floor = p.load_floor_n
        fzf = self.filtered_loads_n
        fzf += (np.asarray(state.foot_loads_n, dtype=float) - floor - fzf) * ts
        self.load_factor = n1 = min(max(float(fzf[0] + fzf[1]) / self._reference_load_n, 0.0), p.load_factor_max)
        # Step 5: the CoM correction, clipped.
        dx = n1 * (p.kx * float(filtered[0]) + p.cx * float(rate[0]))
        dy = n1 * (p.ky * float(filtered[1]) + p.cy * float(rate[1]))
        dx = min(max(dx, p.dx_limits_m[0]), p.dx_limits_m[1])
        dy = min(max(dy, p.dy_limits_m[0]), p.dy_limits_m[1])
        self.correction_m = np.array([dx, dy])
        # Step 6: the hip is the standing one plus Δ, the torso upright (no rates: see the module docstring).
        x, y, z = self._standing
        return BodyReference(np.array([x + dx, y + dy, z]), info.standing_torso_pitch_rad,
                             info.standing_torso_roll_rad)
