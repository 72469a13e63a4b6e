"""What the local processes buy `tenstack design` (issue 12): wall time, one process
against two, on examples/colon.toml (NSGA-II and the polish, its default budget).

The baseline, in the same run, is the serial search (``synthesise(req)``, the
evaluations one after another here); the parallel one runs every generation's
designs and the polish's independent runs on a
:class:`~tenstack.design.backends.ProcessBackend` of two spawned processes (its
start-up included). Reported: wall seconds, designs per second, the ratio, and
that both chose the same design.

    python benchmarks/bench_design_jobs.py [WORKERS]   # default 2
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from tenstack.design.backends import ProcessBackend
from tenstack.design.synthesis import synthesise
from tenstack.io.requirements import load_requirements

REQ = Path(__file__).resolve().parents[1] / "examples" / "colon.toml"


def main(workers: int) -> None:
    req = load_requirements(REQ)
    t = time.perf_counter()
    serial = synthesise(req)
    t_serial = time.perf_counter() - t
    t = time.perf_counter()
    with ProcessBackend(workers) as backend:
        parallel = synthesise(req, backend, chunk=1)
    t_parallel = time.perf_counter() - t
    n = serial.evaluations + serial.polish_evaluations
    assert serial.best is not None and parallel.best is not None
    print(f"serial: {t_serial:.1f} s wall, {n} designs ({n / t_serial:.2f} designs/s), "
          f"{serial.best.tension:.6g} N")
    print(f"{workers} processes: {t_parallel:.1f} s wall ({n / t_parallel:.2f} designs/s), "
          f"{parallel.best.tension:.6g} N; wall / serial = {t_parallel / t_serial:.3f}; "
          f"same design: {parallel.best == serial.best}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 2)
