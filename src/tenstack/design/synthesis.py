"""Design a stack for a requirement (issue 12): dimensions, springs and segment count.

The paper's last section asks to "estimate the radii of curvature required to
encompass the patients' colon". :func:`synthesise` answers the design
question behind it: which regular stack (:meth:`~tenstack.model.stack.Stack.regular`:
l1, h1, h2, h3, taper lambda, springs k and free-length ratio, n segments)
bends as far as :class:`~tenstack.io.requirements.Requirements` asks, its
whole body inside the lumen, stable with a margin, while holding the tip load,
with the smallest actuator force.

One design is judged by :func:`~tenstack.design.candidate.evaluate` (a pure,
module-level function, so a :class:`~tenstack.design.backends.Backend` can run
it anywhere, Dask included): the tension tau* at which the left cable, pulled
from rest with the tip load applied (and the requirement file's eyelet
friction), bends the stack as far as required, and every requirement checked
at that pose (:mod:`tenstack.design.candidate`). The chosen design becomes a
design file and a re-check command in :mod:`tenstack.design.chosen`.

The search is multi-objective -- actuator force, compliance against the tip
load, stability margin, stack length -- and uses pymoo's NSGA-II: a Pareto
front in one seeded run, with the requirements as constraints (pymoo's
constraint domination), where scipy's differential evolution gives one scalar
optimum per weighting. The Pareto member with the smallest actuator force is
then polished by a local constrained search on the force alone
(:mod:`tenstack.design.polish`, COBYLA, the requirements as constraints), and
the polished design is the chosen one.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from tenstack.design.backends import Backend, map_ordered
from tenstack.design.candidate import Candidate, evaluate
from tenstack.io.requirements import VARIABLES, Requirements
from tenstack.model.cables import Cables


def _evaluate_rows(req: Requirements, rows: tuple[tuple[float, ...], ...]) -> list[Candidate]:
    """A backend task: every design of a chunk of the population."""
    return [evaluate(req, x) for x in rows]


@dataclass(frozen=True)
class Synthesis:
    """The answer of :func:`synthesise`.

    ``front``: the Pareto members that meet every requirement (each judged on the
    from-rest map, :func:`evaluate`), smallest force first;
    ``best`` the first of them (None: no design met the requirements;
    ``nearest`` then is the least violating one found). ``evaluated``: every
    design the optimizer judged (for the figure), ``evaluations`` their count;
    ``seeded`` how many frictionless Pareto designs began the search
    (:func:`synthesise`, with friction; their frictionless search's
    ``plain_evaluations`` more designs were judged for it). ``polished``: the design
    the local search (:mod:`tenstack.design.polish`) found from NSGA-II's pick, with
    less force, meeting every requirement (then ``best`` and first on ``front``; None:
    it found none better), after ``polish_evaluations`` more designs judged.
    """

    requirements: Requirements
    front: tuple[Candidate, ...]
    best: Candidate | None
    nearest: Candidate | None
    evaluated: tuple[Candidate, ...]
    evaluations: int
    seeded: int = 0
    plain_evaluations: int = 0
    polished: Candidate | None = None
    polish_evaluations: int = 0

    @property
    def success(self) -> bool:
        return self.best is not None


def _non_dominated(F: np.ndarray) -> np.ndarray:
    keep = np.ones(len(F), bool)
    for i in range(len(F)):
        dominated = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        keep[i] = not dominated.any()
    return keep


def synthesise(req: Requirements, backend: Backend | None = None,
               chunk: int = 4) -> Synthesis:
    """The Pareto set of designs for ``req`` (module doc); seeded, each generation's
    designs evaluated in chunks of ``chunk`` on ``backend`` (None: here).

    With eyelet friction the frictionless problem is solved first (the same
    optimizer settings) and its Pareto front seeds the friction run's initial
    population (the rest drawn at random, seeded): the friction search then
    judges every frictionless Pareto design under friction, so its pick needs
    no more actuator force than the frictionless pick does under the same
    friction (when that one meets the requirements there). The friction map
    is the frictionless one made costlier, and the designs that bend with the
    least force frictionless are where to start; a random start with the few
    generations the budget allows found worse ones.
    """
    if req.friction is None:
        return _polish(pareto_search(req, backend, chunk), backend)
    plain = synthesise(replace(req, cables=Cables()), backend, chunk)
    seeds = tuple(c.x for c in plain.front[:req.optimizer.population])
    return _polish(replace(pareto_search(req, backend, chunk, seeds), seeded=len(seeds),
                           plain_evaluations=plain.evaluations + plain.polish_evaluations),
                   backend)


def _polish(syn: Synthesis, backend: Backend | None) -> Synthesis:
    """``syn`` with NSGA-II's smallest-force designs polished by the local constrained
    search (:func:`~tenstack.design.polish.polish`, from the front's designs, its
    independent runs on ``backend``), the polished design first on the front and
    chosen when it needs less force."""
    from functools import partial

    from tenstack.design.polish import polish

    req = syn.requirements
    if syn.best is None:
        return syn
    done = polish((syn.best, *syn.front), partial(evaluate, req), req,
                  req.search.bounds, req.optimizer.polish, backend)
    if not done.improved:
        return replace(syn, polish_evaluations=done.evaluations)
    return replace(syn, front=(done.best, *syn.front), best=done.best, polished=done.best,
                   polish_evaluations=done.evaluations)


def _initial(problem: Any, req: Requirements, seeds: tuple[tuple[float, ...], ...]
             ) -> Any:
    """The initial population: ``seeds`` first, then seeded random designs (pymoo's
    sampling; the segment count is rounded by the evaluation, as NSGA-II's are)."""
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    opt = req.optimizer
    if not seeds:
        return FloatRandomSampling()
    rest = opt.population - len(seeds)
    rng = np.random.default_rng(opt.seed)
    fill = FloatRandomSampling()(problem, rest, random_state=rng).get("X") if rest > 0 \
        else np.zeros((0, len(VARIABLES)))
    return np.vstack([np.array(seeds, dtype=float), fill])


def pareto_search(req: Requirements, backend: Backend | None = None, chunk: int = 4,
                  seeds: tuple[tuple[float, ...], ...] = ()) -> Synthesis:
    """NSGA-II alone on ``req`` (no polish, no frictionless seeding: what
    :func:`synthesise` builds on): the designs that meet every requirement on the
    Pareto front, smallest force first, ``seeds`` the start of the initial population
    (the rest seeded random designs), each generation evaluated in chunks of
    ``chunk`` on ``backend`` (None: here)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    bounds = np.array(req.search.bounds, dtype=float)
    seen: list[Candidate] = []

    class _Design(Problem):  # type: ignore[misc]
        def __init__(self) -> None:
            super().__init__(n_var=len(VARIABLES), n_obj=4, n_ieq_constr=4,
                             xl=bounds[:, 0], xu=bounds[:, 1])

        def _evaluate(self, X: np.ndarray, out: dict[str, Any], *args: Any,
                      **kwargs: Any) -> None:
            rows = [tuple(float(v) for v in r) for r in X]
            for i in range(len(rows)):  # whole segment counts
                rows[i] = (*rows[i][:-1], float(round(rows[i][-1])))
            tasks = [(req, tuple(rows[s:s + chunk])) for s in range(0, len(rows), chunk)]
            cands = [c for part in map_ordered(backend, _evaluate_rows, tasks) for c in part]
            seen.extend(cands)
            out["F"] = np.array([c.objectives() for c in cands])
            out["G"] = np.array([c.violations(req) for c in cands])

    opt = req.optimizer
    problem = _Design()
    minimize(problem, NSGA2(pop_size=opt.population, sampling=_initial(problem, req, seeds)),
             ("n_gen", opt.generations), seed=opt.seed, verbose=False)
    meets = [c for c in seen if c.meets]
    front: list[Candidate] = []
    if meets:
        F = np.array([c.objectives() for c in meets])
        members = [c for c, k in zip(meets, _non_dominated(F), strict=True) if k]
        unique = {c.x: c for c in members}
        front = sorted(unique.values(), key=lambda c: (c.tension, c.x))
    nearest = None
    if not front and seen:
        nearest = min(seen, key=lambda c: (sum(max(v, 0.0) for v in c.violations(req)), c.x))
    return Synthesis(req, tuple(front), front[0] if front else None, nearest, tuple(seen),
                     len(seen))
