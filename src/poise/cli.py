"""The `poise` command line.

Every failure caused by the user's input ends with one line on stderr
(``poise: error: <field>: <what is accepted>``) and exit status 2, with no
traceback and no partial output left behind.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from poise import __version__
from poise.argument_parser import OneLineParser, usage_error
from poise.errors import PoiseError, clip

#: Exit status when the reader of stdout went away (``poise describe | head``): 128 + SIGPIPE, as a shell reports it.
EXIT_BROKEN_PIPE = 141


class UsageError(PoiseError):
    """Bad input from the user: reported as one line, exit status 2."""


class _Progress:
    """Progress of a long command on stderr: a tqdm bar on a terminal, else a plain line per step done.

    A log file or a CI job gets ``reproduce: 5/48 tasks done (12 s)`` lines
    instead of a bar's carriage returns.
    """

    def __init__(self, label: str, total: int, unit: str) -> None:
        self.label, self.unit, self.started = label, unit, time.perf_counter()
        self.bar = None
        if sys.stderr.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit=unit, file=sys.stderr, leave=False)

    def __call__(self, done: int, total: int) -> None:
        if self.bar is not None:
            self.bar.total = total
            self.bar.n = done
            self.bar.refresh()
        else:
            sys.stderr.write(f"{self.label}: {done}/{total} {self.unit}s done ({time.perf_counter() - self.started:.0f} s)\n")
            sys.stderr.flush()

    def close(self) -> None:
        """Remove the bar (plain lines stay)."""
        if self.bar is not None:
            self.bar.close()


def _cmd_demo(args: argparse.Namespace) -> int:
    from poise.demo import plot_demo, run_demo, summary
    from poise.io import check_output_dir

    path = check_output_dir(args.out) / "demo.png"
    result = run_demo()
    plot_demo(result, path)
    print(summary(result, path))
    return 0


def _scenario_from_args(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    """The scenario file (if any) with the flags laid over it, validated."""
    from poise.config import BallConfig, PushConfig, build_scenario, parse_ball_flag, parse_push_flag, registered_name
    from poise.validation import load_yaml, validate_section

    fields: dict = {}
    source = "scenario"
    if args.scenario is not None:
        fields = dict(load_yaml(Path(args.scenario)))
        source = str(args.scenario)
    if args.robot is not None:
        fields["robot"] = registered_name(args.robot, "robot", "--robot")
    for flag, key in (("controller", "controller"), ("duration", "duration_s"), ("seed", "seed"),
                      ("actuation", "actuation")):
        value = getattr(args, flag)
        if value is not None:
            fields[key] = value
    if args.push is not None:
        fields["push"] = validate_section(PushConfig, parse_push_flag(args.push), "--push").model_dump()
    if args.ball is not None:
        fields["ball"] = validate_section(BallConfig, parse_ball_flag(args.ball), "--ball").model_dump()
    return build_scenario(fields, source)


def _describe_disturbance(scenario) -> str:  # type: ignore[no-untyped-def]
    parts = []
    if scenario.push is not None:
        p = scenario.push
        parts.append(f"push {p.peak_n:g} N {p.shape} {p.duration_s:g} s at {p.body or 'the default point'}, "
                     f"{p.direction_deg:g}°, t = {p.at_s:g} s ({p.impulse_ns:.1f} N·s)")
    if scenario.ball is not None:
        b = scenario.ball
        parts.append(f"ball {b.mass_kg:g} kg at {b.speed_m_s:g} m/s, {b.direction_deg:g}°, impact t = {b.at_s:g} s")
    return "; ".join(parts) or "no disturbance"


def _require_video() -> None:
    """A one-line UsageError unless the video extra is installed (checked before any work)."""
    from poise.experiments.video import VideoUnavailable, require_video_extra

    try:
        require_video_extra()
    except VideoUnavailable as error:
        raise UsageError(f"--video: {error}") from None


def _video_path(text: str | None) -> Path | None:
    """``--video FILE``, checked before any work: a writable file name and the video extra installed."""
    if text is None:
        return None
    from poise.experiments.video import VIDEO_SUFFIXES
    from poise.io import check_output_file

    path = check_output_file(text, "--video", VIDEO_SUFFIXES)
    _require_video()
    return path


def _cmd_run(args: argparse.Namespace) -> int:
    from poise.experiments.run import metrics_record, write_run
    from poise.loop import run
    from poise.io import check_output_dir
    from poise.robot.registry import load_robot

    scenario = _scenario_from_args(args)
    load_robot(scenario.robot)  # a spec file's problems before any output
    out = check_output_dir(args.out) if args.out is not None else None
    video = _video_path(args.video)
    if args.view and not os.environ.get("DISPLAY") and sys.platform.startswith("linux"):
        raise UsageError("--view: no display here (DISPLAY is not set); use --video FILE.mp4 to render headless")
    progress = _progress_bar(scenario.duration_s) if sys.stderr.isatty() and not args.json else None
    outcome = run(scenario, progress)
    if progress is not None:
        progress.close()  # type: ignore[attr-defined]
    if video is not None:  # before --out: a video that fails leaves no --out set behind
        from poise.experiments.video import VideoUnavailable, write_video

        try:
            write_video(outcome.result, video)
        except VideoUnavailable as error:
            raise UsageError(f"--video: {error}") from None
    if out is not None:
        write_run(outcome, out)
    if args.view:
        _view(outcome)
    record = metrics_record(outcome)
    if args.json:
        print(json.dumps(record))
        if video is not None:
            sys.stderr.write(f"wrote {video}\n")  # stdout carries the JSON object alone
        return 0
    result, m = outcome.result, outcome.metrics
    status = f"FELL at {result.fall_time_s:.2f} s ({result.fall_reason})" if result.fell else "stayed up"
    settle = "—" if record["com_settling_time_s"] is None else f"{m['com_settling_time_s']:.2f} s"
    print(f"{scenario.robot} / {scenario.controller}, {_describe_disturbance(scenario)}: {status}")
    print(f"  torso pitch max {m['torso_pitch_max_deg']:.2f}°, roll max {m['torso_roll_max_deg']:.2f}°, "
          f"CoM deviation max {m['com_dev_max_m'] * 100:.1f} cm, settling {settle}, "
          f"final offset {m['com_final_offset_m'] * 1000:.1f} mm, ZMP margin min {m['zmp_margin_min_m'] * 1000:.1f} mm")
    print(f"  {record['sensor_fault_samples']} faulty sensor samples, {record['target_guard_samples']} guarded joint-target"
          f" periods; {m['qp_infeasible_samples']} infeasible QP samples, tick {m['tick_time_median_us']:.0f} µs median, "
          f"controller {m['controller_time_max_us'] / 1000:.1f} ms longest, "
          f"{m['real_time_factor']:.2f}× real time" + (f"; wrote {out}" if out is not None else ""))
    if video is not None:
        print(f"wrote {video}")
    return 0


def _progress_bar(duration_s: float):  # type: ignore[no-untyped-def]
    from tqdm import tqdm

    bar = tqdm(total=round(duration_s, 3), unit="sim s", file=sys.stderr, leave=False,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")

    def update(t: float) -> None:
        bar.n = min(round(t, 3), bar.total)
        bar.refresh()

    update.close = bar.close  # type: ignore[attr-defined]
    return update


def _view(outcome) -> None:  # type: ignore[no-untyped-def]
    """Replay the run in MuJoCo's interactive viewer."""
    import time

    import mujoco
    import mujoco.viewer

    from poise.sim.simulator import build_models

    result = outcome.result
    model = build_models(result.scenario)[0].model
    data = mujoco.MjData(model)
    with mujoco.viewer.launch_passive(model, data) as viewer:
        for qpos in result.log["qpos"]:
            if not viewer.is_running():
                break
            data.qpos[:] = qpos
            mujoco.mj_forward(model, data)
            viewer.sync()
            time.sleep(result.scenario.control_dt_s)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from poise.experiments.reproduce import clear_outputs, plan, run_all, task_count, write_outputs
    from poise.io import check_output_dir

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be at least 1 (got {args.workers})")
    if args.baselines and args.quick:
        raise UsageError("--baselines: only a full run maps the capacity (drop --quick)")
    out = check_output_dir(args.out)
    if args.video:
        _require_video()
    clear_outputs(out)  # an interrupted run must not leave an old report looking current
    runs = len({s.model_dump_json() for _, _, s in plan(args.quick)})
    progress = _Progress("reproduce", task_count(args.quick, args.baselines), "task")
    try:
        reproduction = run_all(quick=args.quick, workers=args.workers, progress=progress, baselines=args.baselines)
    finally:
        progress.close()
    written = write_outputs(reproduction, out, quick=args.quick, video=args.video)
    fell = sorted({f"{c} ({f})" for (f, c), o in reproduction.outcomes.items() if o.result.fell})
    print(f"reproduce: {runs} runs in {reproduction.wall_time_s:.0f} s; fell: {', '.join(fell) or 'none'}; "
          f"wrote {out / 'report.html'}, {out / 'results.json'} and {len(written) - 2} figures")
    return 0


