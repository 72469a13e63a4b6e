"""Where the chunks of a design space are evaluated: the backend protocol.

A design search (:mod:`tenstack.design.optimize`) and a sweep
(:mod:`tenstack.design.sweep`) cut their space into chunks and hand one task
per chunk to a :class:`Backend`; :class:`LocalBackend` runs them here, one
after another, :class:`ProcessBackend` in processes of this machine, and
:class:`tenstack.design.distributed.DaskBackend` on a Dask cluster. The
searches and sweeps depend on this protocol only, the Dask backend implements it:
the data flows one way.

A task is a module-level function and a tuple of arguments, a pure function
of them (so it can run anywhere); every result depends on its chunk alone.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from types import TracebackType
from typing import Any, Protocol, TypeVar

T = TypeVar("T")


class Backend(Protocol):
    """Runs tasks somewhere and yields (key, result) pairs as they finish."""

    @property
    def threads_per_task(self) -> int | None:
        """numba threads each task may use (None: the runner's own setting)."""

    @property
    def remote(self) -> bool:
        """True when results cross a process or machine boundary (send them compact)."""

    def map_unordered(self, fn: Callable[..., T], args: Sequence[tuple[Any, ...]],
                      keys: Sequence[int]) -> Iterator[tuple[int, T]]:
        """(keys[i], fn(*args[i])) for every i, in the order the tasks finish."""


class LocalBackend:
    """Every task here in this thread, in the order given."""

    threads_per_task: int | None = None
    remote = False

    def map_unordered(self, fn: Callable[..., T], args: Sequence[tuple[Any, ...]],
                      keys: Sequence[int]) -> Iterator[tuple[int, T]]:
        for k, a in zip(keys, args, strict=True):
            yield k, fn(*a)


class ProcessBackend:
    """Every task in one of ``workers`` processes of this machine (a context manager:
    the processes start on entry and stop on exit).

    The processes are spawned, not forked: a forked child of a process whose numba
    kernels have started their OpenMP threads can abort, and a spawned one starts
    from nothing of this process (each imports tenstack and loads the compiled
    kernels from numba's cache). ``threads_per_task``: the machine's cores shared
    among the workers, so that they do not oversubscribe it.
    """

    remote = True

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError(f"a process backend needs at least one worker, got {workers}")
        self.workers = workers
        self._pool: ProcessPoolExecutor | None = None

    @property
    def threads_per_task(self) -> int:
        import os

        return max(1, (os.cpu_count() or 1) // self.workers)

    def __enter__(self) -> ProcessBackend:
        import multiprocessing

        self._pool = ProcessPoolExecutor(self.workers,
                                         mp_context=multiprocessing.get_context("spawn"))
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def map_unordered(self, fn: Callable[..., T], args: Sequence[tuple[Any, ...]],
                      keys: Sequence[int]) -> Iterator[tuple[int, T]]:
        if self._pool is None:
            raise RuntimeError("a ProcessBackend runs tasks only inside its with-block")
        futures: dict[Future[T], int] = {
            self._pool.submit(fn, *a): k for k, a in zip(keys, args, strict=True)}
        for f in as_completed(futures):
            yield futures[f], f.result()


def map_ordered(backend: Backend | None, fn: Callable[..., T],
                args: Sequence[tuple[Any, ...]]) -> Iterator[T]:
    """fn(*a) for a in args, IN ORDER, on ``backend`` (None: :class:`LocalBackend`).

    Results that finish early wait for their turn: for loops that fold chunk
    results in order, such as :func:`tenstack.design.optimize.grid_search`.
    """
    runner = LocalBackend() if backend is None else backend
    waiting: dict[int, T] = {}
    nxt = 0
    for k, r in runner.map_unordered(fn, args, range(len(args))):
        waiting[k] = r
        while nxt in waiting:
            yield waiting.pop(nxt)
            nxt += 1


__all__ = ["Backend", "LocalBackend", "ProcessBackend", "map_ordered"]
