"""poise: humanoid standing balance with robust model predictive control (EPSAC).

The user API, importable from ``poise`` itself::

    import poise
    scenario = poise.Scenario(robot="coman", controller="integrated", duration_s=2.0,
                              push={"peak_n": 180, "duration_s": 0.1, "at_s": 0.5})
    outcome = poise.run(scenario)                 # the closed loop and its metrics
    sim = poise.Simulator(scenario)               # or step it yourself
    pipeline = poise.BalancePipeline(sim.robot, controller="integrated")
    readings = sim.reset()
    while not sim.done:
        readings = sim.step(pipeline.step(readings))

Names load on first use, so ``import poise`` (and ``poise.control``,
``poise.epsac``, ``poise.models``, ``poise.types``) never imports MuJoCo.
"""

import importlib as _importlib
import os as _os
import sys as _sys

__version__ = "0.1.0"

#: Exported name → the module that defines it.
_EXPORTS = {
    "Scenario": "poise.config",
    "Simulator": "poise.sim.simulator",
    "RunResult": "poise.sim.simulator",
    "BalancePipeline": "poise.pipeline",
    "run": "poise.loop",
    "RunOutcome": "poise.loop",
    "Stabilizer": "poise.control.base",
    "WholeBodyPlanner": "poise.control.whole_body",
    "make_controller": "poise.control.registry",
    "register_controller": "poise.control.registry",
    "load_robot": "poise.robot.registry",
    "PoiseError": "poise.errors",
    "ConfigError": "poise.errors",
    "SpecError": "poise.errors",
    "UnknownNameError": "poise.errors",
    "BodyReference": "poise.types",
    "IkSolution": "poise.types",
    "JointReference": "poise.types",
    "JointTargets": "poise.types",
    "RobotInfo": "poise.types",
    "RobotSetup": "poise.types",
    "RobotState": "poise.types",
    "SensorReadings": "poise.types",
    "StepReport": "poise.types",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> object:
    """The exported name, from its module (imported now)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'poise' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))

# Headless Linux (no X display): MuJoCo's offscreen rendering needs EGL, chosen
# before mujoco is first imported. A user's own MUJOCO_GL setting wins.
if _sys.platform.startswith("linux") and not _os.environ.get("DISPLAY"):
    _os.environ.setdefault("MUJOCO_GL", "egl")
