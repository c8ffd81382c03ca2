#!/usr/bin/env python
"""Speed of the simulation and the closed loop, per controller, measured in one run.

    python benchmarks/bench_loop.py [--quick]

Sections (each prints a Markdown table to stdout; progress goes to stderr):

1. *Physics only*: ``mj_step`` steps per second of the COMAN model
   (``src/poise/robot/assets/coman.xml``) standing at its keyframe, one thread,
   in timed blocks of 2 000 steps (each block from the keyframe after 300
   untimed settling steps).
2. *Closed loop*: every registered controller, the paper push at the pelvis
   (180 N half-sine, 0.1 s, at 1.5 s), 5 s. Per round and controller two runs:
   a plain ``poise.run`` (real-time factor, the log's estimator_us,
   controller_us, ik_us) and an instrumented ``poise.run`` in which the
   simulator module's ``mujoco`` is a proxy that times ``mj_step1``,
   ``mj_step2`` and ``mj_step`` (the physics of each control period) and
   ``Epsac.step`` is wrapped (the EPSAC loops' own time per tick). Rounds are
   interleaved over the controllers.
3. *IK*: ``LegIK.solve`` on the pelvis/torso references the integrated
   controller produced in section 2 (warm-started tick to tick, as in the
   loop), against mink on the same problem (``mink.solve_ik`` with FrameTasks
   for the pelvis pose and both soles, a PostureTask holding the waist, arms
   and neck, solver ``daqp``, the joint limits as one ``ConfigurationLimit``
   built once, damping λ² = 1e-8 as LegIK's), iterated until LegIK's
   tolerances are met (1e-6 m, 1e-5 rad on both soles and the pelvis) or 20
   iterations (LegIK's cap); also with a single iteration per tick (the usual
   mink control loop), and with ``limits=None``, for which ``solve_ik``
   builds a new ``ConfigurationLimit`` on every call.
   Routes are interleaved in blocks of ticks on the same references.
4. *Memory*: max RSS of ``poise run --controller integrated --push 180,0.1
   --duration 5`` in a subprocess (``/usr/bin/time -v`` if present, and
   ``getrusage(RUSAGE_CHILDREN)``).
5. *Profile*: one integrated run under cProfile, the top 8 functions by
   tottime, per tick.

Micro-timings use ``time.perf_counter_ns`` with the garbage collector off
after a warm-up. The process is pinned to the less busy of the CPUs and,
before each timed section, waits (bounded) for the other CPU to be idle; the
other CPU's load during each section is reported. On a shared machine the
absolute numbers move between runs: compare the ratios measured in one run.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import io
import os
import pstats
import re
import resource
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from machine import machine_facts

import poise.sim.simulator as simulator_module
from poise.config import build_scenario
from poise.control.registry import CONTROLLERS
from poise.epsac import Epsac
import poise
from poise.robot.ik import LegIK
from poise.rotations import rotation_error
from poise.types import BodyReference
from poise.robot.model import RobotModel
from poise.robot.registry import load_robot
from poise.robot.servo import ServoCommand

ROOT = Path(__file__).resolve().parents[1]
MODEL_XML = ROOT / "src" / "poise" / "robot" / "assets" / "coman.xml"
PUSH = {"peak_n": 180, "duration_s": 0.1, "at_s": 1.5, "body": "pelvis"}
DURATION_S = 5.0
PERIOD_S = 0.005
SUBSTEPS = 5

# The project's aims.
AIM_REAL_TIME = 20.0  # closed loop ≥ 20× real time on one core
AIM_COMPUTE_OVER_PHYSICS = 0.5  # estimator + IK + controller ≤ half of the physics
AIM_EPSAC_US = 100.0  # the integrated controller's four EPSAC loops per tick
AIM_TICK_FRACTION = 0.5  # the whole tick well under half the period
AIM_RSS_MB = 300.0
AIM_LOOP_OVER_PHYSICS = 0.5  # issue 13: the closed loop at ≥ half the speed of MuJoCo alone (same model, same run)

MINK_TOL_M, MINK_TOL_RAD, MINK_MAX_ITER = 1e-6, 1e-5, 20

clock = time.perf_counter_ns


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- quiet machine


def _cpu_times() -> dict[int, tuple[int, int, int]]:
    """Per CPU (busy, total, steal) jiffies from /proc/stat (busy includes steal)."""
    out = {}
    try:
        with open("/proc/stat") as f:
            for line in f:
                m = re.match(r"cpu(\d+)\s+(.*)", line)
                if m:
                    v = [int(x) for x in m.group(2).split()]
                    idle = v[3] + (v[4] if len(v) > 4 else 0)
                    out[int(m.group(1))] = (sum(v) - idle, sum(v), v[7] if len(v) > 7 else 0)
    except OSError:
        pass
    return out


def busy_between(a: dict, b: dict, column: int = 0) -> dict[int, float]:
    return {c: (b[c][column] - a[c][column]) / max(1, b[c][1] - a[c][1]) for c in a if c in b}


def _own_cpu_s() -> float:
    """CPU time of this process and its waited-for children (s)."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def cpu_busy(interval_s: float = 0.5) -> dict[int, float]:
    a = _cpu_times()
    time.sleep(interval_s)
    return busy_between(a, _cpu_times())