def _cmd_capacity(args: argparse.Namespace) -> int:
    from poise.config import registered_name
    from poise.experiments.capacity import CapacitySettings, capacity_map, write_capacity
    from poise.io import check_output_dir
    from poise.robot.registry import load_robot

    robot = registered_name(args.robot, "robot", "--robot")  # a spec file: its absolute path, for the workers
    load_robot(robot)  # a spec file's problems before any run
    controllers = [c.strip() for c in args.controller.split(",") if c.strip()]
    if not controllers:
        raise UsageError("--controller: name at least one controller")
    for name in controllers:
        registered_name(name, "controller", "--controller")
    if args.directions < 1 or args.directions > 360:
        raise UsageError(f"--directions: must be in [1, 360] (got {args.directions})")
    constant = args.profile == "constant"
    tolerance = args.tolerance if args.tolerance is not None else (2.0 if constant else 0.5)
    if constant and not (0.1 <= tolerance <= 50.0):
        raise UsageError(f"--tolerance: must be in [0.1, 50] N for a constant push (got {args.tolerance})")
    if not constant and not (0.01 <= tolerance <= 10.0):
        raise UsageError(f"--tolerance: must be in [0.01, 10] N·s (got {args.tolerance})")
    if not (0.01 <= args.duration <= 1.0):
        raise UsageError(f"--duration: must be in [0.01, 1] s (got {args.duration})")
    if not (0.1 <= args.hold <= 30.0):
        raise UsageError(f"--hold: must be in [0.1, 30] s (got {args.hold})")
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: must be at least 1 (got {args.workers})")
    if args.body is not None and not args.body.strip():
        raise UsageError("--body: give a push point or body name (got an empty one)")
    out = check_output_dir(args.out)
    settings = CapacitySettings(profile=args.profile, duration_s=args.duration, hold_s=args.hold, body=args.body,
                                tolerance_ns=tolerance, tolerance_n=tolerance)
    if args.body is not None:  # validate the push point before any run
        from poise.config import build_scenario
        from poise.sim.disturbances import resolve_point
        from poise.sim.simulator import build_models

        controller_robot = build_models(build_scenario({"robot": robot}, "--robot"))[1]
        resolve_point(controller_robot.model, controller_robot.spec, args.body, "--body")
    progress = _Progress("capacity", len(controllers) * args.directions, "direction")
    try:
        result = capacity_map(robot, controllers, args.directions, settings, args.workers, progress)
    finally:
        progress.close()
    write_capacity(result, out)
    unit = result["unit"]
    bound = result["finite_push_bound_ns"] if not constant else result["held_force_bound_n"]
    what = "bound for the push at its height" if not constant else "bound held with the CoM over the ankles"
    for name, values in result["controllers"].items():
        print(f"{name}: {min(values):.1f} to {max(values):.1f} {unit} (forward {values[0]:.1f}); "
              f"{what} {min(bound):.1f} to {max(bound):.1f} {unit}")
    print(f"wrote {out / 'capacity.json'} and capacity.png")
    return 0


