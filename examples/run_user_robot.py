#!/usr/bin/env python
"""Run a balance scenario on a robot described by a spec file.

    python examples/run_user_robot.py examples/talos_urdf.yaml --controller integrated --push-at pelvis
    python examples/run_user_robot.py g1 --controller open-loop --no-push

The push is the paper's (180 N half sine for 0.1 s on the 31.2 kg COMAN) scaled
to the robot's mass, forward, 1 s into the run. Prints the run's metrics as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys

from poise.config import build_scenario, registered_name
from poise.errors import PoiseError
from poise.experiments.run import metrics_record
import poise
from poise.robot.model import RobotModel
from poise.robot.registry import load_robot

PAPER_PEAK_N, PAPER_MASS_KG = 180.0, 31.2


def main(argv: list[str] | None = None) -> int:
    """Load, run, print."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("spec", help="robot spec file (YAML), or a built-in robot's name")
    parser.add_argument("--controller", default="integrated")
    parser.add_argument("--push-at", default=None, help="push point or body (default: the robot's)")
    parser.add_argument("--no-push", action="store_true")
    parser.add_argument("--duration", type=float, default=5.0)
    args = parser.parse_args(argv)
    try:
        robot = registered_name(args.spec, "robot", "spec")  # a file: its absolute path
        spec = load_robot(robot)
        mass = RobotModel(spec, spec.compile()).mass_kg
        fields: dict = {"robot": robot, "controller": args.controller, "duration_s": args.duration}
        if not args.no_push:
            fields["push"] = {"peak_n": PAPER_PEAK_N * mass / PAPER_MASS_KG, "duration_s": 0.1, "at_s": 1.0,
                              "body": args.push_at}
        outcome = poise.run(build_scenario(fields, args.spec))
    except PoiseError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    print(json.dumps({"robot": spec.name, "mass_kg": round(mass, 3), **metrics_record(outcome)}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