class Machine:
    """Pins the process to the less busy CPU; waits for the other one to be idle."""

    def __init__(self, max_wait_s: float, wait_budget_s: float) -> None:
        self.max_wait_s = max_wait_s
        self.wait_budget_s = wait_budget_s
        self.waited_s = 0.0
        self.core: int | None = None
        busy = cpu_busy()
        if hasattr(os, "sched_setaffinity") and len(busy) > 1:
            allowed = os.sched_getaffinity(0)
            candidates = {c: u for c, u in busy.items() if c in allowed}
            if candidates:
                self.core = min(candidates, key=candidates.get)
                os.sched_setaffinity(0, {self.core})
        self.others = [c for c in busy if c != self.core]
        log(f"CPU load at start {', '.join(f'cpu{c} {u:.0%}' for c, u in busy.items())}; "
            f"pinned to cpu{self.core}" if self.core is not None else "not pinned")
        self._start: dict[int, tuple[int, int, int]] = {}

    def wait_quiet(self, threshold: float = 0.2) -> float:
        """Wait (bounded per call and in total) until the other CPUs are below ``threshold`` busy."""
        started = time.monotonic()
        deadline = started + min(self.max_wait_s, max(0.0, self.wait_budget_s))
        while True:
            busy = cpu_busy()  # this process sleeps meanwhile: all of it is other jobs
            other = max(busy.values(), default=0.0)
            if other < threshold or time.monotonic() > deadline:
                self.wait_budget_s -= time.monotonic() - started
                self.waited_s += time.monotonic() - started
                return other
            time.sleep(1.0)

    def begin(self) -> float:
        before = self.wait_quiet()
        self._start = _cpu_times()
        self._self_start = _own_cpu_s()
        return before

    def other_load(self) -> tuple[float, float]:
        """(load of the other CPU, load of other jobs on this CPU incl. steal) since ``begin``."""
        now = _cpu_times()
        busy = busy_between(self._start, now)
        other = max((busy.get(c, 0.0) for c in self.others), default=0.0)
        if self.core is None or self.core not in now:
            return other, 0.0
        jiffies = max(1, now[self.core][1] - self._start[self.core][1])
        hz = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
        own = (_own_cpu_s() - self._self_start) * hz / jiffies
        return other, max(0.0, busy[self.core] - own)


# --------------------------------------------------------------------------- 1. physics only


def physics_block(model: mujoco.MjModel, data: mujoco.MjData, steps: int = 2000) -> float:
    """Steps per second of one timed block of ``mj_step`` from the keyframe (after 300 untimed settling steps)."""
    step = mujoco.mj_step
    mujoco.mj_resetDataKeyframe(model, data, 0)
    for _ in range(300):
        step(model, data)
    gc.collect()
    gc.disable()
    t0 = clock()
    for _ in range(steps):
        step(model, data)
    elapsed = clock() - t0
    gc.enable()
    return steps / (elapsed / 1e9)


def physics_only(quick: bool) -> dict:
    model = mujoco.MjModel.from_xml_path(str(MODEL_XML))
    data = mujoco.MjData(model)
    blocks, steps = (5, 2000) if quick else (20, 2000)
    rates, contacts = [], []
    for block in range(blocks + 1):  # block 0 is the warm-up
        rate = physics_block(model, data, steps)
        contacts.append(data.ncon)
        if block:
            rates.append(rate)
    rates = np.array(rates)
    return {
        "nq": model.nq, "nv": model.nv, "nu": model.nu, "ngeom": model.ngeom,
        "timestep": model.opt.timestep,
        "integrator": mujoco.mjtIntegrator(model.opt.integrator).name.removeprefix("mjINT_"),
        "solver": mujoco.mjtSolver(model.opt.solver).name.removeprefix("mjSOL_"),
        "cone": mujoco.mjtCone(model.opt.cone).name.removeprefix("mjCONE_"),
        "ncon": int(np.median(contacts)), "blocks": blocks, "steps": steps,
        "rate_median": float(np.median(rates)), "rate_min": float(rates.min()), "rate_max": float(rates.max()),
        "height": float(data.qpos[2]),
    }


# --------------------------------------------------------------------------- 2. closed loop


def scenario(name: str):
    return build_scenario({"duration_s": DURATION_S, "push": dict(PUSH), "controller": name}, "bench_loop")


