"""Tests of poise.experiments.claims: sweeps sharing a results database never claim the same run."""

from __future__ import annotations

import sqlite3
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from poise.experiments.claims import STALE_S, RunClaims

RUN_IDS = [f"run{i:03d}" for i in range(200)]


@pytest.fixture
def db(tmp_path: Path) -> Path:
    """A results database with its table ``runs`` (as ResultsDB.create makes it, reduced to the key)."""
    path = tmp_path / "results.sqlite"
    connection = sqlite3.connect(path)
    connection.execute("CREATE TABLE runs (run_id TEXT PRIMARY KEY, status TEXT)")
    connection.commit()
    connection.close()
    return path


def _add_claimer(db: Path, claimer: str, host: str, pid: int, heartbeat: float, run_ids: list[str]) -> None:
    connection = sqlite3.connect(db)
    with connection:
        connection.execute("INSERT INTO claimers VALUES (?, ?, ?, ?)", (claimer, host, pid, heartbeat))
        connection.executemany("INSERT INTO claims VALUES (?, ?)", [(r, claimer) for r in run_ids])
    connection.close()


def test_a_second_sweep_gets_only_what_the_first_does_not_hold(db: Path) -> None:
    """Two live claimers: the second claims the runs the first has not taken, and nothing twice."""
    first, second = RunClaims(db), RunClaims(db)
    try:
        assert first.claim(RUN_IDS[:10]) == set(RUN_IDS[:10])
        assert second.claim(RUN_IDS[:20]) == set(RUN_IDS[10:20])
        assert first.others_active() and second.others_active()
    finally:
        first.close()
        second.close()


def test_recorded_runs_are_not_claimed(db: Path) -> None:
    """A run with a row in ``runs`` is finished: nobody claims it."""
    connection = sqlite3.connect(db)
    with connection:
        connection.execute("INSERT INTO runs VALUES ('run000', 'ok')")
    connection.close()
    claims = RunClaims(db)
    try:
        assert claims.claim(RUN_IDS[:3]) == {"run001", "run002"}
    finally:
        claims.close()


def test_claims_of_a_dead_process_on_this_host_are_free_at_once(db: Path) -> None:
    """A sweep killed with SIGKILL left its claims: a resume on the same host takes them straight away."""
    import socket

    claims = RunClaims(db)  # creates the tables
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    _add_claimer(db, "killed", socket.gethostname(), int(dead.stdout), time.time(), RUN_IDS[:5])
    try:
        assert claims.claim(RUN_IDS[:5]) == set(RUN_IDS[:5])
        assert not claims.others_active()
    finally:
        claims.close()


def test_claims_from_another_host_hold_until_their_heartbeat_is_stale(db: Path) -> None:
    """Another host's claims are respected while it beats, and free once it has been silent for STALE_S."""
    claims = RunClaims(db)
    _add_claimer(db, "alive", "elsewhere", 1, time.time(), RUN_IDS[:5])
    _add_claimer(db, "silent", "elsewhere", 2, time.time() - STALE_S - 1, RUN_IDS[5:10])
    try:
        assert claims.claim(RUN_IDS[:10]) == set(RUN_IDS[5:10])
    finally:
        claims.close()


def test_release_gives_the_runs_back(db: Path) -> None:
    """After release, another sweep can claim what the first held."""
    first, second = RunClaims(db), RunClaims(db)
    try:
        first.claim(RUN_IDS[:5])
        first.release()
        assert second.claim(RUN_IDS[:5]) == set(RUN_IDS[:5])
        assert not second.others_active()
    finally:
        first.close()
        second.close()


def test_a_claim_cut_short_by_ctrl_c_is_rolled_back_and_release_still_works(db: Path) -> None:
    """A Ctrl-C between a claim's BEGIN and its COMMIT leaves the transaction open (its half-written claims
    uncommitted): the release on the way out rolls it back and succeeds, and another sweep can claim the runs."""
    first, second = RunClaims(db), RunClaims(db)
    try:
        first.connection.execute("BEGIN IMMEDIATE")  # where a KeyboardInterrupt left the claim
        first.connection.execute("INSERT INTO claims (run_id, claimer) VALUES (?, ?)", (RUN_IDS[0], first.claimer))
        first.release()  # raised "cannot start a transaction within a transaction" before
        assert not first.connection.in_transaction
        assert second.claim(RUN_IDS[:3]) == set(RUN_IDS[:3])
    finally:
        first.close()
        second.close()


def test_concurrent_claimers_never_take_one_run_twice(db: Path) -> None:
    """Four sweeps claiming batches of the same runs at once: every run claimed exactly once.

    A barrier releases the four together before every batch, so each batch is
    contended by all of them however the machine schedules the threads.
    """
    taken: list[set[str]] = [set() for _ in range(4)]
    together = threading.Barrier(4)
    attempts = [0] * 4

    def work(k: int) -> None:
        claims = RunClaims(db)  # a connection per thread, as a connection per process
        try:
            for start in range(0, len(RUN_IDS), 5):
                together.wait(timeout=30)
                taken[k] |= claims.claim(RUN_IDS[start:start + 5])
                attempts[k] += 1
        finally:
            claims.close()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=60)
    assert sum(len(t) for t in taken) == len(RUN_IDS)
    assert set().union(*taken) == set(RUN_IDS)
    batches = len(range(0, len(RUN_IDS), 5))
    assert attempts == [batches] * 4  # every claimer tried every batch, side by side
