"""Tests of `poise sweep`: plans, real Dask clusters, SQLite rows, kill and resume, bad files."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml

from poise.config import Scenario
from poise.experiments.metrics import TIMING_METRICS
from poise.experiments.columns import scenario_from_row
from poise.experiments.sweep import DB_NAME, SWEEPS, SweepError, load_sweep, main, plan_sweep, run_sweep, sweep_file
from poise.experiments.sweep.figures import study_figures

SWEEP_CLI = [sys.executable, "-m", "poise.experiments.sweep"]


def _rows(db: Path) -> list[dict]:
    connection = sqlite3.connect(db, timeout=10)
    connection.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in connection.execute("SELECT * FROM runs ORDER BY run_index")]
    finally:
        connection.close()


def _count(db: Path) -> int:
    """Rows so far, 0 while the table does not exist yet or is locked."""
    if not db.exists():
        return 0
    try:
        connection = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=1)
        try:
            return connection.execute("SELECT count(*) FROM runs").fetchone()[0]
        finally:
            connection.close()
    except sqlite3.OperationalError:
        return 0


def _seed_sweep(path: Path, seeds: int, duration_s: float = 1.0) -> Path:
    """A sweep of one controller over ``seeds`` seeds with a little sensor noise (distinct runs)."""
    path.write_text(yaml.safe_dump({
        "name": "seeds", "controller": "zmp", "duration_s": duration_s,
        "push": {"peak_n": 100.0, "duration_s": 0.1, "body": "pelvis", "at_s": 0.3},
        "sensors": {"gyro_rad_s": 0.001},
        "grid": {"seed": list(range(seeds))},
    }))
    return path


@pytest.fixture(scope="module")
def tiny_sweep(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    """The shipped tiny sweep, run once on a 2-worker LocalCluster."""
    out = tmp_path_factory.mktemp("tiny")
    summary = run_sweep(load_sweep("tiny"), out, workers=2, progress=False)
    return out, summary


def test_plan_expands_controllers_grid_and_random_draws() -> None:
    """Controllers × grid × draws, aliases resolved, draws in range, shared by every grid point, ids stable."""
    data = {"controllers": ["zmp", "integrated"], "duration": 1.0, "push": {"peak_n": 100, "duration_s": 0.1, "at_s": 0.5},
            "grid": {"peak": [50, 100], "direction": [0, 90]},
            "random": {"draws": 3, "seed": 4, "parameters": {"mismatch.mass_scale": {"lo": 0.8, "hi": 1.2},
                                                             "push.body": ["neck", "pelvis"],
                                                             "seed": {"lo": 0, "hi": 1000}}}}
    plan = plan_sweep(data, "test")
    assert len(plan.runs) == 2 * 2 * 2 * 3
    assert len({r.run_id for r in plan.runs}) == len(plan.runs)
    assert [r.run_id for r in plan_sweep(data, "test").runs] == [r.run_id for r in plan.runs]
    first = plan.runs[0].scenario
    assert (first.controller, first.duration_s, first.push.peak_n, first.push.direction_deg) == ("zmp", 1.0, 50, 0)
    draws = [(r.scenario.mismatch.mass_scale, r.scenario.push.body, r.scenario.seed) for r in plan.runs]
    assert draws[:3] * 8 == draws
    assert all(0.8 <= m <= 1.2 and b in ("neck", "pelvis") and isinstance(s, int) for m, b, s in draws)


def test_local_cluster_sweep_writes_one_row_per_run_with_metrics(tiny_sweep) -> None:  # type: ignore[no-untyped-def]
    """The tiny sweep on 2 LocalCluster workers: 4 rows, parameters and metrics as columns, status ok."""
    out, summary = tiny_sweep
    rows = _rows(out / DB_NAME)
    plan = load_sweep("tiny")
    assert summary.done == 4 and summary.failed == 0 and summary.workers == 2
    assert sorted(r["run_id"] for r in rows) == sorted(r.run_id for r in plan.runs)
    assert {(r["controller"], r["mismatch_mass_scale"]) for r in rows} == {
        (c, m) for c in ("integrated", "zmp") for m in (0.8, 1.2)}
    for row in rows:
        assert row["status"] == "ok" and row["error"] is None
        assert row["push_peak_n"] == 120.0 and row["push_body"] == "pelvis" and row["duration_s"] == 1.5
        # 120 N at the pelvis is far inside both controllers' capacity (the no-harm study): they stand.
        assert row["fell"] == 0 and row["torso_pitch_max_deg"] > 0 and row["com_dev_max_m"] > 0
        assert row["wall_time_s"] > 0 and row["poise_version"]


def test_row_parameters_reproduce_the_run_with_poise_run(tiny_sweep, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A row's columns rebuild its scenario, and `poise run` on it gives the row's metrics."""
    out, _ = tiny_sweep
    row = _rows(out / DB_NAME)[0]
    scenario = Scenario.model_validate_json(row["scenario_json"])
    assert scenario_from_row(row) == scenario.model_copy(update={"name": "run", "description": ""})
    path = tmp_path / "row.yaml"
    path.write_text(yaml.safe_dump(scenario.model_dump()))
    done = subprocess.run([sys.executable, "-m", "poise.cli", "run", str(path), "--json"], check=False,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    metrics = json.loads(done.stdout)
    for name, value in metrics.items():
        if name not in TIMING_METRICS and name in row:
            assert row[name] == (int(value) if isinstance(value, bool) else value), name


def test_study_figures_draw_survival_and_settling_png(tiny_sweep, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """study_figures reads the table and writes a PNG per study."""
    out, _ = tiny_sweep
    (path,) = study_figures(out / DB_NAME, tmp_path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@contextmanager
def _dask_processes(tmp_path: Path, workers: int) -> Iterator[tuple[str, list[subprocess.Popen]]]:
    """A `dask scheduler` and `workers` single-thread `dask worker`s as separate processes on loopback."""
    file = tmp_path / "scheduler.json"
    started: list[subprocess.Popen] = []

    def spawn(module: str, *args: str) -> subprocess.Popen:
        process = subprocess.Popen([sys.executable, "-m", f"distributed.cli.{module}", *args], start_new_session=True,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        started.append(process)
        return process

    try:
        spawn("dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(file))
        deadline = time.monotonic() + 30
        address = None
        while address is None:
            assert time.monotonic() < deadline, "the scheduler did not write its file within 30 s"
            try:
                address = json.loads(file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        worker_processes = [spawn("dask_worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard",
                                  "--host", "127.0.0.1", "--death-timeout", "30") for _ in range(workers)]
        from distributed import Client

        with Client(address, timeout="10s", set_as_default=False) as client:
            client.wait_for_workers(workers, timeout=30)
        yield address, worker_processes
    finally:
        for process in reversed(started):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGTERM)
        for process in started:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=10)


def test_scheduler_flag_uses_an_external_cluster_and_survives_a_killed_worker(tmp_path: Path) -> None:
    """--scheduler against separate scheduler/worker processes; a worker killed mid-sweep loses and doubles nothing."""
    with _dask_processes(tmp_path, workers=2) as (address, worker_processes):
        assert main(["tiny", "--out", str(tmp_path / "tiny"), "--scheduler", address]) == 0
        assert len(_rows(tmp_path / "tiny" / DB_NAME)) == 4

        plan = load_sweep(_seed_sweep(tmp_path / "seeds.yaml", seeds=10))
        out = tmp_path / "seeds"
        box: dict[str, object] = {}
        thread = threading.Thread(target=lambda: box.update(summary=run_sweep(plan, out, scheduler=address,
                                                                              progress=False)))
        thread.start()
        deadline = time.monotonic() + 40
        while _count(out / DB_NAME) < 1 and thread.is_alive():
            assert time.monotonic() < deadline, "no row within 40 s"
            time.sleep(0.02)
        rows_at_kill = _count(out / DB_NAME)
        os.killpg(worker_processes[0].pid, signal.SIGKILL)
        worker_processes[0].wait(timeout=10)
        thread.join(timeout=60)
        assert not thread.is_alive(), "the sweep did not finish within 60 s of the kill"
    rows = _rows(out / DB_NAME)
    assert rows_at_kill < len(plan.runs), "the worker was killed only after the sweep had finished"
    assert box["summary"].lost == 0  # type: ignore[attr-defined]
    assert sorted(r["run_id"] for r in rows) == sorted(r.run_id for r in plan.runs)
    assert all(r["status"] == "ok" for r in rows)


def test_killed_sweep_resumes_to_every_run_once(tmp_path: Path) -> None:
    """Kill the sweep (client and workers) after ≥ 2 rows; --resume completes it with no duplicate."""
    sweep = _seed_sweep(tmp_path / "seeds.yaml", seeds=16)
    out = tmp_path / "out"
    db = out / DB_NAME
    process = subprocess.Popen([*SWEEP_CLI, str(sweep), "--out", str(out), "--workers", "2"], start_new_session=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 40
        while _count(db) < 2:
            assert process.poll() is None, "the sweep ended before it could be killed"
            assert time.monotonic() < deadline, "fewer than 2 rows within 40 s"
            time.sleep(0.02)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
    killed_at = _count(db)
    assert 2 <= killed_at < 16

    refused = subprocess.run([*SWEEP_CLI, str(sweep), "--out", str(out)], check=False, capture_output=True,
                             text=True, timeout=60)
    assert refused.returncode == 2 and "--resume" in refused.stderr and len(refused.stderr.splitlines()) == 1

    resumed = subprocess.run([*SWEEP_CLI, str(sweep), "--out", str(out), "--workers", "2", "--resume"],
                             check=False, capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{killed_at} skipped" in resumed.stdout
    connection = sqlite3.connect(db)
    total, distinct = connection.execute("SELECT count(*), count(DISTINCT run_id) FROM runs").fetchone()
    connection.close()
    assert total == distinct == 16


def test_a_shipped_name_beside_its_own_out_folder_is_the_shipped_sweep(tmp_path: Path,
                                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    """`poise sweep tiny --out tiny`, then again with --resume from the same folder: the directory 'tiny' is no
    sweep file, the name still means the shipped sweep (it read 'cannot read: Is a directory')."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny").mkdir()
    assert sweep_file("tiny") == Path(str(SWEEPS / "tiny.yaml"))
    (tmp_path / "own").write_text("controller: zmp\n")
    assert sweep_file("own") == Path("own")  # a file of that name is the user's
    (tmp_path / "results").mkdir()
    with pytest.raises(SweepError, match="results: a directory, not a sweep file, nor a shipped sweep"):
        sweep_file("results")


def test_malformed_sweep_file_is_one_line_exit_2_and_writes_nothing(tmp_path: Path) -> None:
    """A bad grid value: one line naming the field on stderr, exit status 2, no --out folder."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("controller: zmp\ngrid:\n  mismatch.mass_scale: [1.0, 7.0]\n")
    done = subprocess.run([*SWEEP_CLI, str(bad), "--out", str(tmp_path / "out")], check=False, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 2
    assert len(done.stderr.splitlines()) == 1 and "mismatch.mass_scale" in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("text", "field"), [
    ("grid:\n  push.peak: [1]\n", "grid.push.peak"),
    ("grid:\n  wind: [1]\n", "grid.wind"),
    ("grid:\n  seed: 3\n", "grid.seed"),
    ("pushh: {peak_n: 1}\n", "pushh"),
    ("controllers: [zmp, flying]\n", "controller"),
    ("push: {peak_n: 50, duration_s: 0.1}\ngrid:\n  push.body: [pelvis, elbow]\n", "push.body"),
    ("random: {draws: 2, parameters: {push.peak_n: {lo: 9, hi: 1}}}\n", "random.parameters.push.peak_n"),
    ("controllers: [zmp]\ngrid:\n  controller: [zmp]\n", "grid.controller"),
    ("push: {peak_n: 50, duration_s: 0.1}\nrandom: {draws: 2, parameters: {push.peak_n: {lo: 1, hi: .inf}}}\n",
     "random.parameters.push.peak_n: hi: Input should be a finite number"),
    ("push: {peak_n: 50, duration_s: 0.1}\nrandom: {draws: 2, parameters: {push.peak_n: {lo: -1e308, hi: 1e308}}}\n",
     "hi − lo must be a finite number"),
    ("random: {draws: 2, parameters: {seed: {lo: 0, hi: 1e300}}}\n", "whole numbers are drawn in [-2^63, 2^63 - 1]"),
    ("random: {draws: true, parameters: {seed: [1, 2]}}\n", "random.draws: Input should be a valid integer"),
    ("grid:\n  duration: [true, 1]\n", "duration_s: Input should be a valid number (got True)"),
    ("grid:\n  duration: [0.001]\n", "duration_s: must hold at least one control period"),
    ("duration_s: 1\npush: {peak_n: 50, duration_s: 0.1}\ngrid:\n  push.at_s: [0.5, 1.5]\n", "push.at_s: must be before"),
    ("grid:\n  seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\nrandom: {draws: 1000000, parameters: {seed: [1, 2]}}\n",
     "10 × 1000000 random draws = 10,000,000 runs; a sweep holds at most 1,000,000"),
    ("push: {peak_n: 50, duraton_s: 0.1}\n", "push.duraton_s: unknown field"),
    ("- 1\n", "must be a mapping of sweep keys and scenario fields, not list"),
])
def test_bad_sweep_fields_are_named_on_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                text: str, field: str) -> None:
    """Each malformed sweep file fails before anything runs, naming the field."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    assert main([str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and field in err
    assert not (tmp_path / "out").exists()


def test_add_parser_registers_sweep_with_a_handler(capsys: pytest.CaptureFixture[str]) -> None:
    """add_parser puts `sweep` on a subparsers object; --dry-run validates and counts the runs."""
    import argparse

    from poise.experiments.sweep import add_parser

    parser = argparse.ArgumentParser(prog="poise")
    add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["sweep", "robustness", "--out", "unused", "--dry-run"])
    assert args.handler(args) == 0
    assert "594 runs" in capsys.readouterr().out


def test_unreachable_schedulers_fail_fast_on_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A malformed address, a closed port, a port where no Dask scheduler answers: one line each, in seconds."""
    import socket

    silent = socket.socket()  # accepts connections and never answers
    silent.bind(("127.0.0.1", 0))
    silent.listen()
    try:
        for address, expected, limit in (
                ("garbage", "'garbage' is not a scheduler address", 3.0),
                ("tcp://127.0.0.1:1", "cannot reach 127.0.0.1:1", 3.0),
                (f"tcp://127.0.0.1:{silent.getsockname()[1]}", "no Dask scheduler answers", 8.0)):
            started = time.perf_counter()
            assert main(["tiny", "--out", str(tmp_path / "out"), "--scheduler", address]) == 2
            err = capsys.readouterr().err
            assert time.perf_counter() - started < limit, address
            assert len(err.splitlines()) == 1 and expected in err and "Traceback" not in err, err
            assert not (tmp_path / "out").exists()
    finally:
        silent.close()


def test_ctrl_c_prints_one_line_and_no_worker_tracebacks(tmp_path: Path) -> None:
    """SIGINT to the whole process group (a terminal's Ctrl-C) mid-sweep: `poise: interrupted` and nothing else."""
    # 200 runs (~40 s of work on 2 workers): on a loaded machine 16 could all finish between the first
    # row and the signal, which then reached a sweep already shutting down (exit 0)
    sweep = _seed_sweep(tmp_path / "seeds.yaml", seeds=200)
    out = tmp_path / "out"
    # A terminal's child does not ignore SIGINT. This test's process sometimes does (measured in the full suite
    # under xdist: SIG_IGN at this test's start, so the child inherited it and ran all 200 runs, exit 0, or past
    # the 60 s timeout), and an exec'd child keeps an ignored signal ignored, and a blocked one blocked: give it a
    # handled, unblocked one.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    blocked = signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    try:
        process = subprocess.Popen([sys.executable, "-m", "poise.cli", "sweep", str(sweep), "--out", str(out),
                                    "--workers", "2"], start_new_session=True, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
        signal.signal(signal.SIGINT, previous)
    try:
        deadline = time.monotonic() + 40
        while _count(out / DB_NAME) < 1:
            assert process.poll() is None, "the sweep ended before it could be interrupted"
            assert time.monotonic() < deadline, "no row within 40 s"
            time.sleep(0.02)
        os.killpg(process.pid, signal.SIGINT)
        _, err = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=10)
    lines = err.splitlines()
    assert process.returncode == 130
    assert lines[-1] == "poise: interrupted" and "Traceback" not in err
    assert len(lines) == 2 and lines[0].startswith("sweep 'seeds': 200 runs"), err  # the start line, then the one line


class _SignalsInFinalizer:
    """An object whose finalizer sends this process SIGINT (handled there, as a Dask future's ``__del__`` may be)."""

    def __del__(self) -> None:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # bytecodes after the kill: the handler runs inside the finalizer
            pass


def test_an_interrupt_during_a_finalizer_stops_the_sweep_loop() -> None:
    """Ctrl-C handled inside a finalizer is not lost: the recording loop raises KeyboardInterrupt after it."""
    from poise.experiments.sweep.runner import _Interrupts

    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with _Interrupts() as interrupts:
            interrupts.check()  # nothing yet
            finalized = _SignalsInFinalizer()
            del finalized  # with Python's own handler the KeyboardInterrupt would be printed and dropped here
            with pytest.raises(KeyboardInterrupt):
                interrupts.check()
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored on the way out
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        with _Interrupts() as interrupts:  # ignored on entry (nohup, a background job): stays ignored
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            os.kill(os.getpid(), signal.SIGINT)
            interrupts.check()
    finally:
        signal.signal(signal.SIGINT, previous)


def test_concurrent_resumes_never_run_a_run_twice(tmp_path: Path) -> None:
    """Two `--resume` sweeps started together on one --out: every run recorded once and run by one of them."""
    sweep = _seed_sweep(tmp_path / "seeds.yaml", seeds=12)
    out = tmp_path / "out"
    command = [*SWEEP_CLI, str(sweep), "--out", str(out), "--workers", "1", "--resume"]
    processes = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    outputs = [p.communicate(timeout=240) for p in processes]
    for process, (stdout, stderr) in zip(processes, outputs):
        assert process.returncode == 0, stderr
    done = [0 if "nothing run here" in stdout else int(stdout.split("sweep: ")[1].split(" done")[0])
            for stdout, _ in outputs]
    assert sum(done) == 12, outputs  # no run executed twice, none left out
    connection = sqlite3.connect(out / DB_NAME)
    total, distinct = connection.execute("SELECT count(*), count(DISTINCT run_id) FROM runs").fetchone()
    claims = connection.execute("SELECT count(*) FROM claims").fetchone()[0]
    connection.close()
    assert total == distinct == 12 and claims == 0