class Instrument:
    """Times the simulator's physics calls and every Epsac.step, per control tick."""

    def __init__(self) -> None:
        self.physics: list[int] = []  # ns per tick (mj_step1 + mj_step2 + the other mj_steps)
        self.epsac: list[int] = []  # ns per tick in Epsac.step
        self.wall: list[int] = []  # ns from one mj_step1 to the next
        self._tick_start: int | None = None
        self.epsac_calls = 0

    def new_tick(self, now: int) -> None:
        if self._tick_start is not None:
            self.wall.append(now - self._tick_start)
        self._tick_start = now
        self.physics.append(0)
        self.epsac.append(0)

    def __enter__(self) -> "Instrument":
        real, inst = mujoco, self

        class TimedMujoco:
            def __getattr__(self, name: str):  # everything else passes through
                return getattr(real, name)

            @staticmethod
            def mj_step1(m, d):  # noqa: ANN001
                t0 = clock()
                inst.new_tick(t0)
                real.mj_step1(m, d)
                inst.physics[-1] += clock() - t0

            @staticmethod
            def mj_step2(m, d):  # noqa: ANN001
                t0 = clock()
                real.mj_step2(m, d)
                inst.physics[-1] += clock() - t0

            @staticmethod
            def mj_step(m, d):  # noqa: ANN001
                t0 = clock()
                real.mj_step(m, d)
                inst.physics[-1] += clock() - t0

        self._saved_mujoco = simulator_module.mujoco
        simulator_module.mujoco = TimedMujoco()
        self._saved_step = Epsac.step
        original = self._saved_step

        def timed_step(mpc, *args, **kwargs):  # noqa: ANN001, ANN202
            t0 = clock()
            u = original(mpc, *args, **kwargs)
            if inst.epsac:
                inst.epsac[-1] += clock() - t0
            inst.epsac_calls += 1
            return u

        Epsac.step = timed_step
        return self

    def __exit__(self, *exc: object) -> None:
        simulator_module.mujoco = self._saved_mujoco
        Epsac.step = self._saved_step


@dataclass
class LoopStats:
    name: str
    rtf: list[float] = field(default_factory=list)  # plain runs
    rtf_instrumented: list[float] = field(default_factory=list)
    fell: list[float | None] = field(default_factory=list)
    estimator_us: list[np.ndarray] = field(default_factory=list)
    controller_us: list[np.ndarray] = field(default_factory=list)
    ik_us: list[np.ndarray] = field(default_factory=list)
    ticks: int = 0
    physics_us: list[np.ndarray] = field(default_factory=list)
    epsac_us: list[np.ndarray] = field(default_factory=list)
    wall_us: list[np.ndarray] = field(default_factory=list)  # instrumented, per tick
    compute_us_inst: list[np.ndarray] = field(default_factory=list)  # est+ctl+ik of the instrumented runs
    epsac_calls_per_tick: float = 0.0
    reference_log: dict | None = None
    other_cpu: list[float] = field(default_factory=list)  # load of the other CPU during each pair of runs
    physics_rtf: list[float] = field(default_factory=list)  # physics alone, a block just before each plain run
    own_cpu_foreign: list[float] = field(default_factory=list)  # other jobs (and steal) on this process's CPU

    def cat(self, key: str) -> np.ndarray:
        return np.concatenate(getattr(self, key))


def closed_loop(rounds: int, machine: Machine) -> tuple[dict[str, LoopStats], tuple[float, float]]:
    stats = {name: LoopStats(name) for name in CONTROLLERS}
    # Warm-up: imports, first compilation of the model, numpy code paths.
    poise.run(scenario("open-loop"))
    model = mujoco.MjModel.from_xml_path(str(MODEL_XML))
    data = mujoco.MjData(model)
    loads = []
    for r in range(rounds):
        for name in CONTROLLERS:
            machine.begin()
            st = stats[name]
            st.physics_rtf.append(physics_block(model, data) * model.opt.timestep)  # side by side with the run
            gc.collect()
            outcome = poise.run(scenario(name))
            res = outcome.result
            st.rtf.append(res.simulated_s / res.wall_time_s)
            st.fell.append(res.fall_time_s)
            L = res.log
            st.estimator_us.append(L["estimator_us"])
            st.controller_us.append(L["controller_us"])
            st.ik_us.append(L["ik_us"])
            if r == 0:
                st.reference_log = {k: L[k].copy() for k in ("pelvis_ref_m", "torso_pitch_ref_rad", "torso_roll_ref_rad")}
            gc.collect()
            with Instrument() as inst:
                res2 = poise.run(scenario(name)).result
            n = len(res2.log["time_s"])
            st.rtf_instrumented.append(res2.simulated_s / res2.wall_time_s)
            st.physics_us.append(np.array(inst.physics[:n]) / 1e3)
            st.epsac_us.append(np.array(inst.epsac[:n]) / 1e3)
            st.wall_us.append(np.array(inst.wall[: n - 1]) / 1e3)
            L2 = res2.log
            st.compute_us_inst.append(L2["estimator_us"] + L2["controller_us"] + L2["ik_us"])
            st.epsac_calls_per_tick = inst.epsac_calls / n
            loads.append(machine.other_load())
            st.other_cpu.append(loads[-1][0])
            st.own_cpu_foreign.append(loads[-1][1])
            log(f"  round {r + 1}/{rounds} {name}: {st.rtf[-1]:.2f}× real time "
                f"(instrumented {st.rtf_instrumented[-1]:.2f}×)" + (f", FELL at {res.fall_time_s:.2f} s" if res.fell else "")
                + f"; other CPU {loads[-1][0]:.0%}, other jobs on this CPU {loads[-1][1]:.0%}")
    return stats, (max(x[0] for x in loads), max(x[1] for x in loads))


# --------------------------------------------------------------------------- 3. IK


def controller_robot() -> RobotModel:
    spec = load_robot("coman")
    return RobotModel(spec, spec.compile())


