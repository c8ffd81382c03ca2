"""Running a sweep's plan on Dask: claims, bounded submission, one committed row per finished run.

:func:`run_sweep` opens (or resumes) the results database
(:mod:`poise.experiments.sweep.store`), claims the runs still to do batch by
batch (:mod:`poise.experiments.claims`: sweeps sharing a database never run a
run twice), starts or joins a cluster (:mod:`poise.experiments.cluster`) only
if any are left, keeps a bounded number of tasks
(:func:`poise.experiments.sweep.task.run_task`) in flight and records each as
it finishes, with a progress bar on stderr. A task Dask could not complete
(its workers kept dying) is counted as lost and not recorded, so a later
``--resume`` runs it again. Interrupted (Ctrl-C, SIGTERM), it shuts the
cluster down, releases its claims and leaves every finished run recorded;
failing before the first row, it leaves nothing behind.
"""

from __future__ import annotations

import itertools
import signal
import sys
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from uuid import uuid4

from tqdm import tqdm

from poise import __version__
from poise.experiments.claims import RunClaims
from poise.experiments.sweep.plan import PlannedRun, SweepPlan
from poise.experiments.sweep.schema import SweepError
from poise.experiments.sweep.store import DB_NAME, ResultsDB, open_results, run_row
from poise.experiments.sweep.task import run_task
from poise.io import check_output_dir
from poise.sim.log import save_log

#: Most tasks in flight at once, per worker thread (at least 64): bounds client and scheduler memory.
_IN_FLIGHT_PER_THREAD = 8
#: How often the loop looks for finished runs and an interrupt while none has finished (s).
_POLL_S = 0.02


@dataclass
class SweepSummary:
    """How a sweep went."""

    planned: int
    done: int = 0
    failed: int = 0
    lost: int = 0
    skipped: int = 0
    elsewhere: int = 0
    workers: int = 0
    wall_time_s: float = 0.0
    startup_s: float = 0.0
    run_phase_s: float = 0.0
    task_time_s: float = 0.0
    db_path: Path | None = None
    errors: list[str] = field(default_factory=list)

    @property
    def finished(self) -> int:
        """Runs recorded by this invocation (ok or error)."""
        return self.done + self.failed - self.lost

    @property
    def runs_per_minute(self) -> float:
        return 60.0 * self.finished / self.wall_time_s if self.wall_time_s > 0 else 0.0

    def line(self) -> str:
        """The one summary line printed at the end."""
        if self.skipped == self.planned:
            return f"sweep: nothing to run: all {self.planned} runs are already in {self.db_path}"
        if self.elsewhere and not (self.done or self.failed):
            return (f"sweep: nothing run here: {self.skipped} runs already done, {self.elsewhere} taken by another"
                    f" sweep running on {self.db_path}")
        lost = f" ({self.lost} lost with their workers: not recorded, --resume reruns them)" if self.lost else ""
        elsewhere = f", {self.elsewhere} left to another sweep on this database" if self.elsewhere else ""
        return (f"sweep: {self.done} done, {self.failed} failed{lost}, {self.skipped} skipped{elsewhere} of {self.planned} runs"
                f" in {self.wall_time_s:.1f} s ({self.runs_per_minute:.1f} runs/min on {_workers(self.workers)});"
                f" wrote {self.db_path}")


def _workers(n: int) -> str:
    return f"{n} worker" + ("" if n == 1 else "s")


