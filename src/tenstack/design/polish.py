"""Polish the smallest-force design of a synthesis (issue 12): a local constrained search.

NSGA-II (:mod:`tenstack.design.synthesis`) spreads its few generations over a
four-objective front, so its smallest actuator force is far from the constrained
minimum (examples/colon.toml: 6.13 N after 8 generations, 2.39 N after 35, still
falling; polished after 8, 0.711 N in 680 more evaluations). :func:`polish` finishes
that one objective locally:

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
a restart gains less than :data:`GAIN` of the force or the evaluation budget is
spent. Deterministic: no randomness, the same points in the same order.

Only points that meet every requirement (``meets``) are ever returned; the
answer is the one of them with the smallest force, the start when none beats it.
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


def polish(start: C, judge: Callable[[tuple[float, ...]], C], req: object,
           bounds: Sequence[tuple[float, float]], budget: int) -> Polished[C]:
    """The smallest-force design that meets every requirement near ``start`` (module
    doc), judging at most ``budget`` designs with ``judge``; ``req`` is what
    ``violations`` reads, ``bounds`` the search box (the last variable, the segment
    count, is held)."""
    from scipy.optimize import minimize

    b = np.asarray(bounds, dtype=float)
    free = b[:, 1] > b[:, 0]
    free[-1] = False
    x0 = np.asarray(start.x, dtype=float)
    if budget <= 0 or not free.any() or not start.meets or not math.isfinite(start.tension):
        return Polished(start, 0, 0)
    lo, span = b[free, 0], b[free, 1] - b[free, 0]
    ref = start.tension
    seen: dict[tuple[float, ...], C] = {}
    best = start

    def design(u: np.ndarray) -> tuple[float, ...]:
        x = x0.copy()
        x[free] = lo + np.clip(u, 0.0, 1.0) * span
        return tuple(float(v) for v in x)

    def judged(u: np.ndarray) -> C:
        nonlocal best
        x = design(u)
        if x not in seen:
            if len(seen) >= budget:
                raise _Spent
            c = judge(x)
            seen[x] = c
            if c.meets and c.tension < best.tension:
                best = c
        return seen[x]

    def objective(u: np.ndarray) -> float:
        c = judged(u)
        return c.tension / ref if math.isfinite(c.tension) else FAILED

    def slack(u: np.ndarray) -> np.ndarray:
        g = np.asarray(judged(u).violations(req), dtype=float)
        return np.asarray(-np.clip(g, -1.0, 1.0))

    restarts, rho = 0, RHO_START
    while len(seen) < budget:
        before = best.tension
        u = (np.asarray(best.x, dtype=float)[free] - lo) / span
        restarts += 1
        try:
            minimize(objective, u, method="COBYLA", bounds=[(0.0, 1.0)] * int(free.sum()),
                     constraints=[{"type": "ineq", "fun": slack}],
                     # COBYLA wants at least n + 2 evaluations; the budget itself is
                     # kept by ``judged`` (it ends the run when spent)
                     options={"rhobeg": rho, "maxiter": max(budget, int(free.sum()) + 2)})
        except _Spent:
            break
        if best.tension > before * (1.0 - GAIN):
            break
        rho = max(0.5 * rho, RHO_MIN)
    return Polished(best, len(seen), restarts, best is not start)


class _Spent(Exception):
    """The evaluation budget is spent (ends COBYLA from inside its callback)."""