def references_from(ref_log: dict) -> list[BodyReference]:
    return [BodyReference(pelvis_position_m=np.array(p), torso_pitch_rad=float(a), torso_roll_rad=float(b))
            for p, a, b in zip(ref_log["pelvis_ref_m"], ref_log["torso_pitch_ref_rad"], ref_log["torso_roll_ref_rad"])]


class MinkRoute:
    """mink on LegIK's problem: pelvis pose and both soles as FrameTasks, the rest held by a PostureTask."""

    def __init__(self, robot: RobotModel, max_iterations: int, limits_once: bool = True) -> None:
        import mink

        self.mink = mink
        self.robot = robot
        model = robot.model
        self.max_iterations = max_iterations
        self.configuration = mink.Configuration(model, robot.stand_qpos.copy())
        self.pelvis_task = mink.FrameTask("pelvis", "body", position_cost=1.0, orientation_cost=1.0)
        names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, f.sole_site) for f in robot.feet]
        self.foot_tasks = [mink.FrameTask(n, "site", position_cost=1.0, orientation_cost=1.0) for n in names]
        cost = np.ones(model.nv)  # the free joint's dofs are ignored by the posture task
        for f in robot.feet:
            cost[f.leg_dof] = 0.0  # the legs are fixed by the frame tasks, as in LegIK
        self.posture_task = mink.PostureTask(model, cost=cost)
        self.posture_task.set_target(robot.stand_qpos.copy())
        stand = robot.standing_data()
        self.foot_targets = [(stand.site_xpos[f.sole_site].copy(), stand.site_xmat[f.sole_site].reshape(3, 3).copy())
                             for f in robot.feet]
        for task, (p, R) in zip(self.foot_tasks, self.foot_targets):
            task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(R), p))
        self.tasks = [self.pelvis_task, *self.foot_tasks, self.posture_task]
        # solve_ik(limits=None) builds a ConfigurationLimit on every call (~0.4 ms here); built once it is reused.
        self.limits = [mink.ConfigurationLimit(model)] if limits_once else None
        self.iterations: list[int] = []
        self.position_error: list[float] = []
        self.orientation_error: list[float] = []

    def reset(self) -> None:
        self.configuration.update(self.robot.stand_qpos.copy())

    def _errors(self, p_pelvis: np.ndarray, r_pelvis: np.ndarray) -> tuple[float, float]:
        d = self.configuration.data
        pe = [np.linalg.norm(p_pelvis - d.xpos[self.robot.pelvis])]
        oe = [np.linalg.norm(rotation_error(r_pelvis, d.xmat[self.robot.pelvis].reshape(3, 3)))]
        for f, (p, R) in zip(self.robot.feet, self.foot_targets):
            pe.append(np.linalg.norm(p - d.site_xpos[f.sole_site]))
            oe.append(np.linalg.norm(rotation_error(R, d.site_xmat[f.sole_site].reshape(3, 3))))
        return max(pe), max(oe)

    def solve(self, p_pelvis: np.ndarray, r_pelvis: np.ndarray) -> None:
        mink, cfg = self.mink, self.configuration
        self.pelvis_task.set_target(mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(r_pelvis), p_pelvis))
        iterations = 0
        pos, ori = self._errors(p_pelvis, r_pelvis)
        while iterations < self.max_iterations and not (pos <= MINK_TOL_M and ori <= MINK_TOL_RAD):
            v = mink.solve_ik(cfg, self.tasks, 1.0, "daqp", damping=1e-8, limits=self.limits)
            cfg.integrate_inplace(v, 1.0)
            iterations += 1
            pos, ori = self._errors(p_pelvis, r_pelvis)
        self.iterations.append(iterations)
        self.position_error.append(pos)
        self.orientation_error.append(ori)

    def leg_q(self) -> np.ndarray:
        return np.concatenate([self.configuration.q[f.leg_qpos] for f in self.robot.feet])