class _Progress:
    """tqdm on stderr: runs done, failed and remaining, and the time left."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.failed = 0
        self.bar = tqdm(total=total, unit="run", file=sys.stderr, disable=not enabled, dynamic_ncols=True,
                        bar_format="{l_bar}{bar}| {n}/{total} runs{postfix} [{elapsed}<{remaining}, {rate_fmt}]")
        self._show()

    def _show(self) -> None:
        self.bar.set_postfix_str(f"failed {self.failed}, left {self.bar.total - self.bar.n}", refresh=False)

    def update(self, ok: bool) -> None:
        self.failed += not ok
        self.bar.update(1)
        self._show()
        self.bar.refresh()

    def close(self) -> None:
        self.bar.close()


def run_sweep(plan: SweepPlan, out_dir: str | Path, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, save_logs: bool = False, progress: bool | None = None) -> SweepSummary:
    """Run a plan on Dask, one committed row per finished run in ``out_dir/results.sqlite``.

    Args:
        plan: from :func:`load_sweep` or :func:`plan_sweep`.
        out_dir: where ``results.sqlite`` (and ``logs/`` with ``save_logs``) go.
        workers: LocalCluster worker processes (default: one per core, at most one per run).
        scheduler: address of an existing scheduler (``tcp://HOST:PORT``); used unchanged.
        resume: skip the runs already recorded; without it, a non-empty database is an error.
        save_logs: also write each run's time series to ``out_dir/logs/<run_id>.npz``.
        progress: show the bar (default: if stderr is a terminal).

    Raises:
        SweepError: bad flags, a database holding other results, an unreachable scheduler.
    """
    from poise.experiments.cluster import check_scheduler, connect, shut_down  # dask: the 'cluster' extra

    if workers is not None and workers < 1:
        raise SweepError(f"--workers: must be at least 1 (got {workers})")
    if workers is not None and scheduler is not None:
        raise SweepError("--workers: the cluster behind --scheduler has its own workers; give one of them")
    started = time.perf_counter()
    out_dir = check_output_dir(out_dir)
    if scheduler is not None:
        check_scheduler(scheduler)  # before the database exists: an unreachable one leaves nothing behind
    fresh_dir, fresh_db = not out_dir.exists(), not (out_dir / DB_NAME).exists()
    db, done_ids = open_results(out_dir, plan, resume)
    summary = SweepSummary(planned=len(plan.runs), db_path=db.path)
    todo = [run for run in plan.runs if run.run_id not in done_ids]
    summary.skipped = len(plan.runs) - len(todo)
    db.set_meta(name=plan.name, description=plan.description, source=plan.source, plan_hash=plan.plan_hash,
                planned_runs=len(plan.runs), axes=plan.axes, client_poise_version=__version__,
                started_at=datetime.now(UTC).isoformat(timespec="seconds"))
    if not todo:
        db.set_meta(complete="true")
        db.close()
        summary.wall_time_s = time.perf_counter() - started
        return summary
    if save_logs:
        (out_dir / "logs").mkdir(exist_ok=True)
    client = cluster = None
    bar = None
    claims = RunClaims(db.path)
    try:
        mine = _claimed(todo, claims, summary)
        first = next(mine, None)  # claimed before the cluster starts: none left means no cluster at all
        if first is not None:
            client, cluster = connect(workers, scheduler, len(todo))
            summary.workers = len(client.nthreads())
            threads = sum(client.nthreads().values()) or 1
            summary.startup_s = time.perf_counter() - started
            sys.stderr.write(f"sweep '{plan.name}': {plan.describe()}; {summary.skipped} already done,"
                             f" {len(todo)} to run on {_workers(summary.workers)} ({scheduler or 'LocalCluster'})\n")
            bar = _Progress(len(todo), sys.stderr.isatty() if progress is None else progress)
            _execute(client, itertools.chain([first], mine), db, out_dir, save_logs, threads, summary, bar)
    finally:
        if bar is not None:
            bar.close()
        shut_down(client, cluster)
        claims.release()
        others = claims.others_active()
        claims.close()
        recorded = len(db.run_ids())
        db.set_meta(complete="true" if recorded >= len(plan.runs) else "false",
                    updated_at=datetime.now(UTC).isoformat(timespec="seconds"))
        db.close()
        if fresh_db and not recorded and not others:  # failed before the first row: leave nothing behind
            _remove_empty(out_dir, fresh_dir, save_logs)
    summary.wall_time_s = time.perf_counter() - started
    return summary


def _remove_empty(out_dir: Path, fresh_dir: bool, save_logs: bool) -> None:
    """Remove the empty database this sweep created (and the folders, if it made them and they are empty)."""
    (out_dir / DB_NAME).unlink(missing_ok=True)
    for folder in ([out_dir / "logs"] if save_logs else []) + ([out_dir] if fresh_dir else []):
        try:
            folder.rmdir()
        except OSError:
            pass


#: Runs claimed at a time: small, so that sweeps sharing a database share the work evenly.
_CLAIM_BATCH = 16


def _claimed(todo: list[PlannedRun], claims: RunClaims, summary: SweepSummary) -> Iterator[PlannedRun]:
    """The runs of ``todo`` this sweep has claimed, claimed batch by batch as they are needed.

    A run another sweep has recorded or holds meanwhile is left to it (counted in ``summary.elsewhere``).
    """
    for start in range(0, len(todo), _CLAIM_BATCH):
        batch = todo[start:start + _CLAIM_BATCH]
        mine = claims.claim(run.run_id for run in batch)
        summary.elsewhere += len(batch) - len(mine)
        yield from (run for run in batch if run.run_id in mine)


class _Interrupts:
    """Ctrl-C and SIGTERM while runs are in flight: noted by a flag that the recording loop acts on.

    Python's own SIGINT handler raises KeyboardInterrupt wherever the main thread
    is. If that is a finalizer (a Dask future's ``__del__`` runs each time a run
    is recorded), Python prints the exception and drops it, and the sweep runs
    to its end. A handler that only sets a flag, looked at by the loop between
    results, loses none. Main thread only (where signals are handled); a SIGINT
    that was ignored on entry (``nohup``, a shell's background job) stays ignored.
    """

    def __init__(self) -> None:
        self.seen = False
        self._previous: dict[int, object] = {}

    def __enter__(self) -> _Interrupts:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                if signal.getsignal(signum) is not signal.SIG_IGN:
                    self._previous[signum] = signal.signal(signum, self._note)
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)  # type: ignore[arg-type]

    def _note(self, signum: int, frame: object) -> None:
        self.seen = True

    def check(self) -> None:
        """Raise KeyboardInterrupt if a signal came."""
        if self.seen:
            raise KeyboardInterrupt


def _finished(flow, interrupts: _Interrupts) -> Iterator[tuple]:  # type: ignore[no-untyped-def, type-arg]
    """``(future, result)`` of a Dask ``as_completed`` as they finish, until none is in flight or a signal comes."""
    while not flow.is_empty():
        interrupts.check()
        if flow.has_ready():
            yield next(flow)
        else:
            time.sleep(_POLL_S)  # resumed after a signal's handler returns (PEP 475)
    interrupts.check()


def _execute(client, todo: Iterator[PlannedRun], db: ResultsDB, out_dir: Path, save_logs: bool,  # type: ignore[no-untyped-def]
             threads: int, summary: SweepSummary, bar: _Progress) -> None:
    """Submit the runs (a bounded number in flight) and record each as it finishes."""
    from distributed import as_completed

    queue = todo
    by_key: dict[str, PlannedRun] = {}
    flow = as_completed(loop=client.loop, with_results=True, raise_errors=False)

    def submit_next() -> None:
        run = next(queue, None)
        if run is None:
            return
        # a unique key per submission: Dask never merges two runs, nor reuses an old result
        future = client.submit(run_task, run.run_id, run.scenario.model_dump(), save_logs,
                               key=f"poise-run-{run.run_id}-{uuid4().hex[:8]}", pure=False)
        by_key[future.key] = run
        flow.add(future)

    phase = time.perf_counter()
    with _Interrupts() as interrupts:
        for _ in range(max(64, _IN_FLIGHT_PER_THREAD * threads)):
            submit_next()
        for future, result in _finished(flow, interrupts):
            run = by_key.pop(future.key)
            if future.status != "finished" or not isinstance(result, dict):
                summary.failed += 1
                summary.lost += 1
                summary.errors.append(f"{run.label}: {type(result).__name__}: {result}")
                bar.update(ok=False)
            else:
                log = result.pop("log", None)
                metadata = result.pop("log_metadata", None)
                if log is not None:
                    save_log(out_dir / "logs" / f"{run.run_id}.npz", log, metadata or {})
                db.insert(run_row(run, result))
                summary.task_time_s += float(result["wall_time_s"])
                ok = result["status"] == "ok"
                summary.done += ok
                summary.failed += not ok
                if not ok:
                    summary.errors.append(f"{run.label}: {result['error']}")
                bar.update(ok=ok)
            del future
            submit_next()
    summary.run_phase_s = time.perf_counter() - phase
