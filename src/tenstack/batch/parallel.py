"""How the parallel kernels run: numba's thread count, scoped, and one launch at a time.

numba's thread count is a per-thread setting (``numba.set_num_threads`` acts
on the calling thread only; a new thread starts at ``NUMBA_NUM_THREADS``), so
:func:`kernel_threads` sets it for a block of the calling thread and restores
it after, and nothing outside that block sees it.

numba's default threading layer (workqueue) aborts the process when two
threads enter parallel kernels at once, which Dask's threads (or any caller's)
would do; :func:`launch` makes the launches take turns. The kernels are
parallel themselves, so nothing is lost.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

_LAUNCH_LOCK = threading.Lock()


@contextmanager
def kernel_threads(threads: int | None) -> Iterator[None]:
    """numba threads for the kernels this thread runs in the block (None: unchanged).

    The count is clamped to [1, NUMBA_NUM_THREADS] and restored on exit.
    """
    if threads is None:
        yield
        return
    before = numba.get_num_threads()
    most = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    numba.set_num_threads(max(1, min(int(threads), most)))
    try:
        yield
    finally:
        numba.set_num_threads(before)


def launch(kernel: Callable[..., None], *args: object) -> None:
    """Run a parallel kernel, after any other thread's launch has finished."""
    with _LAUNCH_LOCK:
        kernel(*args)


def flat_inputs(*values: ArrayLike) -> tuple[tuple[int, ...], list[NDArray[np.float64]]]:
    """The values broadcast together: their shape, and each as a C-contiguous float64
    vector of its own (a copy: a view of ``np.broadcast_arrays`` is one numpy will
    make read-only, and numba warns when it types one)."""
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in values))
    return arrays[0].shape, [a.flatten() for a in arrays]  # flatten: always a new array