def ik_benchmark(ref_log: dict, quick: bool) -> dict:
    import mink  # noqa: F401  (fail early with a clear message if it is missing)

    robot = controller_robot()
    references = references_from(ref_log)
    if quick:
        references = references[: min(len(references), 400)]
    passes = 1 if quick else 3
    block = 50
    leg = LegIK(robot)
    servo = ServoCommand(robot)
    mink_full = MinkRoute(robot, MINK_MAX_ITER)
    mink_one = MinkRoute(robot, 1)
    mink_default = MinkRoute(robot, MINK_MAX_ITER, limits_once=False)
    times = {k: [] for k in ("legik", "servo", "mink", "mink1", "mink_default")}
    leg_iterations, leg_pos, leg_ori, leg_reach = [], [], [], []
    q_diff = []
    pelvis_rot = [leg.pelvis_rotation(r) for r in references]  # the same pelvis target for mink

    last_solution = [None]  # LegIK's latest answer, for the equivalence check

    def legik_block(ks: range, record: bool) -> None:
        for k in ks:
            ref = references[k]
            t0 = clock()
            sol = last_solution[0] = leg.solve(ref)
            t1 = clock()
            servo.targets(sol.qpos, sol.qvel, sol.qacc)
            t2 = clock()
            if record:
                times["legik"].append(t1 - t0)
                times["servo"].append(t2 - t1)
                leg_iterations.append(sol.iterations - 1 if sol.reachable else sol.iterations)  # Newton steps
                leg_pos.append(sol.position_error_m)
                leg_ori.append(sol.orientation_error_rad)
                leg_reach.append(sol.reachable)

    def mink_block(route: MinkRoute, key: str, ks: range, record: bool) -> None:
        for k in ks:
            p = references[k].pelvis_position_m
            t0 = clock()
            route.solve(p, pelvis_rot[k])
            t1 = clock()
            if record:
                times[key].append(t1 - t0)
            else:
                route.iterations.pop(), route.position_error.pop(), route.orientation_error.pop()

    for pass_ in range(passes + 1):  # pass 0 is the warm-up (also the equivalence check)
        record = pass_ > 0
        leg.reset()
        mink_full.reset()
        mink_one.reset()
        mink_default.reset()
        gc.collect()
        gc.disable()
        try:
            for start in range(0, len(references), block):
                ks = range(start, min(start + block, len(references)))
                legik_block(ks, record)
                mink_block(mink_full, "mink", ks, record)
                mink_block(mink_one, "mink1", ks, record)
                mink_block(mink_default, "mink_default", ks, record)
                if not record:
                    q_diff.append(float(np.abs(last_solution[0].qpos[np.concatenate([f.leg_qpos for f in robot.feet])]
                                               - mink_full.leg_q()).max()))
        finally:
            gc.enable()
    us = {k: np.array(v) / 1e3 for k, v in times.items()}
    return {
        "ticks": len(references), "passes": passes, "us": us,
        "leg_iterations": np.array(leg_iterations), "leg_pos": np.array(leg_pos), "leg_ori": np.array(leg_ori),
        "leg_reachable": float(np.mean(leg_reach)),
        "mink_iterations": np.array(mink_full.iterations), "mink_pos": np.array(mink_full.position_error),
        "mink_ori": np.array(mink_full.orientation_error),
        "mink1_pos": np.array(mink_one.position_error), "mink1_ori": np.array(mink_one.orientation_error),
        "mink_default_iterations": np.array(mink_default.iterations),
        "mink_default_pos": np.array(mink_default.position_error),
        "mink_default_ori": np.array(mink_default.orientation_error),
        "q_diff_max": max(q_diff) if q_diff else float("nan"),
    }


# --------------------------------------------------------------------------- 4. memory


def poise_executable() -> list[str]:
    exe = Path(sys.executable).with_name("poise")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("poise")
    return [found] if found else [sys.executable, "-c", "import sys; from poise.cli import main; sys.exit(main())"]


def memory() -> dict:
    command = [*poise_executable(), "run", "--controller", "integrated", "--push", "180,0.1", "--duration", "5"]
    out: dict = {"command": "poise run --controller integrated --push 180,0.1 --duration 5"}
    time_bin = Path("/usr/bin/time")
    if time_bin.exists():
        proc = subprocess.run([str(time_bin), "-v", *command], capture_output=True, text=True, check=False)
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)
        out["time_v_mb"] = int(m.group(1)) / 1024 if m else float("nan")
        out["ok"] = proc.returncode == 0
        out["stdout"] = proc.stdout.strip().splitlines()[:1]
    else:
        proc = subprocess.run(command, capture_output=True, text=True, check=False)
        out["ok"] = proc.returncode == 0
    # getrusage(RUSAGE_CHILDREN) from a small launcher process: a child forked from this (large) process
    # would report this process's RSS at fork time as its own maximum.
    launcher = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:], capture_output=True); "
                "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss); sys.exit(r.returncode)")
    proc = subprocess.run([sys.executable, "-c", launcher, *command], capture_output=True, text=True, check=False)
    try:
        out["rusage_mb"] = int(proc.stdout.split()[-1]) / 1024
    except (IndexError, ValueError):
        out["rusage_mb"] = float("nan")
    out["ok"] = out.get("ok", True) and proc.returncode == 0
    base = subprocess.run([str(time_bin), "-v", sys.executable, "-c", "import poise.experiments.run, poise.cli"]
                          if time_bin.exists() else [sys.executable, "-c", "pass"],
                          capture_output=True, text=True, check=False)
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", base.stderr)
    out["imports_mb"] = int(m.group(1)) / 1024 if m else float("nan")
    return out


# --------------------------------------------------------------------------- 5. profile


def profile_integrated(top: int = 8) -> dict:
    sc = scenario("integrated")
    profiler = cProfile.Profile()
    gc.collect()
    started = time.perf_counter()
    profiler.enable()
    outcome = poise.run(sc)
    profiler.disable()
    wall = time.perf_counter() - started
    ticks = len(outcome.result.log["time_s"])
    st = pstats.Stats(profiler, stream=io.StringIO())
    rows = []
    for (filename, line, func), (cc, nc, tt, ct, callers) in st.stats.items():
        rows.append((tt, ct, nc, filename, line, func))
    rows.sort(reverse=True)
    total_tt = sum(r[0] for r in rows)

    def where(filename: str, line: int, func: str) -> str:
        if filename == "~":
            return func  # a built-in, e.g. <built-in method mujoco._functions.mj_step>
        path = Path(filename)
        try:
            short = str(path.resolve().relative_to(ROOT / "src"))
        except ValueError:
            parts = path.parts
            short = "/".join(parts[parts.index("site-packages") + 1:]) if "site-packages" in parts else path.name
        return f"{short}:{line} {func}"

    return {
        "ticks": ticks, "wall_s": wall, "total_tt_s": total_tt,
        "rows": [(where(f, l, fn), tt / ticks * 1e6, ct / ticks * 1e6, nc / ticks, tt / total_tt)
                 for tt, ct, nc, f, l, fn in rows[:top]],
    }