def _cmd_describe(args: argparse.Namespace) -> int:
    import mujoco

    from poise.config import registered_name
    from poise.robot.info import robot_info
    from poise.robot.model import RobotModel
    from poise.robot.registry import load_robot

    spec = load_robot(registered_name(args.robot, "robot", "--robot"))
    robot = RobotModel(spec, spec.compile())
    info = robot_info(robot, 0.005)
    model = robot.model
    names = lambda kind, n: [mujoco.mj_id2name(model, kind, i) for i in range(n)]  # noqa: E731
    description = {
        "robot": spec.name,
        "mass_kg": robot.mass_kg,
        "dof": model.nu,
        "com_height_m": info.com_height_m,
        "upper_body_mass_kg": spec.upper_mass_kg,
        "lower_body_mass_kg": spec.lower_mass_kg,
        "three_mass_model": {"upper_body_kg": info.upper_body_mass_kg, "leg_at_hip_kg": info.leg_mass_kg,
                             "upper_body_com_from_hip_m": info.upper_body_com_from_hip_m.tolist()},
        "support_polygon_m": info.support_polygon_m.tolist(),
        "sole_x_m": list(spec.feet[0].sole_x_m),
        "sole_y_m": list(spec.feet[0].sole_y_m),
        "push_points": sorted(spec.push_points),
        "bodies": names(mujoco.mjtObj.mjOBJ_BODY, model.nbody)[1:],
        "joints": robot.actuated_joints,
        "sensors": names(mujoco.mjtObj.mjOBJ_SENSOR, model.nsensor),
        "physics_dt_s": model.opt.timestep,
    }
    if args.json:
        print(json.dumps(description))
        return 0
    print(f"{spec.name}: {robot.mass_kg:.2f} kg (upper {spec.upper_mass_kg} kg, lower {spec.lower_mass_kg} kg), "
          f"{model.nu} actuated joints, CoM {info.com_height_m:.3f} m above the soles")
    xs, ys = info.support_polygon_m[:, 0], info.support_polygon_m[:, 1]
    print(f"  support polygon x ∈ [{xs.min():.3f}, {xs.max():.3f}] m, y ∈ [{ys.min():.4f}, {ys.max():.4f}] m")
    print(f"  three-mass model: U_B {info.upper_body_mass_kg:.2f} kg, L_B {info.leg_mass_kg:.2f} kg")
    print(f"  push points: {', '.join(sorted(spec.push_points))} (or any body)")
    print(f"  joints: {', '.join(robot.actuated_joints)}")
    print(f"  sensors: {', '.join(description['sensors'])}")
    return 0


