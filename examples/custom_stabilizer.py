"""Write a stabilizer of your own, register it, and run the paper's push on it: metrics for free.

Run: python examples/custom_stabilizer.py

The stabilizer is a capture-point controller on the linear inverted pendulum
(ω = √(g/z)): the capture point ξ = c + ċ/ω diverges as ξ̇ = ω(ξ − p), so a
ZMP p = ξ* + (1 + k)(ξ − ξ*) drives it back to the standing CoM ξ* at the
rate k·ω; the ZMP stays inside the feet, and the CoM accelerates as the
pendulum says, c̈ = ω²(c − p). The base class turns that acceleration into a
pelvis reference; the pipeline does the rest (estimator, IK, servo targets).

Measured (2026-12-15): at 175 N for 0.1 s at the neck it stands where the open
loop falls; at the paper's 180 N it falls where poise's constrained ZMP loop
(EPSAC, a 0.5 s preview of the ZMP bound) stands.
"""

import numpy as np

import poise
from poise.control.plan import ReferencePlan
from poise.physics import pendulum_rate


@poise.register_controller
class CapturePoint(poise.Stabilizer):
    """Capture-point feedback through the ZMP, kept 1 cm inside the feet."""

    name = "capture-point"
    gain = 1.0  # k: the capture point's error decays as e^{−kωt}

    def _start(self, state: poise.RobotState, info: poise.RobotInfo) -> None:
        self.omega = pendulum_rate(info.com_height_m)  # 1/s
        self.target = state.com_m[:2].copy()  # ξ*: where the robot stands (m)
        self.com_plan = ReferencePlan(0.25, info.ts, 0.02)  # keep the posture's stiffness (poise.control.plan)

    def _step(self, state: poise.RobotState) -> poise.BodyReference:
        com, velocity = state.com_m[:2], state.com_velocity_m_s[:2]
        capture = com + velocity / self.omega
        low, high = self.zmp_box(margin_m=0.01)
        zmp = np.clip(self.target + (1.0 + self.gain) * (capture - self.target), low, high)
        return self.com_reference(state, self.omega**2 * (com - zmp))  # c̈ (m/s²)


if __name__ == "__main__":
    # 175 N for 0.1 s at the neck (11.1 N·s): more than the standing posture survives (10.5 N·s forward at the
    # neck, docs/reproduction), less than physics allows (12.1 N·s, push-bounds.md); then the paper's 180 N.
    for peak_n in (175.0, 180.0):
        push = {"peak_n": peak_n, "duration_s": 0.1, "body": "neck", "at_s": 1.5}
        print(f"{peak_n:.0f} N for 0.1 s at the neck:")
        for controller in ("open-loop", "capture-point", "zmp"):
            outcome = poise.run(poise.Scenario(controller=controller, duration_s=4.0, push=push))
            m = outcome.metrics
            status = f"fell ({outcome.result.fall_reason})" if m["fell"] else "stayed up"
            print(f"  {controller:>13}: {status}; torso pitch max {m['torso_pitch_max_deg']:.1f}°, "
                  f"CoM deviation max {m['com_dev_max_m'] * 100:.1f} cm, settling {m['com_settling_time_s']:.2f} s")
