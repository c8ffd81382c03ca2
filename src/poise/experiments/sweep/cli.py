"""`poise sweep`'s command line: its flags, SIGTERM as Ctrl-C, the summary line and the figures.

:func:`add_parser` registers ``poise sweep`` on ``poise``'s parser
(:mod:`poise.cli`); :func:`main` is the same command without it
(``python -m poise.experiments.sweep SWEEP.yaml --out DIR …``).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

from poise.argument_parser import OneLineParser, usage_error
from poise.errors import PoiseError
from poise.experiments.sweep.plan import load_sweep
from poise.experiments.sweep.runner import run_sweep
from poise.experiments.sweep.schema import SweepError


def _configure(parser: argparse.ArgumentParser) -> None:
    """The sweep's arguments and flags, on ``poise sweep``'s parser or on :func:`main`'s."""
    parser.add_argument("sweep", metavar="SWEEP.yaml",
                        help="sweep file, or the name of a shipped one (robustness, sensing, tiny)")
    parser.add_argument("--out", required=True, metavar="DIR", help="write DIR/results.sqlite (table 'runs')")
    parser.add_argument("--workers", type=int, metavar="N", help="LocalCluster worker processes (default: one per core)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="use the Dask cluster at tcp://HOST:PORT instead")
    parser.add_argument("--resume", action="store_true", help="skip the runs already in DIR/results.sqlite")
    parser.add_argument("--save-logs", action="store_true", help="also write each run's time series to DIR/logs/<run_id>.npz")
    parser.add_argument("--figures", action="store_true",
                        help="draw the study's figures: DIR/robustness.png (survival and settling against each"
                             " mismatch or sensing factor), with DIR/versus_open_loop.{png,md,json} when the open loop"
                             " is a row; DIR/no_harm.{png,md,json} for a study of push peaks against the open loop")
    parser.add_argument("--dry-run", action="store_true", help="validate and count the runs, run nothing")
    parser.set_defaults(handler=_cmd_sweep)


def add_parser(commands) -> None:  # type: ignore[no-untyped-def]
    """Register ``poise sweep`` on the sub-command parsers of ``poise`` (sets ``handler``)."""
    parser = commands.add_parser("sweep", help="a grid of runs on Dask, one SQLite row per run",
                                 description="Run the product of a sweep file's grid (and random draws) on Dask;"
                                             " one row per run in the table 'runs' of DIR/results.sqlite.")
    _configure(parser)


def _interrupt(signum: int, frame: object) -> None:
    """A signal handler that stops the sweep as Ctrl-C does."""
    raise KeyboardInterrupt


def _cmd_sweep(args: argparse.Namespace) -> int:
    """Plan, run and report the sweep; exit status 1 if runs were lost with their workers."""
    plan = load_sweep(args.sweep)
    if args.workers is not None and args.workers < 1:
        raise SweepError(f"--workers: must be at least 1 (got {args.workers})")
    if args.dry_run:
        print(f"sweep '{plan.name}': {plan.describe()}; valid, nothing run")
        return 0
    # SIGTERM (kill, a batch system's time limit) stops the sweep as Ctrl-C does: the cluster is shut down
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _interrupt) if main_thread else None
    try:
        summary = run_sweep(plan, args.out, workers=args.workers, scheduler=args.scheduler,
                            resume=args.resume, save_logs=args.save_logs)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
    for error in summary.errors[:5]:
        sys.stderr.write(f"  failed: {error}\n")
    if len(summary.errors) > 5:
        sys.stderr.write(f"  … and {len(summary.errors) - 5} more (see the 'error' column)\n")
    print(summary.line())
    if args.figures:
        from poise.experiments.sweep.figures import sweep_figures  # matplotlib and the studies, only when asked

        try:
            for path in sweep_figures(plan, summary.db_path, Path(args.out)):  # type: ignore[arg-type]
                print(f"sweep: wrote {path}")
        except (SweepError, ValueError) as error:
            sys.stderr.write(f"sweep: no figures: {error}\n")
    return 1 if summary.lost else 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m poise.experiments.sweep SWEEP.yaml --out DIR …``: ``poise sweep`` without the ``poise`` parser."""
    parser = OneLineParser(prog="poise sweep", description="Run a sweep file on Dask; results in DIR/results.sqlite.")
    _configure(parser)
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except PoiseError as error:
        return usage_error(error)
    except KeyboardInterrupt:
        sys.stderr.write("poise: interrupted (finished runs are recorded; --resume continues)\n")
        return 130