#: The help of every --robot flag.
_ROBOT_HELP = "a built-in robot (coman, g1) or a robot spec file (docs/adding-a-robot.md); default: coman"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every sub-command."""
    parser = OneLineParser(prog="poise", description="Humanoid standing balance with robust EPSAC, simulated in MuJoCo.")
    parser.add_argument("--version", action="version", version=f"poise {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)

    demo = commands.add_parser("demo", help="EPSAC keeps a cart-table's ZMP inside a foot after a 0.3 m/s push")
    demo.add_argument("--out", default="out/demo", help="output directory (default: out/demo)")
    demo.set_defaults(handler=_cmd_demo)

    run = commands.add_parser("run", help="simulate one scenario")
    run.add_argument("scenario", nargs="?", help="scenario YAML file (flags override its fields)")
    run.add_argument("--robot", metavar="NAME|SPEC.yaml", help=_ROBOT_HELP)
    run.add_argument("--controller", help="controller name (default: open-loop)")
    run.add_argument("--push", metavar="PEAK_N,DURATION_S[,shape=half-sine|constant][,body=NAME][,at=T_S][,direction=DEG]")
    run.add_argument("--ball", metavar="MASS_KG,SPEED_M_S[,at=T_S][,direction=DEG][,body=NAME]")
    run.add_argument("--duration", type=float, help="simulated time in seconds (default: 5; a robot not at rest on"
                                                    " its feet then goes on until it is, or falls)")
    run.add_argument("--actuation", choices=("series-elastic", "stiff"),
                     help="the robot's own servos (default) or stiff position servos, the paper's assumption")
    run.add_argument("--seed", type=int, help="random seed (default: 0)")
    run.add_argument("--out", help="write log.npz, scenario.yaml, plot.png and metrics.json here")
    run.add_argument("--json", action="store_true", help="print one JSON object of metrics, nothing else")
    run.add_argument("--video", metavar="FILE.mp4", help="render the run headless (needs the 'video' extra)")
    run.add_argument("--view", action="store_true", help="replay in MuJoCo's interactive viewer (needs a display)")
    run.set_defaults(handler=_cmd_run)

    reproduce = commands.add_parser("reproduce", help="the paper's experiments, figures and report")
    reproduce.add_argument("--out", default="out/reproduce", help="output directory (default: out/reproduce)")
    reproduce.add_argument("--quick", action="store_true", help="the paper's figures only, 3.5 s each (a smoke run)")
    reproduce.add_argument("--workers", type=int, help="processes (default: one per core)")
    reproduce.add_argument("--video", action="store_true", help="also write MP4s of Fig. 5 (needs the 'video' extra)")
    reproduce.add_argument("--baselines", action="store_true",
                           help="also map the capacity and held pushes of dcm and the predictive-sampling planner "
                                "(an offline baseline at ~0.1x real time: about half an hour more on 2 cores; "
                                "not with --quick)")
    reproduce.set_defaults(handler=_cmd_reproduce)

    from poise.experiments.sweep.cli import add_parser as add_sweep_parser

    add_sweep_parser(commands)

    capacity = commands.add_parser("capacity", help="the largest recovered push in every direction")
    capacity.add_argument("--robot", default="coman", metavar="NAME|SPEC.yaml", help=_ROBOT_HELP)
    capacity.add_argument("--controller", default="integrated", help="controller name(s), comma separated")
    capacity.add_argument("--directions", type=int, default=16, help="number of directions (default: 16)")
    capacity.add_argument("--profile", choices=("half-sine", "constant"), default="half-sine",
                          help="a short half-sine push (searched in N·s) or a constant one held --hold s (in N)")
    capacity.add_argument("--duration", type=float, default=0.1, help="half-sine push duration, s (default: 0.1)")
    capacity.add_argument("--hold", type=float, default=2.0, help="how long a constant push is held, s (default: 2)")
    capacity.add_argument("--body", help="push point or body (default: the robot's, the neck)")
    capacity.add_argument("--tolerance", type=float,
                          help="the threshold's resolution: N·s for a half sine (default 0.5), N for a constant push (default 2)")
    capacity.add_argument("--workers", type=int, help="processes (default: one per core)")
    capacity.add_argument("--out", default="out/capacity", help="output directory (default: out/capacity)")
    capacity.set_defaults(handler=_cmd_capacity)

    describe = commands.add_parser("describe", help="the robot model as the controllers see it")
    describe.add_argument("--robot", default="coman", metavar="NAME|SPEC.yaml", help=_ROBOT_HELP)
    describe.add_argument("--json", action="store_true", help="print one JSON object")
    describe.set_defaults(handler=_cmd_describe)
    return parser


def _quiet_stdout() -> None:
    """Point stdout at /dev/null: the reader is gone, and Python's flush at exit must not complain."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass  # stdout is no file (a test's capture): nothing to flush into a closed pipe


