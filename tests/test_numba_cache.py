"""The compiled kernels of this session were compiled into this session's cache.

conftest.py points NUMBA_CACHE_DIR at a new empty folder before numba is
imported, so no test passes on machine code compiled from older sources.
This checks that it worked: numba reads the variable, and the kernels'
cache files are written there, now.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np


def test_kernels_are_compiled_into_this_sessions_fresh_cache():
    import numba

    from tenstack.batch.alpha_sing import alpha_sing

    cache = Path(os.environ["NUMBA_CACHE_DIR"])
    assert cache.name.startswith("tenstack-numba-cache-")
    assert Path(numba.config.CACHE_DIR) == cache  # numba took the session's folder
    started = time.time()
    alpha_sing(np.array([1.0]), 1.0, 1.0, 1.0, 1.0)  # compiles, or loads this session's code
    index = list(cache.rglob("*alpha_sing*.nbi"))
    assert index, f"no alpha_sing kernel cached in {cache}"
    assert any(p.name.startswith("alpha_sing._alpha_sing_kernel") for p in index)
    # the folder was made for this session: every cache file is younger than it
    from conftest import NUMBA_CACHE_MADE as made

    assert all(p.stat().st_mtime >= made - 1 for p in cache.rglob("*.nbi"))
    assert made <= started
    src = Path(__file__).resolve().parents[1] / "src"
    import tenstack.batch.alpha_sing as module

    assert Path(module.__file__).resolve().is_relative_to(src)  # this checkout's code
