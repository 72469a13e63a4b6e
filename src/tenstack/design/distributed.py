"""Run sweeps (and grid searches) on a Dask distributed cluster.

:class:`DaskBackend` is the :class:`~tenstack.design.backends.Backend` of a
Dask ``Client``. The unit of work is one chunk of a design space, computed
from its arguments alone (for a sweep, (spec, index) by
:func:`tenstack.design.sweep.evaluate_encoded`); the client that submits the
chunks also writes the files, so workers need no shared file system. Results
are bit-identical to a local run: every design's value depends on that
design alone, and the same kernels run on the workers.

    with dask_client(scheduler="tcp://10.0.0.5:8786") as client:   # an existing cluster
        run_sweep(spec, "out", backend=dask_backend(client))
    with dask_client(workers=2) as client:                          # a LocalCluster here
        ...

At most ``2 x (worker threads)`` chunks are in flight, so the client's
memory stays bounded whatever the size of the sweep.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, TypeVar

T = TypeVar("T")

_ADDRESS = re.compile(r"^(tcp|tls|ucx|ws|wss|inproc)://[^\s/]+$")


def check_scheduler_address(address: str) -> str:
    """``tcp://HOST:PORT`` (or another Dask protocol); ValueError otherwise."""
    if not _ADDRESS.match(address):
        raise ValueError(f"--scheduler must read tcp://HOST:PORT, got {address!r}")
    return address


#: The most worker processes of a local cluster (each is a Python process of
#: some 100 MB; more than the machine's cores only take turns).
MAX_LOCAL_WORKERS = 256


def check_workers(workers: int) -> int:
    """A local cluster's worker count in [1, :data:`MAX_LOCAL_WORKERS`]."""
    if isinstance(workers, bool) or int(workers) != workers or workers < 1:
        raise ValueError(f"--workers must be an integer >= 1, got {workers!r}")
    if workers > MAX_LOCAL_WORKERS:
        raise ValueError(f"--workers must be at most {MAX_LOCAL_WORKERS}, got {workers!r}")
    return int(workers)


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, *,
                processes: bool = True, timeout: float = 30.0) -> Iterator[Any]:
    """A ``distributed.Client``: connected to ``scheduler``, or to a new
    ``LocalCluster`` of ``workers`` single-threaded workers on 127.0.0.1
    (``processes=False`` keeps them as threads of this process: lighter, for
    tests, but the kernels then take turns). Closed on exit.
    """
    dist = _distributed()
    Client, LocalCluster = dist.Client, dist.LocalCluster
    if scheduler is not None:
        client = Client(check_scheduler_address(scheduler), timeout=timeout)
        try:
            yield client
        finally:
            client.close()
        return
    n = check_workers(1 if workers is None else workers)
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes,
                           host="127.0.0.1", protocol="tcp://", dashboard_address="127.0.0.1:0",
                           silence_logs=50)
    try:
        client = Client(cluster, timeout=timeout)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _distributed() -> Any:
    """The ``distributed`` package (imported late: it is an optional extra)."""
    import distributed

    return distributed


def _worker_threads(client: Any) -> int:
    return max(1, int(sum(client.nthreads().values())))


@dataclass(frozen=True)
class DaskBackend:
    """Tasks on ``client``'s cluster, at most ``in_flight`` submitted at once
    (default 2 x the cluster's worker threads), so the client's memory stays
    bounded. ``threads_per_task`` caps numba's threads inside each task."""

    client: Any
    threads_per_task: int | None = None
    in_flight: int | None = None
    remote = True

    def map_unordered(self, fn: Callable[..., T], args: Sequence[tuple[Any, ...]],
                      keys: Sequence[int]) -> Iterator[tuple[int, T]]:
        """(key, fn(*args)) for every task, as they finish."""
        as_completed = _distributed().as_completed
        limit = self.in_flight or 2 * _worker_threads(self.client)
        pending = list(zip(keys, args, strict=True))[::-1]
        ac = as_completed()
        key_of: dict[str, int] = {}

        def submit() -> None:
            k, a = pending.pop()
            fut = self.client.submit(fn, *a, pure=False)
            key_of[fut.key] = k
            ac.add(fut)

        for _ in range(min(limit, len(pending))):
            submit()
        for fut in ac:
            result = fut.result()
            k = key_of.pop(fut.key)
            fut.release()
            if pending:
                submit()
            yield k, result


def dask_backend(client: Any, threads_per_chunk: int | None = None,
                 in_flight: int | None = None) -> DaskBackend:
    """The :class:`DaskBackend` of ``client``.

    ``threads_per_chunk`` caps numba's threads inside each task (default: the
    machine's cores divided by the cluster's worker threads when the cluster
    is local, else the worker's own setting).
    """
    threads = threads_per_chunk
    if threads is None and _is_local(client):
        threads = max(1, (os.cpu_count() or 1) // _worker_threads(client))
    return DaskBackend(client, threads, in_flight)


def _is_local(client: Any) -> bool:
    try:
        addr = str(client.scheduler.address)
    except AttributeError:
        return False
    return "127.0.0.1" in addr or "localhost" in addr or addr.startswith("inproc://")


__all__ = ["DaskBackend", "check_scheduler_address", "check_workers", "dask_backend",
           "dask_client"]