def _mujoco_problem() -> str | None:
    """Why MuJoCo cannot be imported, as one line (it reads MUJOCO_GL then), or None if it can."""
    try:
        import mujoco  # noqa: F401
    except Exception as error:  # noqa: BLE001 - an invalid MUJOCO_GL raises RuntimeError, a missing OSMesa AttributeError
        setting = os.environ.get("MUJOCO_GL")
        if setting is None:
            return f"MuJoCo cannot be imported ({clip(str(error))}); reinstall it: pip install --force-reinstall mujoco"
        return (f"MUJOCO_GL={clip(repr(setting))}: MuJoCo cannot start with it ({clip(str(error))});"
                " use MUJOCO_GL=egl (headless), glfw (with a display), or leave it unset")
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `poise` console script.

    Every way out is one line at most: bad input (a file, a flag, a parameter,
    MUJOCO_GL) ``poise: error: …`` (exit 2), Ctrl-C (or SIGTERM during a
    sweep) ``poise: interrupted`` (exit 130), and a reader of stdout that went
    away (``poise describe | head``) nothing at all (exit 141).
    """
    problem = _mujoco_problem()
    if problem is not None:
        return usage_error(problem)
    try:
        args = build_parser().parse_args(argv)
        status = int(args.handler(args))
        sys.stdout.flush()  # a closed pipe is reported here, not at exit
        return status
    except PoiseError as error:
        return usage_error(error)
    except KeyboardInterrupt:
        sys.stderr.write("poise: interrupted\n")
        return 130
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    raise SystemExit(main())
