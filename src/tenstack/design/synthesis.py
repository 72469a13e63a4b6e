"""Design a stack for a requirement (issue 12): dimensions, springs and segment count.

The paper's last section asks to "estimate the radii of curvature required to
encompass the patients' colon". :func:`synthesise` answers the design
question behind it: which regular stack (:meth:`~tenstack.model.stack.Stack.regular`:
l1, h1, h2, h3, taper lambda, springs k and free-length ratio, n segments)
bends as far as :class:`~tenstack.io.requirements.Requirements` asks, its
whole body inside the lumen, stable with a margin, while holding the tip load,
with the smallest actuator force.

One design is judged by :func:`evaluate` (a pure, module-level function, so a
:class:`~tenstack.design.backends.Backend` can run it anywhere, Dask included):
the left cable pulls from rest with the tip load applied, exactly as
:func:`~tenstack.statics.equilibrium` drives it; the tension tau* at which the
tip angle reaches the requirement is found on one continuation
(:func:`~tenstack.statics.trajectory`) and then refined on the from-rest map
itself (regula falsi safeguarded by bisection on
:func:`~tenstack.statics.equilibrium`), so the claims hold for the command the
design file reports. With eyelet friction (the requirement file's
``[cables]``) both the ramp and the refinement run with it: the from-rest map
tau -> theta is then the loading branch through slipping and sticking eyelets,
monotone and continuous but not smooth where an eyelet changes state, so tau*
is found by bracketing only (no derivative is used), and the design file gets
the ``[cables]`` table. At that pose: the lumen
(:func:`~tenstack.design.bending.lumen_excess`), the stability margin,
feasibility (contacts, clearance)
and the tip compliance (:func:`~tenstack.statics.compliance`; with friction the
worst direction of the stick/slip response to a further tip force,
:mod:`tenstack.statics.friction_compliance`).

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

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from tenstack.design.backends import Backend, map_ordered
from tenstack.design.bending import bend_of, bent_enough, lumen_excess, radius_of
from tenstack.io.designfile import Design, dump_design
from tenstack.io.requirements import VARIABLES, Requirements
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics import compliance, equilibrium, model, trajectory
from tenstack.statics.friction_compliance import friction_compliance
from tenstack.statics.results import Equilibrium

#: Samples of the tension ramp that brackets tau*.
RAMP_SAMPLES = 24
#: The ramp goes up to this x k x the stack's home cable length.
RAMP_SPAN = 4.0
#: Secant steps refining tau* on the from-rest map, and their angle tolerance [rad].
REFINE_STEPS = 40
ANGLE_TOL = 1e-10


def stack_for(x: Sequence[float]) -> Stack:
    """The regular stack of a search vector (:data:`~tenstack.io.requirements.VARIABLES`)."""
    l1, h1, h2, h3, lam, k, ratio, n = (float(v) for v in x)
    seg = Segment(h1, h2, h3, l1, lam * l1)
    return Stack.regular(seg, round(n), Springs(k, k, ratio))


@dataclass(frozen=True)
class Candidate:
    """One design judged against the requirements (:func:`evaluate`).

    ``tension`` tau* (NaN: the bend is not reached stably), ``angle`` the tip
    angle reached and ``radius`` the radius of curvature
    (:func:`~tenstack.statics.curvature`) (at tau*, else the largest bend on
    the ramp), ``lumen`` the excess
    of :func:`lumen_excess`, ``margin`` the smallest Hessian eigenvalue,
    ``compliance`` the largest tip deflection per unit force (2-norm of the
    force block of C; with friction the worst direction of the stick/slip
    response, :func:`_compliance`), ``length`` the home height; ``meets`` every
    requirement.
    """

    x: tuple[float, ...]
    tension: float
    angle: float
    lumen: float
    margin: float
    compliance: float
    length: float
    feasible: bool
    meets: bool
    reason: str
    alphas: tuple[float, ...] = ()
    radius: float = math.nan

    def objectives(self) -> tuple[float, float, float, float]:
        """(force, compliance, -margin, length), all minimised; a failed design is worst."""
        if not math.isfinite(self.tension):
            return (1e30, 1e30, 1e30, self.length)
        return (self.tension, self.compliance, -self.margin, self.length)

    def violations(self, req: Requirements) -> tuple[float, float, float, float]:
        """(bend short: angle [rad] or 1 - required / reached radius, lumen excess,
        margin short, compliance beyond 1 / min_stiffness per unit of it), each <= 0
        when met (pymoo's G)."""
        if req.tip_angle is not None:
            short = req.tip_angle - self.angle if math.isfinite(self.angle) else req.tip_angle
        else:
            short = 1.0 - req.bend * self.radius if math.isfinite(self.radius) else 1.0
        return (short, self.lumen if math.isfinite(self.lumen) else 1e30,
                req.min_margin - self.margin if math.isfinite(self.margin) else 1e30,
                _stiffness_short(req, self.compliance))

    def to_dict(self) -> dict[str, Any]:
        names = dict(zip(VARIABLES, self.x, strict=True))
        return {"design": {k: (round(v) if k == "segments" else v) for k, v in
                           names.items()},
                "tension": _num(self.tension), "tip_angle": _num(self.angle),
                "radius_of_curvature": _num(self.radius),
                "lumen_excess": _num(self.lumen), "margin": _num(self.margin),
                "compliance": _num(self.compliance),
                "stiffness": _num(1.0 / self.compliance if self.compliance > 0 else math.inf),
                "length": self.length, "feasible": self.feasible, "meets": self.meets,
                "reason": self.reason, "alphas": list(self.alphas)}


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def _bent(stack: Stack, tau: float, req: Requirements) -> Equilibrium:
    return equilibrium(stack, tensions=(tau, 0.0), tip_force=req.tip_load,
                       cables=req.friction)


def evaluate(req: Requirements, x: Sequence[float]) -> Candidate:
    """Judge design ``x`` (module doc): tau* bracketed on the ramp, located on the
    from-rest map, and every requirement checked at its from-rest equilibrium."""
    xs = tuple(float(v) for v in x)
    try:
        stack = stack_for(xs)
    except ValueError as exc:
        return _failed(xs, math.nan, math.nan, str(exc))
    m = model(stack)
    length = float(sum(s.h1 + s.h2 + s.h3 for s in stack.segments))
    top = RAMP_SPAN * m.stiffness * float(np.sum(m.home_lengths))
    taus = np.linspace(0.0, top, RAMP_SAMPLES)
    ramp = trajectory(stack, np.column_stack([taus, np.zeros_like(taus)]), "tension",
                      req.tip_load, resume=False, cables=req.friction)
    good = ramp.ok & ramp.stable & ramp.feasible
    theta = bend_of(req, stack, ramp.alphas, ramp.tips, good)
    k = 0
    while k < len(taus) and good[k] and theta[k] < req.bend:
        k += 1
    if k == len(taus) or not good[k] or k == 0 or any(s.step <= k for s in ramp.snaps):
        what = "tip angle" if req.tip_angle is not None else "radius of curvature"
        why = (f"the {what} is not reached stably on the way (a snap-through, contact "
               "or instability first)" if k < len(taus) else
               f"the {what} is not reached below tension {top:.6g}")
        if not good.any():
            return _failed(xs, math.nan, length, why)
        i = int(np.nanargmax(np.where(good, theta, np.nan)))
        return _failed(xs, abs(float(ramp.tips[i, 2])), length, why,
                       radius_of(stack, ramp.alphas[i]))
    w = (req.bend - theta[k - 1]) / (theta[k] - theta[k - 1])
    tau = float(taus[k - 1] + w * (taus[k] - taus[k - 1]))
    tau = _refine(stack, req, tau, (float(taus[k - 1]), float(taus[k])))
    eq = _bent(stack, tau, req)
    if not eq.success:
        return _failed(xs, math.nan, length, eq.reason)
    angle, radius = abs(float(eq.tip[2])), radius_of(stack, eq.alphas)
    lumen = lumen_excess(stack, eq.alphas, eq.tip, req.lumen_diameter)
    cxy = _compliance(stack, eq, req)
    meets = bool(eq.stable and eq.feasible and bent_enough(req, angle, radius)
                 and lumen <= 0 and eq.min_eigenvalue >= req.min_margin
                 and _stiffness_short(req, cxy) <= 0)
    why = "meets every requirement" if meets else _why(req, eq, angle, radius, lumen, cxy)
    return Candidate(xs, tau, angle, lumen, float(eq.min_eigenvalue), cxy, length,
                     bool(eq.feasible), meets, why, tuple(float(a) for a in eq.alphas),
                     radius)


def _compliance(stack: Stack, eq: Equilibrium, req: Requirements) -> float:
    """The largest tip deflection per unit further tip force at ``eq``: the 2-norm of the
    force block of :func:`~tenstack.statics.compliance`'s C, or with eyelet friction
    the worst direction of the incremental stick/slip response
    (:func:`~tenstack.statics.friction_compliance.friction_compliance`)."""
    if req.friction is not None:
        fc = friction_compliance(stack, eq, req.friction)
        return fc.worst if fc.success else math.inf
    comp = compliance(stack, eq)
    return float(np.linalg.norm(comp.compliance[:2, :2], 2)) if comp.success else math.inf


def _stiffness_short(req: Requirements, compliance: float) -> float:
    """compliance x min_stiffness - 1 (<= 0: stiff enough; a compliance is >= 0)."""
    if req.min_stiffness == 0:
        return -1.0
    return compliance * req.min_stiffness - 1.0 if math.isfinite(compliance) else 1e30


def _why(req: Requirements, eq: Equilibrium, angle: float, radius: float, lumen: float,
         cxy: float) -> str:
    out = []
    if not eq.stable:
        out.append("unstable")
    if not eq.feasible:
        out.append("infeasible (bodies through each other)")
    if not bent_enough(req, angle, radius):
        out.append(f"tip angle {angle:.6g} < {req.bend:.6g} rad" if req.tip_angle is not None
                   else f"radius of curvature {radius:.6g} > {req.radius!r}")
    if lumen > 0:
        out.append(f"leaves the lumen by {lumen:.6g}")
    if eq.min_eigenvalue < req.min_margin:
        out.append(f"margin {eq.min_eigenvalue:.6g} < {req.min_margin:.6g}")
    if _stiffness_short(req, cxy) > 0:
        out.append(f"tip stiffness {1 / cxy:.6g} < {req.min_stiffness:.6g}")
    return "; ".join(out)


def _refine(stack: Stack, req: Requirements, tau: float, bracket: tuple[float, float]) -> float:
    """tau with |theta(tau)| = tip_angle on the from-rest map, to :data:`ANGLE_TOL`
    (or |kappa(tau)| = 1 / radius to :data:`ANGLE_TOL` relative, :func:`bend_of`):
    regula falsi (Illinois) in the ramp's bracket, widened to [0, hi] where the
    from-rest map already reaches the angle at its low end. With eyelet friction
    a bisection replaces the step whenever two steps have not halved the
    bracket (a kink of the map, where an eyelet sticks or slips, must not stall
    it; the frictionless map is smooth there and keeps its steps); it ends on
    the side that reaches the angle."""

    def f(t: float) -> float:
        eq = _bent(stack, t, req)
        if not eq.success:
            return math.nan
        return float(bend_of(req, stack, eq.alphas, eq.tip)[0]) - req.bend

    lo, hi = bracket
    f_lo, f_hi = f(lo), f(hi)
    if not f_lo < 0:
        lo, f_lo = 0.0, f(0.0)
    if not (f_lo < 0 <= f_hi):
        return hi
    side, reached = 0, f_hi
    widths, kinked = [hi - lo, hi - lo], req.friction is not None
    tol = ANGLE_TOL if req.tip_angle is not None else ANGLE_TOL * req.bend
    for _ in range(REFINE_STEPS):
        t = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        if not lo < t < hi or (kinked and hi - lo > 0.5 * widths[-2]):
            t = 0.5 * (lo + hi)
        widths.append(hi - lo)
        ft = f(t)
        if not math.isfinite(ft):
            return hi
        if ft >= 0:
            hi, f_hi, reached = t, ft, ft
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            lo, f_lo = t, ft
            if side == -1:
                f_hi *= 0.5
            side = -1
        if reached <= tol or hi - lo <= 4e-16 * hi:
            break
    return hi


def _failed(x: tuple[float, ...], angle: float, length: float, why: str,
            radius: float = math.nan) -> Candidate:
    return Candidate(x, math.nan, angle, math.nan, math.nan, math.inf, length, False, False,
                     why, (), radius)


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
        return _polish(_search(req, backend, chunk, ()))
    plain = synthesise(replace(req, cables=Cables()), backend, chunk)
    seeds = tuple(c.x for c in plain.front[:req.optimizer.population])
    return _polish(replace(_search(req, backend, chunk, seeds), seeded=len(seeds),
                           plain_evaluations=plain.evaluations + plain.polish_evaluations))


def _polish(syn: Synthesis) -> Synthesis:
    """``syn`` with NSGA-II's smallest-force designs polished by the local constrained
    search (:func:`~tenstack.design.polish.polish`, from the front's designs; here:
    its steps are sequential), the polished design first on the front and chosen
    when it needs less force."""
    from tenstack.design.polish import polish

    req = syn.requirements
    if syn.best is None:
        return syn
    done = polish((syn.best, *syn.front), lambda x: evaluate(req, x), req,
                  req.search.bounds, req.optimizer.polish)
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


def _search(req: Requirements, backend: Backend | None, chunk: int,
            seeds: tuple[tuple[float, ...], ...]) -> Synthesis:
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


def chosen_design(syn: Synthesis) -> Design:
    """The best design as a :class:`~tenstack.io.designfile.Design` (segment, springs,
    ``[stack] segments``, the requirement file's ``units``)."""
    if syn.best is None:
        raise ValueError("no design meets the requirements")
    stack = stack_for(syn.best.x)
    k, ratio = syn.best.x[VARIABLES.index("k")], syn.best.x[VARIABLES.index("free_length_ratio")]
    extra: dict[str, Any] = {"stack": {"segments": stack.n}}
    units = syn.requirements.units
    if not units.dimensionless:
        extra["units"] = {"length": units.length, "force": units.force}
    if syn.requirements.cables != Cables():
        extra["cables"] = syn.requirements.cables.to_table()
    return Design(stack.segments[0], Springs(k, k, ratio), extra)


def design_file(syn: Synthesis) -> str:
    """The chosen design as design-file text (:func:`~tenstack.io.designfile.dump_design`)."""
    return dump_design(chosen_design(syn))


def check_command(syn: Synthesis, path: str) -> str:
    """The ``tenstack stack equilibrium`` call that re-checks the chosen design."""
    if syn.best is None:
        raise ValueError("no design meets the requirements")
    fx, fy = syn.requirements.tip_load
    cmd = (f"tenstack stack equilibrium --design {path} --tensions {syn.best.tension!r} 0 "
           f"--tip-force {fx!r} {fy!r}")
    cables = syn.requirements.friction
    if cables is not None:  # in the design file too; stated so the check reads it
        mus = cables.friction
        cmd += " --friction " + (",".join(repr(v) for v in mus) if isinstance(mus, tuple)
                                 else repr(mus))
    return cmd
