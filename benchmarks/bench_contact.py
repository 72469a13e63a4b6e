"""The usable range min(alpha_sing, alpha_contact): batch kernel against the certified route.

Everything runs in this process on the same designs: random ones from the
paper's ranges (h3 = h1, l2 = lambda l1) and the paper's own grid (21 points
per axis, 194,481 designs). Prints designs per second of the batch kernel
(best of 3; alpha_sing given, as the design search gives it), of the
certified route run design by design, their ratio, the kernel's largest
error against the certified route and its share of designs handed to it.

    python benchmarks/bench_contact.py [N]

The machine is shared: the load average is printed with the figures.
"""

from __future__ import annotations

import os
import sys
import time

import numba
import numpy as np

from tenstack.batch.alpha_contact import fallback_fraction, usable_range, usable_range_certified
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.design.chunks import chunk
from tenstack.design.space import paper_space
from tenstack.model.segment import PARAMETERS, Segment

sys.path.insert(0, os.path.dirname(__file__))
from bench_alpha_sing import paper_designs
from bench_kernels import best_rate

CLEARANCES = (0.0, 0.05)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 400_000
    sets = {"random": paper_designs(n)}
    grid = chunk(paper_space(21), paper_space(21).size, 0)
    sets["paper grid 21^4"] = tuple(np.ascontiguousarray(grid.params[p]) for p in PARAMETERS)
    usable_range(*(x[:10] for x in sets["random"]))  # compile (or load the cache)
    print(f"numba threads: {numba.get_num_threads()} "
          f"(load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores)")
    m, k = 60, 300
    rng = np.random.default_rng(1)
    for name, d in sets.items():
        a = alpha_sing(*d)
        sample = rng.choice(len(a), k, replace=False)   # the grid is ordered: sample it
        for c in CLEARANCES:
            fast = best_rate(len(a), lambda d=d, a=a, c=c: usable_range(*d, c, alpha_sing=a), 3)
            segs = [Segment(*(float(x[i]) for x in d)) for i in sample]
            t0 = time.perf_counter()
            for s in segs[:m]:
                usable_range_certified(s, c)
            slow = m / (time.perf_counter() - t0)
            got = usable_range(*(x[sample] for x in d), c, alpha_sing=a[sample])
            err = max(abs(float(g) - usable_range_certified(s, c))
                      for g, s in zip(got, segs, strict=True))
            print(f"{name:<16} c = {c:<4g}: kernel {fast:>10,.0f} designs/s, certified "
                  f"{slow:>5,.0f}/s: {fast / slow:>7,.0f}x; max error {err:.1e} rad "
                  f"({k} designs); certified fallbacks "
                  f"{fallback_fraction(*d, c):.1e} of {len(a):,}")


if __name__ == "__main__":
    main()
