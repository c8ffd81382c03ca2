"""Claims on a sweep's runs: sweeps sharing one results database never run the same run twice.

Two ``poise sweep --resume`` on one ``--out`` (two terminals, two batch
jobs) would each run every run missing from the table ``runs``. Claims
split the work between them. Beside ``runs`` the database holds two tables:

- ``claimers`` (``claimer`` primary key, ``host``, ``pid``, ``heartbeat``:
  Unix time): every sweep running on the database, its heartbeat refreshed
  every :data:`HEARTBEAT_S` by a thread;
- ``claims`` (``run_id`` primary key, ``claimer``): the runs a sweep has
  taken and not yet recorded.

A sweep claims a batch of runs in one ``BEGIN IMMEDIATE`` transaction
(SQLite's write lock, so two claims never interleave): a run is claimable
if it has no row in ``runs`` and no live claimer holds it; the claim is
committed before the run is submitted. A claimer is live while its
heartbeat is younger than :data:`STALE_S` and, if it ran on this host, its
process exists: the claims of a killed sweep are claimable again at once on
its host, after :data:`STALE_S` from any other. A sweep that ends releases
what it still holds. ``runs`` keeps its contract: a row is a finished run.
"""

from __future__ import annotations

import os
import socket
import sqlite3
import threading
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from uuid import uuid4

#: How often a sweep refreshes its heartbeat (s).
HEARTBEAT_S = 10.0
#: A claimer silent for this long is gone and its claims are free (s): six missed heartbeats.
STALE_S = 60.0
#: Most run_ids in one SQL ``IN (…)`` list (SQLite allows 999 parameters in old builds).
_CHUNK = 500
_HOST = socket.gethostname()


def _process_exists(pid: int) -> bool:
    """Whether a process ``pid`` exists on this host."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # someone else's process: it exists
    return True


class RunClaims:
    """This sweep's claims on the runs of the database at ``path`` (see the module's docstring)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.claimer = f"{_HOST}:{os.getpid()}:{uuid4().hex[:8]}"
        self.connection = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)  # transactions explicit
        self.connection.execute("CREATE TABLE IF NOT EXISTS claimers"
                                " (claimer TEXT PRIMARY KEY, host TEXT, pid INTEGER, heartbeat REAL)")
        self.connection.execute("CREATE TABLE IF NOT EXISTS claims (run_id TEXT PRIMARY KEY, claimer TEXT NOT NULL)")
        self.connection.execute("INSERT OR REPLACE INTO claimers VALUES (?, ?, ?, ?)",
                                (self.claimer, _HOST, os.getpid(), time.time()))
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, name="poise-sweep-heartbeat", daemon=True)
        self._beat.start()

    def _heartbeat(self) -> None:
        connection = sqlite3.connect(self.path, timeout=30.0, isolation_level=None)
        try:
            while not self._stop.wait(HEARTBEAT_S):
                try:
                    connection.execute("UPDATE claimers SET heartbeat = ? WHERE claimer = ?", (time.time(), self.claimer))
                except sqlite3.Error:
                    pass  # busy for 30 s: the next beat tries again, well within STALE_S
        finally:
            connection.close()

    def _live_claimers(self) -> set[str]:
        now = time.time()
        live = set()
        for claimer, host, pid, heartbeat in self.connection.execute("SELECT claimer, host, pid, heartbeat FROM claimers"):
            if now - heartbeat < STALE_S and (host != _HOST or _process_exists(pid)):
                live.add(claimer)
        return live

    def _in(self, sql: str, run_ids: list[str]) -> set[str]:
        """The first column of ``sql … IN (run_ids)``, in chunks."""
        found: set[str] = set()
        for start in range(0, len(run_ids), _CHUNK):
            chunk = run_ids[start:start + _CHUNK]
            found |= {row[0] for row in self.connection.execute(f"{sql} ({', '.join('?' * len(chunk))})", chunk)}
        return found

    @contextmanager
    def _transaction(self) -> Iterator[None]:
        """``BEGIN IMMEDIATE`` … ``COMMIT``: the database's write lock held throughout, rolled back on failure.

        A transaction still open on this connection (only this sweep's main thread uses it) is one a Ctrl-C
        cut short between its ``BEGIN`` and its ``COMMIT`` or ``ROLLBACK``: it is rolled back first (measured:
        the KeyboardInterrupt landed there, and the claims' release on the way out failed with "cannot start
        a transaction within a transaction", exit 1 and a traceback instead of ``poise: interrupted``).
        """
        if self.connection.in_transaction:
            self.connection.execute("ROLLBACK")
        self.connection.execute("BEGIN IMMEDIATE")
        try:
            yield
            self.connection.execute("COMMIT")
        except BaseException:
            if self.connection.in_transaction:
                self.connection.execute("ROLLBACK")
            raise

    def claim(self, run_ids: Iterable[str]) -> set[str]:
        """Claim the runs of ``run_ids`` no one has recorded or holds; return the ones claimed."""
        wanted = list(dict.fromkeys(run_ids))
        if not wanted:
            return set()
        with self._transaction():
            live = self._live_claimers() - {self.claimer}
            recorded = self._in("SELECT run_id FROM runs WHERE run_id IN", wanted)
            held = dict(self.connection.execute("SELECT run_id, claimer FROM claims"))  # runs in flight: a few dozen
            mine = [r for r in wanted if r not in recorded and held.get(r) not in live]
            self.connection.executemany("INSERT OR REPLACE INTO claims (run_id, claimer) VALUES (?, ?)",
                                        [(r, self.claimer) for r in mine])
            self.connection.execute("UPDATE claimers SET heartbeat = ? WHERE claimer = ?", (time.time(), self.claimer))
        return set(mine)

    def others_active(self) -> bool:
        """Whether another live sweep works on this database."""
        return bool(self._live_claimers() - {self.claimer})

    def release(self) -> None:
        """Give up every claim this sweep still holds, and its entry in ``claimers``."""
        with self._transaction():
            self.connection.execute("DELETE FROM claims WHERE claimer = ?", (self.claimer,))
            self.connection.execute("DELETE FROM claimers WHERE claimer = ?", (self.claimer,))

    def close(self) -> None:
        """Stop the heartbeat and close the connection (after :meth:`release`)."""
        self._stop.set()
        self._beat.join(timeout=5.0)
        self.connection.close()