# --------------------------------------------------------------------------- report


def loop_over_physics(st: LoopStats) -> float:
    """The closed loop's speed over MuJoCo's alone on the same model, median of the runs' ratios."""
    return float(np.median(np.array(st.rtf) / np.array(st.physics_rtf)))


def med_p99(x: np.ndarray) -> str:
    return f"{np.median(x):,.1f} ({np.percentile(x, 99):,.1f})"


def yes(ok: bool) -> str:
    return "**met**" if ok else "**not met**"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke test, numbers are rough)")
    args = parser.parse_args(argv)
    quick = args.quick
    machine = Machine(max_wait_s=5.0 if quick else 60.0, wait_budget_s=20.0 if quick else 600.0)
    loads: dict[str, tuple[float, float]] = {}
    t_start = time.perf_counter()

    log("1. physics only ...")
    machine.begin()
    phys = physics_only(quick)
    loads["physics only"] = machine.other_load()

    rounds = 1 if quick else 5
    log(f"2. closed loop, {len(CONTROLLERS)} controllers × {rounds} rounds ...")
    loop, loads["closed loop"] = closed_loop(rounds, machine)

    log("3. IK: LegIK vs mink ...")
    machine.begin()
    ik = ik_benchmark(loop["integrated"].reference_log, quick)
    loads["IK"] = machine.other_load()

    log("4. memory ...")
    mem = memory()

    log("5. cProfile of one integrated run ...")
    machine.begin()
    prof = profile_integrated()
    loads["profile"] = machine.other_load()
    log(f"done in {time.perf_counter() - t_start:.0f} s, {machine.waited_s:.0f} s of it waiting for the other CPU")

    # ---- 1
    step_us = 1e6 / phys["rate_median"]
    print("\n### Physics only\n")
    print("| model | nq / nv / nu | integrator, solver, cone | timestep | contacts | steps/s median (min – max) | µs per step (best block) | 5 steps (one control period) µs | physics-only real-time factor |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|")
    print(f"| coman.xml at keyframe `stand` | {phys['nq']} / {phys['nv']} / {phys['nu']} | "
          f"{phys['integrator']}, {phys['solver']}, {phys['cone']} | {phys['timestep'] * 1e3:g} ms | {phys['ncon']} | "
          f"{phys['rate_median']:,.0f} ({phys['rate_min']:,.0f} – {phys['rate_max']:,.0f}) | {step_us:.1f} ({1e6 / phys['rate_max']:.1f}) | "
          f"{SUBSTEPS * step_us:.0f} | {phys['rate_median'] * phys['timestep']:.1f}× |")
    print(f"\n{phys['blocks']} blocks of {phys['steps']} `mj_step` calls from the keyframe (after 300 settling "
          f"steps), one thread, Python loop overhead included.")

    # ---- 2
    print("\n### Closed loop per controller\n")
    print(f"{DURATION_S:g} s, push {PUSH['peak_n']} N half-sine {PUSH['duration_s']} s at {PUSH['at_s']} s on the "
          f"pelvis; {rounds} round(s). Real-time factor of the plain runs: median (min – max); "
          "per-tick times from the logs of the plain runs pooled, median (p99) µs; "
          "EPSAC = time inside `Epsac.step` per tick (instrumented runs).\n")
    print("*closed loop / physics only*: each plain run's real-time factor over that of a block of 2,000 `mj_step` "
          "of the same model (alone, standing) timed just before it, median over the rounds.\n")
    print("| controller | fell | real-time factor | closed loop / physics only | estimator_us | controller_us | ik_us (IK + servo) | tick (sum) | EPSAC steps per tick | other CPU / other jobs on this CPU |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, st in loop.items():
        tick = st.cat("estimator_us") + st.cat("controller_us") + st.cat("ik_us")
        fell = ", ".join(f"{t:.2f} s" for t in st.fell if t is not None) or "no"
        epsac = st.cat("epsac_us")
        epsac_cell = f"{med_p99(epsac)} ({st.epsac_calls_per_tick:.0f} calls)" if st.epsac_calls_per_tick else "—"
        rtf = np.array(st.rtf)
        print(f"| {name} | {fell} | {np.median(rtf):.2f} ({rtf.min():.2f} – {rtf.max():.2f}) | {loop_over_physics(st):.3f} | "
              f"{med_p99(st.cat('estimator_us'))} | {med_p99(st.cat('controller_us'))} | {med_p99(st.cat('ik_us'))} | "
              f"{med_p99(tick)} | {epsac_cell} | {np.mean(st.other_cpu):.0%} / {np.mean(st.own_cpu_foreign):.0%} |")

    print("\n### Physics share of the control period\n")
    print("Instrumented runs, mean µs per control period (5 ms). *physics*: `mj_step1` + `mj_step2` + 4 `mj_step`; "
          "*compute*: estimator + controller + IK/servo (the log); *rest of the loop*: sensor reading, ground "
          "truth, log record, disturbances, fall check, timers (the period's wall time minus the two).\n")
    print("| controller | wall per period | physics (median) | compute | rest of the loop | physics share | compute / physics | instrumented / plain real-time factor |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    share = {}
    for name, st in loop.items():
        wall = st.cat("wall_us").mean()
        physics = st.cat("physics_us")
        compute = st.cat("compute_us_inst").mean()
        rest = wall - physics.mean() - compute
        share[name] = (wall, physics.mean(), compute, rest)
        print(f"| {name} | {wall:,.0f} | {physics.mean():,.0f} ({np.median(physics):,.0f}) | {compute:,.0f} | "
              f"{rest:,.0f} | {physics.mean() / wall:.0%} | {compute / physics.mean():.2f} | "
              f"{np.median(st.rtf_instrumented) / np.median(st.rtf):.3f} |")

    # ---- 3
    us = ik["us"]
    base = np.median(us["legik"])
    print("\n### IK: LegIK vs mink\n")
    print(f"{ik['ticks']} references (pelvis position, torso pitch and roll) of the integrated run above, "
          f"solved in sequence, warm-started, {ik['passes']} timed pass(es) after a warm-up pass, routes "
          "interleaved in blocks of 50 ticks. mink: `solve_ik` (FrameTasks pelvis/left sole/right sole, "
          "PostureTask on waist, arms and neck, `daqp`, the model's joint limits as one `ConfigurationLimit` built "
          "once and passed as `limits=`, damping 1e-8 as LegIK's λ²) + "
          f"`integrate_inplace`, iterated until pelvis and soles are within {MINK_TOL_M:g} m and "
          f"{MINK_TOL_RAD:g} rad (LegIK's tolerances) or {MINK_MAX_ITER} iterations.\n")
    print("| route | per tick median (p90, p99) µs | steps per tick mean (max) | worst position / orientation residual | median / LegIK.solve |")
    print("|---|---:|---:|---:|---:|")

    def row(name: str, t: np.ndarray, its: str, resid: str) -> None:
        print(f"| {name} | {np.median(t):,.1f} ({np.percentile(t, 90):,.1f}, {np.percentile(t, 99):,.1f}) | "
              f"{its} | {resid} | {np.median(t) / base:.1f}× |")

    li, mi = ik["leg_iterations"], ik["mink_iterations"]
    row("poise `LegIK.solve`", us["legik"], f"{li.mean():.2f} ({li.max()})",
        f"{ik['leg_pos'].max():.1e} m / {ik['leg_ori'].max():.1e} rad")
    row("mink, to the same residual", us["mink"], f"{mi.mean():.2f} ({mi.max()})",
        f"{ik['mink_pos'].max():.1e} m / {ik['mink_ori'].max():.1e} rad")
    row("mink, 1 iteration per tick", us["mink1"], "1 (1)",
        f"{ik['mink1_pos'].max():.1e} m / {ik['mink1_ori'].max():.1e} rad")
    md = ik["mink_default_iterations"]
    row("mink, same residual, `limits=None` (a ConfigurationLimit built per call)", us["mink_default"],
        f"{md.mean():.2f} ({md.max()})", f"{ik['mink_default_pos'].max():.1e} m / {ik['mink_default_ori'].max():.1e} rad")
    print(f"\nLegIK reached its tolerance on {ik['leg_reachable']:.1%} of the ticks; largest leg-joint difference "
          f"between LegIK's and converged mink's solutions (warm-up pass, at block ends): {ik['q_diff_max']:.1e} rad. "
          f"A *step* is one Newton update for LegIK (its `iterations` minus the final check) and one "
          f"`solve_ik` + `integrate_inplace` for mink. The slow reference (integrated controller, 0.3 mm and "
          f"< 0.1 mrad per tick outside the push) lets most ticks converge in 0 or 1 step.")
    print("\nMedian µs per tick by the number of steps it took (ticks):\n")
    md = ik["mink_default_iterations"]
    counts = sorted(set(li.tolist()) | set(mi.tolist()))
    print("| steps | " + " | ".join(str(c) for c in counts) + " |")
    print("|---|" + "---:|" * len(counts))
    for label, t, its in (("LegIK.solve", us["legik"], li), ("mink", us["mink"], mi),
                          ("mink, `limits=None`", us["mink_default"], md)):
        cells = [f"{np.median(t[its == c]):,.0f} ({(its == c).sum()})" if (its == c).any() else "—" for c in counts]
        print(f"| {label} | " + " | ".join(cells) + " |")
    print("\nWhat the loop's `ik_us` holds (same run, LegIK route):\n")
    print("| part | median (p99) µs |")
    print("|---|---:|")
    print(f"| `LegIK.solve` (configuration, then qvel and qacc) | {med_p99(us['legik'])} |")
    print(f"| `ServoCommand.targets` (RNE + wrench distribution) | {med_p99(us['servo'])} |")
    print(f"| sum | {med_p99(us['legik'] + us['servo'])} |")

    # ---- 4
    print("\n### Memory\n")
    print("| process | max RSS (`/usr/bin/time -v`) | `getrusage(RUSAGE_CHILDREN)` in a small launcher |")
    print("|---|---:|---:|")
    print(f"| `{mem['command']}` | {mem.get('time_v_mb', float('nan')):.0f} MB | {mem['rusage_mb']:.0f} MB |")
    print(f"| `python -c 'import poise.experiments.run, poise.cli'` | {mem['imports_mb']:.0f} MB | |")
    if not mem.get("ok", True):
        print("\n(the run exited with an error)")

    # ---- 5
    print("\n### Where an integrated tick goes (cProfile)\n")
    print(f"One integrated run under cProfile: {prof['ticks']} ticks, {prof['wall_s']:.1f} s "
          f"({prof['wall_s'] / prof['ticks'] * 1e6:,.0f} µs per tick with the profiler's overhead). "
          "Top 8 by own time, per tick:\n")
    print("| function | tottime µs/tick | cumtime µs/tick | calls/tick | share of all tottime |")
    print("|---|---:|---:|---:|---:|")
    for where, tt, ct, nc, frac in prof["rows"]:
        calls = f"{nc:.1f}" if nc >= 0.95 else "1 per run"
        print(f"| `{where}` | {tt:,.1f} | {ct:,.1f} | {calls} | {frac:.0%} |")

    # ---- aims
    integ = loop["integrated"]
    rtf_all = {n: float(np.median(s.rtf)) for n, s in loop.items()}
    worst_rtf = min(rtf_all.values())
    best_rtf = max(rtf_all.values())
    compute_ratio = {n: share[n][2] / share[n][1] for n in share}
    tick_all = {n: np.concatenate([s.cat("estimator_us") + s.cat("controller_us") + s.cat("ik_us")]) for n, s in loop.items()}
    worst_tick_p99 = max(np.percentile(t, 99) for t in tick_all.values())
    worst_tick_med = max(np.median(t) for t in tick_all.values())
    epsac = integ.cat("epsac_us")
    print("\n### Aims\n")
    print("| aim | measured | verdict |")
    print("|---|---|---|")
    print(f"| closed loop ≥ {AIM_REAL_TIME:g}× real time on one core | {worst_rtf:.1f}× – {best_rtf:.1f}× over the controllers "
          f"(integrated {rtf_all['integrated']:.1f}×); physics alone allows {phys['rate_median'] * phys['timestep']:.1f}× | "
          f"{yes(worst_rtf >= AIM_REAL_TIME)} |")
    ratio = loop_over_physics(integ)
    print(f"| closed loop ≥ {AIM_LOOP_OVER_PHYSICS:g}× the speed of the physics alone (issue 13) | integrated "
          f"{ratio:.3f}× (over the controllers {min(map(loop_over_physics, loop.values())):.3f} – "
          f"{max(map(loop_over_physics, loop.values())):.3f}) | {yes(ratio >= AIM_LOOP_OVER_PHYSICS)} |")
    print(f"| estimator + IK + controller ≤ ½ physics | compute / physics {min(compute_ratio.values()):.2f} – "
          f"{max(compute_ratio.values()):.2f} (integrated {compute_ratio['integrated']:.2f}) | "
          f"{yes(max(compute_ratio.values()) <= AIM_COMPUTE_OVER_PHYSICS)} |")
    print(f"| integrated: four EPSAC loops < {AIM_EPSAC_US:g} µs per tick | `Epsac.step` × {integ.epsac_calls_per_tick:.0f}: "
          f"median {np.median(epsac):.0f} µs, p99 {np.percentile(epsac, 99):.0f} µs; whole controller_us median "
          f"{np.median(integ.cat('controller_us')):.0f} µs | "
          f"{yes(np.median(epsac) < AIM_EPSAC_US)} (median){'' if np.percentile(epsac, 99) < AIM_EPSAC_US else ', not at p99'} |")
    print(f"| whole tick well under ½ period ({AIM_TICK_FRACTION * PERIOD_S * 1e6:,.0f} µs) | estimator + controller + IK: "
          f"worst median {worst_tick_med:,.0f} µs, worst p99 {worst_tick_p99:,.0f} µs; with the physics and the rest, "
          f"wall per period {max(s[0] for s in share.values()):,.0f} µs (worst mean) | "
          f"{yes(max(s[0] for s in share.values()) < AIM_TICK_FRACTION * PERIOD_S * 1e6)} |")
    print(f"| peak memory < {AIM_RSS_MB:g} MB | {mem.get('time_v_mb', mem['rusage_mb']):.0f} MB | "
          f"{yes(mem.get('time_v_mb', mem['rusage_mb']) < AIM_RSS_MB)} |")

    print("\nLoad of the other CPU and of other jobs (and steal) on this one, worst over each timed section (this process pinned to "
          f"cpu{machine.core}): " + ", ".join(f"{k} {v[0]:.0%} / {v[1]:.0%}" for k, v in loads.items())
          + f" (waited {machine.waited_s:.0f} s in all for it to be idle)"
          + (". Quick run: rough numbers." if quick else "."))
    print("\n```\n" + machine_facts(("numpy", "mujoco", "mink", "qpsolvers", "daqp")) + "\n```")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
