"""Shared test settings.

* hypothesis is derandomized, so every run is the same;
* compiled kernels go to a fresh numba cache for the session, so a green run
  never means old compiled code (numba reads NUMBA_CACHE_DIR when it is first
  imported, which is after this file);
* subprocesses (``python -m tenstack ...``) import this checkout's ``src``,
  whatever is installed, exactly as the tests themselves do;
* mpmath's working precision is restored after every test (a test that sets
  ``mpmath.mp.dps`` must not change the next one's; use ``mpmath.workdps``);
* ``HYPOTHESIS_PROFILE=fuzz`` runs the command-line fuzz test at length;
  ``mutation`` (set by ``tools/mutation.sh``) runs 12 examples per property;
* under mutmut every test starts with empty tenstack caches (see below).
"""

import atexit
import os
import shutil
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, settings

_SRC = str(Path(__file__).resolve().parents[1] / "src")
# One fresh cache per session. pytest-xdist's workers import this file after
# the controller did and inherit its environment: they share the controller's
# folder (numba writes cache files by rename, so they may compile side by
# side), and only the controller removes it.
_SHARED = "TENSTACK_TEST_NUMBA_CACHE"
if _SHARED in os.environ and "PYTEST_XDIST_WORKER" in os.environ:
    _NUMBA_CACHE, _made = os.environ[_SHARED].split(os.pathsep)
    NUMBA_CACHE_MADE = float(_made)
else:
    #: when this session's cache folder was made (its own mtime moves as files arrive)
    NUMBA_CACHE_MADE = time.time()
    _NUMBA_CACHE = tempfile.mkdtemp(prefix="tenstack-numba-cache-")
    os.environ[_SHARED] = os.pathsep.join([_NUMBA_CACHE, repr(NUMBA_CACHE_MADE)])
    atexit.register(shutil.rmtree, _NUMBA_CACHE, ignore_errors=True)
os.environ["NUMBA_CACHE_DIR"] = _NUMBA_CACHE
if not os.environ.get("PYTHONPATH", "").startswith(_SRC):
    os.environ["PYTHONPATH"] = os.pathsep.join(
        [_SRC, *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))])

settings.register_profile(
    "tenstack", derandomize=True, deadline=None, max_examples=60,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "fuzz", derandomize=False, deadline=None, max_examples=2000,
    suppress_health_check=[HealthCheck.too_slow],
)
# tools/mutation.sh: each mutant reruns the tests, so fewer examples (a lower
# bound on what the full profile kills) and no shrinking (a failure is a kill:
# shrinking it only runs into mutmut's time limit)
settings.register_profile("mutation", parent=settings.get_profile("tenstack"), max_examples=12,
                          phases=(Phase.explicit, Phase.reuse, Phase.generate))
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "tenstack"))

#: The numba cache of this session (tests/test_numba_cache.py checks it is filled).
NUMBA_CACHE_DIR = _NUMBA_CACHE


@pytest.fixture(autouse=True)
def _restore_mpmath_precision():
    try:
        import mpmath
    except ImportError:  # pragma: no cover - mpmath is a test dependency
        yield
        return
    prec = mpmath.mp.prec
    yield
    mpmath.mp.prec = prec


#: set by mutmut (tools/mutation.sh) in its runs: "stats", "" or a mutant's name
_UNDER_MUTMUT = "MUTANT_UNDER_TEST" in os.environ


@pytest.fixture(autouse=True)
def _fresh_caches_under_mutmut():
    """Under mutmut every test starts with empty tenstack caches (``statics.model``'s
    models, certified contact angles, ...). A cache filled by an earlier test hides
    the code it skips from mutmut's record of which tests reach which function, so
    a mutant there would be run only against the test that happened to fill it."""
    if _UNDER_MUTMUT:
        import sys

        for name, module in list(sys.modules.items()):
            if name.startswith("tenstack.") and module is not None:
                for obj in list(vars(module).values()):
                    clear = getattr(obj, "cache_clear", None)
                    if callable(clear) and getattr(obj, "__module__", "") == name:
                        clear()
    yield


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Files that hold a ``slow`` test run first, the rest in their usual order.

    pytest-xdist hands out whole files (``--dist loadfile``) in this order, so
    the longest start first and no worker is left alone with one at the end
    (longest-processing-time-first scheduling).
    """
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow)
