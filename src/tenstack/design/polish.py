"""Polish the smallest-force designs of a synthesis (issue 12): a local constrained search.

NSGA-II (:mod:`tenstack.design.synthesis`) spreads its few generations over a
four-objective front, so its smallest actuator force is far from the constrained
minimum (examples/colon.toml: 6.13 N after 8 generations, 2.39 N after 35, still
falling). :func:`polish` finishes that one objective locally:

    min tau*(x)  subject to  every requirement's violation g_i(x) <= 0,  lo <= x <= hi,

on the same judgement (:func:`~tenstack.design.candidate.evaluate`, each point on its
from-rest map), over the continuous variables of the search box (the segment count
and any variable with lo = hi stay at the start's value). The method is scipy's
COBYLA (derivative-free, linear models of the objective and of the constraints in
a trust region): tau* is smooth where the design stays in one regime, but a
trial point may fail (a snap-through first, the bend out of reach), where no
derivative exists. The variables are scaled to [0, 1] by their bounds; a failed
point counts as ten times the start's force with its violations clipped to 1,
so it only repels. COBYLA stops when its trust region is small; it is restarted
from the best point found (trust radius 0.1, 0.05, then 0.025 of the box) until
a restart gains less than :data:`GAIN` of the force or the run's budget is spent.

The landscape has many local minima (the regimes: which cable, which contact,
where the stiffness requirement binds), and one COBYLA run from NSGA-II's single
smallest-force design lands in whichever basin the implementation's first steps
reach: on examples/colon.toml 0.30 N under scipy 1.15, 2.12 N under 1.17 (whose
COBYLA is PRIMA's).
So the polish is a successive halving over several starts: up to :data:`STARTS`
of the given designs (smallest force first) each get a short run (half the
budget, shared equally), and the :data:`KEEP` best of those go on with the
rest of the budget. Deterministic: no randomness, the same points in the same
order.

Only points that meet every requirement (``meets``) are ever returned; the
answer is the one of them with the smallest force, the best start when none beats it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

import numpy as np

#: A restart that lowers the force by less than this fraction ends the polish.
GAIN = 1e-3
#: The first trust radius (fraction of each variable's range) and the smallest one.
RHO_START = 0.1
RHO_MIN = 0.025
#: A failed point's objective, in units of the start's force.
FAILED = 10.0
#: Designs given a short first run, and the best of those that go on.
STARTS = 8
KEEP = 2


class Judged(Protocol):
    """What :func:`polish` reads of a judged design (a synthesis Candidate)."""

    @property
    def x(self) -> tuple[float, ...]: ...
    @property
    def tension(self) -> float: ...
    @property
    def meets(self) -> bool: ...
    def violations(self, req: Any, /) -> tuple[float, float, float, float]: ...


C = TypeVar("C", bound=Judged)


@dataclass(frozen=True)
class Polished(Generic[C]):
    """The answer of :func:`polish`: ``best`` (the start when nothing better met every
    requirement; ``improved`` says which), ``evaluations`` the designs judged,
    ``restarts`` the COBYLA runs."""

    best: C
    evaluations: int
    restarts: int
    improved: bool = False


def polish(starts: Sequence[C], judge: Callable[[tuple[float, ...]], C], req: object,
           bounds: Sequence[tuple[float, float]], budget: int) -> Polished[C]:
    """The smallest-force design that meets every requirement near ``starts`` (module
    doc: successive halving over the first :data:`STARTS` of them that meet every
    requirement, smallest force first), judging at most ``budget`` designs with
    ``judge``; ``req`` is what ``violations`` reads, ``bounds`` the search box (the
    last variable, the segment count, is held)."""
    b = np.asarray(bounds, dtype=float)
    free = b[:, 1] > b[:, 0]
    free[-1] = False
    unique: dict[tuple[float, ...], C] = {}
    for c in starts:  # one run per design
        unique.setdefault(c.x, c)
    ok = sorted((c for c in unique.values() if c.meets and math.isfinite(c.tension)),
                key=lambda c: (c.tension, c.x))
    if not ok or budget <= 0 or not free.any():
        return Polished(ok[0] if ok else starts[0], 0, 0)
    search = _Search(judge, req, b, free, budget)
    # the first runs: at least 3 (n + 2) designs each, COBYLA's smallest useful run
    share = max(budget // (2 * STARTS), 3 * (int(free.sum()) + 2))
    first = ok[:max(1, min(STARTS, budget // (2 * share)))]
    runs = [search.run(c, share if len(first) > 1 else budget) for c in first]
    kept = sorted(runs, key=lambda c: c.tension)[:KEEP] if len(first) > 1 else []
    for k, c in enumerate(kept):
        search.run(c, (budget - search.evaluations) // (len(kept) - k))
    best = search.best if search.best is not None and search.best.tension < ok[0].tension \
        else ok[0]
    return Polished(best, search.evaluations, search.restarts, best is not ok[0])


class _Search(Generic[C]):
    """The evaluations of one :func:`polish`, shared by its runs: a design judged
    once is never judged again (and counts once against the budget)."""

    def __init__(self, judge: Callable[[tuple[float, ...]], C], req: object,
                 b: np.ndarray, free: np.ndarray, budget: int) -> None:
        self.judge, self.req, self.free, self.budget = judge, req, free, budget
        self.lo, self.span = b[free, 0], b[free, 1] - b[free, 0]
        self.seen: dict[tuple[float, ...], C] = {}
        self.best: C | None = None
        self.restarts = 0

    @property
    def evaluations(self) -> int:
        return len(self.seen)

    def run(self, start: C, share: int) -> C:
        """COBYLA from ``start``, restarted from its best point (module doc), judging
        at most ``share`` more designs; its best design that meets every requirement."""
        from scipy.optimize import minimize

        x0, n = np.asarray(start.x, dtype=float), int(self.free.sum())
        limit = min(self.budget, self.evaluations + max(share, 0))
        ref, best = start.tension, start

        def judged(u: np.ndarray) -> C:
            nonlocal best
            x = x0.copy()
            x[self.free] = self.lo + np.clip(u, 0.0, 1.0) * self.span
            key = tuple(float(v) for v in x)
            if key not in self.seen:
                if self.evaluations >= limit:
                    raise _Spent
                self.seen[key] = self.judge(key)
            c = self.seen[key]
            if c.meets and c.tension < best.tension:
                best = c
            return c

        def objective(u: np.ndarray) -> float:
            c = judged(u)
            return c.tension / ref if math.isfinite(c.tension) else FAILED

        def slack(u: np.ndarray) -> np.ndarray:
            g = np.asarray(judged(u).violations(self.req), dtype=float)
            return np.asarray(-np.clip(g, -1.0, 1.0))

        rho = RHO_START
        while self.evaluations < limit:
            before = best.tension
            u = (np.asarray(best.x, dtype=float)[self.free] - self.lo) / self.span
            self.restarts += 1
            try:
                minimize(objective, u, method="COBYLA", bounds=[(0.0, 1.0)] * n,
                         constraints=[{"type": "ineq", "fun": slack}],
                         # COBYLA wants at least n + 2 evaluations; the budget itself
                         # is kept by ``judged`` (it ends the run when spent)
                         options={"rhobeg": rho, "maxiter": max(self.budget, n + 2)})
            except _Spent:
                break
            if best.tension > before * (1.0 - GAIN):
                break
            rho = max(0.5 * rho, RHO_MIN)
        if self.best is None or best.tension < self.best.tension:
            self.best = best
        return best


class _Spent(Exception):
    """The evaluation budget is spent (ends COBYLA from inside its callback)."""
