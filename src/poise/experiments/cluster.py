"""The Dask cluster of a sweep: a LocalCluster of its own, or an existing scheduler, set up and shut down quietly.

Every way this can go wrong is one line, and fast:

- ``--scheduler`` is checked before a Client exists (a Client that cannot
  connect waits for long and prints a ``Client.__del__`` traceback when
  collected): the address must parse (``tcp://HOST:PORT``), the port must
  accept a connection, and what answers must answer a Dask ``identity``
  request, each within :data:`CONNECT_TIMEOUT_S`;
- the LocalCluster's worker processes ignore SIGINT (they are started with
  it ignored, and restarted ones by a worker plugin): Ctrl-C in a terminal
  reaches the whole process group, and the workers' own KeyboardInterrupt
  tracebacks would drown the one line poise prints; the client shuts them
  down. Dask's logs are silenced below CRITICAL: the sweep reports lost and
  failed runs itself.
"""

from __future__ import annotations

import asyncio
import logging
import os
import signal
import socket
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import Any

from poise.errors import ConfigError, clip, install_hint

try:
    from distributed import WorkerPlugin
except ImportError:  # the cluster extra is missing: connect() says how to install it
    WorkerPlugin = object  # type: ignore[assignment, misc]

#: How long reaching a scheduler may take, per step (s).
CONNECT_TIMEOUT_S = 5.0
#: How long to wait for a scheduler's first worker (s).
WORKER_WAIT_S = 60.0
#: How long shutting the client and the cluster down may take (s).
CLOSE_TIMEOUT_S = 10.0


class ClusterError(ConfigError):
    """The cluster cannot be used: one line naming the flag."""


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise ClusterError(f"sweeps run on Dask; {install_hint('cluster')}") from None
    return distributed


async def _identity(address: str) -> object:
    from distributed.comm import connect

    comm = await connect(address, timeout=CONNECT_TIMEOUT_S)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def check_scheduler(address: str) -> str:
    """``address`` if a Dask scheduler answers there; else a one-line :class:`ClusterError`, within seconds."""
    _distributed()
    from distributed.comm.addressing import parse_address, parse_host_port

    shown = clip(repr(address))
    try:
        scheme, location = parse_address(address)
        host, port = parse_host_port(location) if scheme in ("tcp", "tls") else (None, None)
    except ValueError as error:
        raise ClusterError(f"--scheduler: {shown} is not a scheduler address ({error}); give tcp://HOST:PORT") from None
    if host is not None:
        try:
            socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S).close()
        except OSError as error:
            raise ClusterError(f"--scheduler: cannot reach {clip(host)}:{port} ({error.strerror or error});"
                               f" start one with 'dask scheduler'") from None
    if scheme == "tcp":
        try:
            reply = asyncio.run(asyncio.wait_for(_identity(address), CONNECT_TIMEOUT_S))
        except (OSError, TimeoutError, asyncio.TimeoutError, EOFError, ValueError):
            reply = None
        if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
            raise ClusterError(f"--scheduler: no Dask scheduler answers at {shown} within {CONNECT_TIMEOUT_S:.0f} s")
    return address


@contextmanager
def _interrupts_ignored() -> Iterator[None]:
    """SIGINT ignored while worker processes start, so that they inherit the ignoring (main thread only)."""
    main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        yield
    finally:
        if main:
            signal.signal(signal.SIGINT, previous)


class IgnoreInterrupts(WorkerPlugin):  # type: ignore[misc, valid-type]
    """A Dask worker plugin: the worker process ignores SIGINT (its client stops it)."""

    name = "poise-ignore-interrupts"

    def setup(self, worker: object) -> None:
        """Ignore SIGINT from now on (signals can only be set from the main thread)."""
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def connect(workers: int | None, scheduler: str | None, todo: int) -> tuple[Any, Any]:
    """A Client and the LocalCluster it owns (None for an existing scheduler, which is used unchanged).

    Args:
        workers: LocalCluster worker processes (default: one per core, at most ``todo``).
        scheduler: an existing scheduler's address, checked first (:func:`check_scheduler`).
        todo: runs to do (no more workers than that).
    """
    distributed = _distributed()
    if scheduler is not None:
        client = distributed.Client(check_scheduler(scheduler), timeout=f"{CONNECT_TIMEOUT_S:.0f}s",
                                    set_as_default=False)
        try:
            client.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except TimeoutError:
            shut_down(client, None)
            raise ClusterError(f"--scheduler: no worker joined {clip(scheduler)} within {WORKER_WAIT_S:.0f} s;"
                               f" start one with 'dask worker {clip(scheduler)}'") from None
        return client, None
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    with _interrupts_ignored(), warnings.catch_warnings():
        # the scheduler's HTTP server takes another port if 8787 is busy (another sweep, a notebook): no news
        warnings.filterwarnings("ignore", message="Port .* is already in use", category=UserWarning)
        cluster = distributed.LocalCluster(n_workers=max(1, min(workers or cores, todo)), threads_per_worker=1,
                                           processes=True, dashboard_address=None, silence_logs=logging.CRITICAL)
    client = distributed.Client(cluster, set_as_default=False)
    client.register_plugin(IgnoreInterrupts())
    return client, cluster


def shut_down(client: Any, cluster: Any) -> None:
    """Close the client and the cluster it owns, quietly, whatever state they are in (also after Ctrl-C)."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    with _interrupts_ignored():  # a second Ctrl-C must not leave the workers running
        for closable in (client, cluster):
            if closable is not None:
                with suppress(Exception):
                    closable.close(timeout=CLOSE_TIMEOUT_S)
