#!/usr/bin/env python
"""Throughput and overhead of `poise sweep` on Dask, measured in one run.

    python benchmarks/bench_sweep.py [--quick]

Sections (Markdown on stdout, progress on stderr):

1. *Machine*: date, CPU, cores, memory, versions.
2. *Throughput*: the same grid (4 controllers × 6 seeds, 2.0 s runs, a 120 N
   half-sine push at the pelvis, a little gyro noise: 24 runs) with 1 and 2
   LocalCluster workers, in interleaved rounds. Each cluster is started and
   warmed (one run per worker) before timing; the time is `run_sweep`'s run
   phase (first submit to last committed row), so it includes scheduling,
   transfer and the SQLite commit of every row, and not the cluster start,
   which is reported apart.
3. *Engine overhead per run*: the same 24 scenarios through
   `poise.run` in this process, one after the other, against the 1-worker
   sweep; and the sweep's run phase against the sum of the tasks' own wall
   times on the worker. Also the cost of one committed INSERT.
4. *Memory*: max RSS of each worker process after the sweeps
   (`getrusage` inside the worker), its RSS when warm and idle, and the
   client's max RSS.
5. *A 1,000-run sweep*: 10 peaks × 10 directions × 10 seeds, 1.0 s runs
   (push at 0.3 s, at the pelvis, tiny encoder and gyro noise so that seeds
   differ), with 2 workers, end to end as `poise sweep --workers 2` does it
   (cluster start included). `--quick`: 100 runs, one throughput round.

On a shared VM the absolute numbers move between runs; the ratios within one
run are what counts.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import UTC, datetime
from pathlib import Path


def log(message: str) -> None:
    sys.stderr.write(f"[bench_sweep] {message}\n")
    sys.stderr.flush()


def machine() -> list[str]:
    import dask
    import distributed
    import mujoco
    import numpy

    import poise

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem_gb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 1e9
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], check=False, capture_output=True,
                                text=True, cwd=Path(__file__).parent, timeout=10).stdout.strip() or "?"
    except OSError:
        commit = "?"
    return [
        f"- date: {datetime.now(UTC):%Y-%m-%d %H:%M} UTC; poise {poise.__version__} (commit {commit})",
        f"- machine: {cpu}, {cores} cores available, {mem_gb:.1f} GB RAM; {platform.platform()}",
        (f"- Python {platform.python_version()}, numpy {numpy.__version__}, MuJoCo {mujoco.__version__},"
        f" dask {dask.__version__}, distributed {distributed.__version__}"),
    ]


def throughput_plan():  # type: ignore[no-untyped-def]
    from poise.experiments.sweep import plan_sweep

    return plan_sweep({
        "name": "bench-throughput", "controllers": ["integrated", "integrated-ni", "zmp", "attitude"],
        "duration_s": 2.0, "push": {"peak_n": 120.0, "duration_s": 0.1, "body": "pelvis", "at_s": 0.5},
        "sensors": {"gyro_rad_s": 0.001}, "grid": {"seed": list(range(6))},
    }, "bench")


def big_plan(quick: bool):  # type: ignore[no-untyped-def]
    from poise.experiments.sweep import plan_sweep

    return plan_sweep({
        "name": "bench-1000", "controller": "integrated", "duration_s": 1.0,
        "push": {"peak_n": 100.0, "duration_s": 0.1, "body": "pelvis", "at_s": 0.3},
        "sensors": {"encoder_rad": 1e-5, "gyro_rad_s": 0.001},
        "grid": {"push.peak_n": [20.0 * (i + 1) for i in range(10)],
                 "push.direction_deg": [36.0 * i for i in range(10)],
                 "seed": list(range(1 if quick else 10))},
    }, "bench")


def _warm() -> int:
    """Run once on a worker: imports, model compilation (the first run's extra cost)."""
    from poise.config import build_scenario
    import poise

    poise.run(build_scenario({"controller": "integrated", "duration_s": 0.2}, "warm"))
    return os.getpid()


def _max_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _rss_mb() -> float:
    import psutil

    return psutil.Process().memory_info().rss / 1e6


def sweep_on_cluster(plan, workers: int, root: Path, memory: dict[str, list[float]]):  # type: ignore[no-untyped-def]
    """One timed sweep on a fresh, warmed LocalCluster; the summary and the cluster start time."""
    import logging

    from distributed import Client, LocalCluster

    from poise.experiments.sweep import run_sweep

    started = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    client = Client(cluster, set_as_default=False)
    startup = time.perf_counter() - started
    try:
        for address in client.nthreads():
            client.submit(_warm, workers=[address], pure=False).result()
        idle = client.run(_rss_mb)
        out = Path(tempfile.mkdtemp(dir=root))
        summary = run_sweep(plan, out, scheduler=cluster.scheduler_address, progress=False)
        peaks = client.run(_max_rss_mb)
        memory["idle"].extend(idle.values())
        memory["peak"].extend(peaks.values())
    finally:
        client.close()
        cluster.close()
    return summary, startup


def insert_cost_ms(root: Path, plan) -> float:  # type: ignore[no-untyped-def]
    """Median time of one INSERT + commit of a full row (ms)."""
    from poise.experiments.columns import scenario_columns
    from poise.experiments.sweep.store import ResultsDB, run_row

    db = ResultsDB(root / "insert.sqlite")
    db.create()
    times = []
    metrics = {"fell": False, "torso_pitch_max_deg": 1.0, "com_settling_time_s": 0.8}
    for i in range(200):
        run = plan.runs[i % len(plan.runs)]
        record = {"status": "ok", "error": None, "parameters": scenario_columns(run.scenario), "metrics": metrics,
                  "poise_version": "bench", "wall_time_s": 1.0, "worker": "bench"}
        row = run_row(run, record) | {"run_id": f"{run.run_id}-{i}"}
        t = time.perf_counter()
        db.insert(row)
        times.append(time.perf_counter() - t)
    db.close()
    return 1000 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one throughput round, a 100-run big sweep")
    args = parser.parse_args()
    import poise
    from poise.experiments.sweep import run_sweep

    root = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    lines = ["# `poise sweep` on Dask", "", *machine(), ""]
    try:
        plan = throughput_plan()
        n = len(plan.runs)
        rounds = 1 if args.quick else 2
        memory: dict[str, list[float]] = {"idle": [], "peak": []}
        results: dict[int, list[tuple[object, float]]] = {1: [], 2: []}
        for r in range(rounds):
            for workers in (1, 2):
                log(f"throughput round {r + 1}/{rounds}, {workers} worker(s), {n} runs")
                results[workers].append(sweep_on_cluster(plan, workers, root, memory))
        log(f"direct: {n} runs of poise.run in this process")
        poise.run(plan.runs[0].scenario)  # warm
        t = time.perf_counter()
        for run in plan.runs:
            poise.run(run.scenario)
        direct_s = time.perf_counter() - t
        insert_ms = insert_cost_ms(root, plan)

        rpm = {w: [60 * n / s.run_phase_s for s, _ in results[w]] for w in results}
        best = {w: max(v) for w, v in rpm.items()}
        lines += [f"## Throughput: {n} runs of 2.0 s (4 controllers × 6 seeds), LocalCluster, {rounds} round(s)", "",
                  ("| workers | run phase (s) | runs/min | speed-up | mean task time on its worker (ms) |"
                  " busy workers (tasks' time / workers × phase) | cluster start (s) |"),
                  "|---:|---:|---:|---:|---:|---:|---:|"]
        for w in (1, 2):
            phases = ", ".join(f"{s.run_phase_s:.1f}" for s, _ in results[w])
            rates = ", ".join(f"{x:.1f}" for x in rpm[w])
            speed = "1.00×" if w == 1 else f"{best[2] / best[1]:.2f}×"
            starts = ", ".join(f"{st:.1f}" for _, st in results[w])
            task = ", ".join(f"{1000 * s.task_time_s / n:.0f}" for s, _ in results[w])
            busy = ", ".join(f"{100 * s.task_time_s / (w * s.run_phase_s):.0f} %" for s, _ in results[w])
            lines.append(f"| {w} | {phases} | {rates} | {speed} | {task} | {busy} | {starts} |")
        task_ratio = (min(s.task_time_s for s, _ in results[2]) / min(s.task_time_s for s, _ in results[1]))
        lines += ["", "Speed-up: best 2-worker rate over best 1-worker rate of this run. One entry per round.",
                  (f"With two workers busy, one run takes {task_ratio:.2f}× as long on its worker as with one"
                  f" (the two vCPUs slow each other down): the most two workers can gain here is"
                  f" {2 / task_ratio:.2f}×."), ""]

        one = min((s for s, _ in results[1]), key=lambda s: s.run_phase_s)
        lines += ["## Engine overhead per run (same 24 scenarios)", "",
                  "| route | total (s) | per run (ms) |", "|---|---:|---:|",
                  f"| `poise.run` in process, serial | {direct_s:.2f} | {1000 * direct_s / n:.0f} |",
                  (f"| sweep, 1 worker: sum of the tasks' own wall time | {one.task_time_s:.2f} |"
                  f" {1000 * one.task_time_s / n:.0f} |"),
                  f"| sweep, 1 worker: run phase | {one.run_phase_s:.2f} | {1000 * one.run_phase_s / n:.0f} |",
                  "",
                  (f"- Dask + SQLite overhead (run phase − tasks' own time): "
                  f"**{1000 * (one.run_phase_s - one.task_time_s) / n:.0f} ms per run**"
                  f" ({100 * (one.run_phase_s - one.task_time_s) / one.run_phase_s:.1f} % of the run phase)."),
                  (f"- 1-worker sweep against the in-process loop: {1000 * (one.run_phase_s - direct_s) / n:+.0f} ms"
                  f" per run ({100 * (one.run_phase_s / direct_s - 1):+.1f} %)."),
                  f"- one committed INSERT of a full row: {insert_ms:.2f} ms (median of 200).", ""]
        lines += ["## Memory", "",
                  f"- worker process, warm and idle: {statistics.median(memory['idle']):.0f} MB RSS (median)",
                  (f"- worker process, max RSS after the sweeps: {max(memory['peak']):.0f} MB"
                  f" (max over {len(memory['peak'])} workers)"),
                  f"- client (scheduler, SQLite, this script) max RSS: {_max_rss_mb():.0f} MB", ""]

        big = big_plan(args.quick)
        log(f"big sweep: {len(big.runs)} runs, 2 workers, end to end")
        out = root / "big"
        cpu0 = resource.getrusage(resource.RUSAGE_SELF)
        summary = run_sweep(big, out, workers=2, progress=False)
        cpu1 = resource.getrusage(resource.RUSAGE_SELF)
        client_cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
        connection = sqlite3.connect(out / "results.sqlite")
        fell, rows = connection.execute("SELECT sum(fell), count(*) FROM runs").fetchone()
        connection.close()
        size_mb = (out / "results.sqlite").stat().st_size / 1e6
        shape = "10 peaks × 10 directions × 1 seed" if args.quick else "10 peaks × 10 directions × 10 seeds"
        lines += [f"## A {len(big.runs)}-run sweep ({shape}, 1.0 s runs), 2 workers, end to end", "",
                  ("| runs | failed | fell | wall (s) | runs/min | cluster start (s) | run phase (s) |"
                  " tasks' own time / (2 × run phase) | client CPU (s) | results.sqlite |"),
                  "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
                  (f"| {rows} | {summary.failed} | {fell} | {summary.wall_time_s:.0f} | {summary.runs_per_minute:.0f} |"
                  f" {summary.startup_s:.1f} | {summary.run_phase_s:.0f} |"
                  f" {100 * summary.task_time_s / (2 * summary.run_phase_s):.0f} % | {client_cpu:.1f} |"
                  f" {size_mb:.2f} MB |"), ""]
    finally:
        shutil.rmtree(root, ignore_errors=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
