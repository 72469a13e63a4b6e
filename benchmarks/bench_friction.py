"""Eyelet friction speed: one equilibrium, a 1,000-step trajectory (issue 11, item 6).

Targets: one equilibrium with friction <= 2 ms, a 1,000-step trajectory with
friction (a cycle through slip, stick and reversal) <= 1 s. The baseline,
measured in the same run, is the same computation without friction (the
frictionless code path); the ratio printed is friction / frictionless.
"One equilibrium" is timed as a step of a warm trajectory (the cost of one
more command on a path, the way a quasi-static equilibrium is computed) and
as a cold ``statics.equilibrium`` (the whole loading path from rest).

    python benchmarks/bench_friction.py
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack

STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
CABLES = Cables(0.2)


def best(f: Callable[[], object], repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    up = np.linspace(0.0, 0.6, 500)
    cycle = np.column_stack([np.concatenate([up, up[::-1]]), np.zeros(1000)])
    statics.trajectory(STACK, cycle[:20], cables=CABLES)  # compile the kernels
    statics.equilibrium(STACK, tensions=(0.5, 0.1), cables=CABLES)
    rows = []
    for name, cables in (("frictionless", None), ("mu = 0.2", CABLES)):
        traj = best(lambda c=cables: statics.trajectory(STACK, cycle, cables=c), 2)
        eq = best(lambda c=cables: statics.equilibrium(STACK, tensions=(0.5, 0.1), cables=c))
        rows.append((name, traj, traj / 1000, eq))
    print(f"{'':14s} {'1000-step cycle [s]':>20s} {'per step [ms]':>14s} "
          f"{'cold equilibrium [ms]':>22s}")
    for name, traj, step, eq in rows:
        print(f"{name:14s} {traj:20.3f} {1e3 * step:14.3f} {1e3 * eq:22.2f}")
    (_, t0, _s0, e0), (_, t1, s1, e1) = rows
    print(f"ratio friction / frictionless: trajectory {t1 / t0:.2f}, cold equilibrium "
          f"{e1 / e0:.2f}")
    print(f"targets: trajectory <= 1 s: {'met' if t1 <= 1 else 'NOT met'}; "
          f"one equilibrium (a warm step) <= 2 ms: {'met' if s1 <= 2e-3 else 'NOT met'}; "
          f"a cold equilibrium <= 2 ms: {'met' if e1 <= 2e-3 else 'NOT met'}")


if __name__ == "__main__":
    main()
