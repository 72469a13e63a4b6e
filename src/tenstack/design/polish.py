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
rest of the budget. The runs are independent tasks (each its own evaluations:
a run judges a design once, and its continuation inherits what it judged), so a
:class:`~tenstack.design.backends.Backend` may run them side by side: the answer
is the same on any backend. Deterministic: no randomness, the same points in the
same order.

Only points that meet every requirement (``meets``) are ever returned; the
answer is the one of them with the smallest force, the best start when none beats it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar

import numpy as np

from tenstack.design.backends import Backend, map_ordered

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
           bounds: Sequence[tuple[float, float]], budget: int,
           backend: Backend | None = None) -> Polished[C]:
    """The smallest-force design that meets every requirement near ``starts`` (module
    doc: successive halving over the first :data:`STARTS` of them that meet every
    requirement, smallest force first), judging at most ``budget`` designs with
    ``judge``; ``req`` is what ``violations`` reads, ``bounds`` the search box (the
    last variable, the segment count, is held). The runs are tasks on ``backend``
    (None: here, one after another); ``judge`` and ``req`` then travel to it (a
    module-level function, or a ``functools.partial`` of one)."""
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
    # the first runs: at least 3 (n + 2) designs each, COBYLA's smallest useful run
    share = max(budget // (2 * STARTS), 3 * (int(free.sum()) + 2))
    first = ok[:max(1, min(STARTS, budget // (2 * share)))]
    if len(first) == 1:
        runs = _runs(backend, judge, req, b, free, [(first[0], budget, {})])
        done = runs
    else:
        runs = _runs(backend, judge, req, b, free, [(c, share, {}) for c in first])
        kept = sorted(runs, key=lambda r: (r.best.tension, r.best.x))[:KEEP]
        rest = budget - sum(r.evaluations for r in runs)
        # the remainder of the rest goes to the best run
        more = [rest // len(kept) + (rest % len(kept) if k == 0 else 0)
                for k in range(len(kept))]
        done = runs + _runs(backend, judge, req, b, free,
                            [(r.best, m, r.seen) for r, m in zip(kept, more, strict=True)])
    best = min((r.best for r in done), key=lambda c: (c.tension, c.x))
    if not best.tension < ok[0].tension:
        best = ok[0]
    return Polished(best, sum(r.evaluations for r in done),
                    sum(r.restarts for r in done), best is not ok[0])


@dataclass(frozen=True)
class _Run(Generic[C]):
    """One COBYLA run (restarts included): its best design that meets every
    requirement (the start when none beats it), every design it judged (``seen``,
    its own and those it inherited), how many of them it judged itself and its
    restarts."""

    best: C
    seen: dict[tuple[float, ...], C]
    evaluations: int
    restarts: int


def _runs(backend: Backend | None, judge: Callable[[tuple[float, ...]], C], req: object,
          b: np.ndarray, free: np.ndarray,
          todo: list[tuple[C, int, dict[tuple[float, ...], C]]]) -> list[_Run[C]]:
    """:func:`_run` of every (start, share, seen) of ``todo``, in order, on ``backend``."""
    return list(map_ordered(backend, _run, [(judge, req, b, free, *t) for t in todo]))


def _run(judge: Callable[[tuple[float, ...]], C], req: object, b: np.ndarray,
         free: np.ndarray, start: C, share: int,
         inherited: dict[tuple[float, ...], C]) -> _Run[C]:
    """COBYLA from ``start``, restarted from its best point (module doc), judging at
    most ``share`` designs not in ``inherited`` (a backend task: a pure function of
    its arguments)."""
    from scipy.optimize import minimize

    lo, span = b[free, 0], b[free, 1] - b[free, 0]
    seen = dict(inherited)
    x0, n = np.asarray(start.x, dtype=float), int(free.sum())
    limit = len(seen) + max(share, 0)
    ref, best, restarts = start.tension, start, 0

    def judged(u: np.ndarray) -> C:
        nonlocal best
        x = x0.copy()
        x[free] = lo + np.clip(u, 0.0, 1.0) * span
        key = tuple(float(v) for v in x)
        if key not in seen:
            if len(seen) >= limit:
                raise _Spent
            seen[key] = judge(key)
        c = seen[key]
        if c.meets and c.tension < best.tension:
            best = c
        return c

    def objective(u: np.ndarray) -> float:
        c = judged(u)
        return c.tension / ref if math.isfinite(c.tension) else FAILED

    def slack(u: np.ndarray) -> np.ndarray:
        g = np.asarray(judged(u).violations(req), dtype=float)
        return np.asarray(-np.clip(g, -1.0, 1.0))

    rho = RHO_START
    while len(seen) < limit:
        before = best.tension
        u = (np.asarray(best.x, dtype=float)[free] - lo) / span
        restarts += 1
        try:
            minimize(objective, u, method="COBYLA", bounds=[(0.0, 1.0)] * n,
                     constraints=[{"type": "ineq", "fun": slack}],
                     # COBYLA wants at least n + 2 evaluations; the share itself
                     # is kept by ``judged`` (it ends the run when spent), COBYLA's
                     # own count (repeats included) must not end it first
                     options={"rhobeg": rho, "maxiter": max(2 * limit, n + 2)})
        except _Spent:
            break
        if best.tension > before * (1.0 - GAIN):
            break
        rho = max(0.5 * rho, RHO_MIN)
    return _Run(best, seen, len(seen) - len(inherited), restarts)


class _Spent(Exception):
    """The run's share of the budget is spent (ends COBYLA from inside its callback)."""
