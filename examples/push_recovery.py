"""Push COMAN at the neck and compare two controllers, from Python.

Run: python examples/push_recovery.py
"""

from poise.config import build_scenario
import poise

for controller in ("open-loop", "integrated"):
    scenario = build_scenario({
        "controller": controller,
        "duration_s": 5.0,
        "push": {"peak_n": 180.0, "duration_s": 0.1, "body": "neck", "at_s": 1.5},
    }, "example")
    outcome = poise.run(scenario)
    m = outcome.metrics
    status = f"fell ({outcome.result.fall_reason})" if m["fell"] else "stayed up"
    print(f"{controller:>10}: {status}; torso pitch max {m['torso_pitch_max_deg']:.1f}°, "
          f"CoM deviation max {m['com_dev_max_m'] * 100:.1f} cm")
