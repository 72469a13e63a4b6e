"""What the design polish buys (issue 12): smallest force against CPU time.

examples/colon.toml's NSGA-II run (its [optimizer] population, generations and
seed) and, from its smallest-force design, the local polish
(:mod:`tenstack.design.polish`) at several evaluation budgets. The baseline,
measured in the same run, is NSGA-II alone with more generations for about the
CPU time of the longest polish. Reported: the smallest force that meets every
requirement, the designs judged and the CPU seconds, with the force ratio
against the baseline.

    python benchmarks/bench_design_polish.py [BUDGET ...]   # default 120 480 800
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

from tenstack.design.candidate import evaluate
from tenstack.design.polish import polish
from tenstack.design.synthesis import pareto_search
from tenstack.io.requirements import load_requirements

REQ = Path(__file__).resolve().parents[1] / "examples" / "colon.toml"


def main(budgets: list[int]) -> None:
    req = load_requirements(REQ)
    t = time.process_time()
    syn = pareto_search(req)
    nsga = time.process_time() - t
    assert syn.best is not None
    print(f"NSGA-II {req.optimizer.generations} generations: {syn.best.tension:.6g} N, "
          f"{syn.evaluations} designs, {nsga:.1f} s CPU ({syn.evaluations / nsga:.1f} "
          "designs/s)")
    rows = []
    for budget in budgets:
        t = time.process_time()
        done = polish((syn.best, *syn.front), lambda x: evaluate(req, x), req, req.search.bounds,
                      budget)
        rows.append((budget, done.best.tension, done.evaluations, time.process_time() - t))
    longest = nsga + max(r[3] for r in rows)
    gens = max(req.optimizer.generations,
               round(req.optimizer.generations * longest / nsga))
    t = time.process_time()
    base = pareto_search(replace(req, optimizer=replace(req.optimizer, generations=gens)))
    cpu_base = time.process_time() - t
    assert base.best is not None
    print(f"baseline NSGA-II {gens} generations: {base.best.tension:.6g} N, "
          f"{base.evaluations} designs, {cpu_base:.1f} s CPU "
          f"({base.evaluations / cpu_base:.1f} designs/s)")
    for budget, force, n, cpu in rows:
        print(f"+ polish (budget {budget}): {force:.6g} N, {n} designs "
              f"({n / cpu:.1f} designs/s), {nsga + cpu:.1f} s CPU in all; force / baseline = "
              f"{force / base.best.tension:.3f}")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [120, 480, 800])
