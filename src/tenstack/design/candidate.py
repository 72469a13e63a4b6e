"""One design judged against a requirement (issue 12): :func:`evaluate` and its
:class:`Candidate`, the unit :mod:`tenstack.design.synthesis`' search calls.

A design is a search vector of :data:`~tenstack.io.requirements.VARIABLES`, the
regular stack of :func:`stack_for`. :func:`evaluate` is a pure, module-level
function, so a :class:`~tenstack.design.backends.Backend` can run it anywhere,
Dask included: the left cable pulls from rest with the tip load applied,
exactly as :func:`~tenstack.statics.equilibrium` drives it; the tension tau* at
which the tip angle reaches the requirement is found on one continuation
(:func:`~tenstack.statics.trajectory`) and then refined on the from-rest map
itself (regula falsi safeguarded by bisection on
:func:`~tenstack.statics.equilibrium`), so the claims hold for the command the
design file reports. With eyelet friction (the requirement file's
``[cables]``) both the ramp and the refinement run with it: the from-rest map
tau -> theta is then the loading branch through slipping and sticking eyelets,
monotone and continuous but not smooth where an eyelet changes state, so tau*
is found by bracketing only (no derivative is used). At that pose: the lumen
(:func:`~tenstack.design.bending.lumen_excess`), the stability margin,
feasibility (contacts, clearance) and the tip compliance
(:func:`~tenstack.statics.compliance`; with friction the worst direction of the
stick/slip response to a further tip force,
:mod:`tenstack.statics.friction_compliance`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tenstack.design.bending import bend_of, bent_enough, lumen_excess, radius_of
from tenstack.io.requirements import VARIABLES, Requirements
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics import compliance, equilibrium, model, trajectory
from tenstack.statics.friction_compliance import friction_compliance
from tenstack.statics.model import FloatArray
from tenstack.statics.results import Equilibrium
from tenstack.statics.trajectory import Until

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
                      req.tip_load, resume=False, cables=req.friction,
                      until=_bracketed(req, stack))
    good = ramp.ok & ramp.stable & ramp.feasible
    theta = bend_of(req, stack, ramp.alphas, ramp.tips, good)
    k = 0
    while k < len(ramp.ok) and good[k] and theta[k] < req.bend:
        k += 1
    if k == len(ramp.ok) or not good[k] or k == 0 or any(s.step <= k for s in ramp.snaps):
        what = "tip angle" if req.tip_angle is not None else "radius of curvature"
        why = (f"the {what} is not reached stably on the way (a snap-through, contact "
               "or instability first)" if k < len(ramp.ok) else
               f"the {what} is not reached below tension {top:.6g}")
        if not good.any():
            return _failed(xs, math.nan, length, why)
        i = int(np.nanargmax(np.where(good, theta, np.nan)))
        return _failed(xs, abs(float(ramp.tips[i, 2])), length, why,
                       radius_of(stack, ramp.alphas[i]))
    tau, eq = _refine(stack, req, (float(taus[k - 1]), float(taus[k])))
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


def _bracketed(req: Requirements, stack: Stack) -> Until | None:
    """The ramp's stop (:func:`~tenstack.statics.trajectory`'s ``until``) at the
    first row past the tip angle when every row before it was stable, feasible
    and short of it with no snap-through (the bracket :func:`evaluate` takes then;
    the rows after it are not read). A required radius reads every row."""
    if req.tip_angle is None:
        return None
    clean = True

    def until(i: int, alphas: FloatArray, tip: FloatArray, good: bool, snaps: int) -> bool:
        nonlocal clean
        past = good and float(bend_of(req, stack, alphas, tip)[0]) >= req.bend
        if past and clean and snaps == 0 and i > 0:
            return True
        clean = clean and good and not past
        return False

    return until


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


def _refine(stack: Stack, req: Requirements,
            bracket: tuple[float, float]) -> tuple[float, Equilibrium]:
    """tau with |theta(tau)| = tip_angle on the from-rest map, to :data:`ANGLE_TOL`
    (or |kappa(tau)| = 1 / radius to :data:`ANGLE_TOL` relative, :func:`bend_of`),
    and its from-rest equilibrium: regula falsi (:func:`_illinois`) in the ramp's
    bracket, widened to [0, hi] where the from-rest map already reaches the angle
    at its low end. Each value of the from-rest map is a whole drive from rest:
    each is kept, the answer's is not driven again."""
    seen: dict[float, Equilibrium] = {}

    def from_rest(t: float) -> Equilibrium:
        if t not in seen:
            seen[t] = _bent(stack, t, req)
        return seen[t]

    tau = _illinois(lambda t: _excess(stack, req, from_rest(t)), bracket,
                    kinked=req.friction is not None, tol=_tol(req))
    return tau, from_rest(tau)


def _excess(stack: Stack, req: Requirements, eq: Equilibrium) -> float:
    """The bend of ``eq`` past the required one (NaN: no equilibrium)."""
    if not eq.success:
        return math.nan
    return float(bend_of(req, stack, eq.alphas, eq.tip)[0]) - req.bend


def _tol(req: Requirements) -> float:
    return ANGLE_TOL if req.tip_angle is not None else ANGLE_TOL * req.bend


def _illinois(f: Callable[[float], float], bracket: tuple[float, float], kinked: bool,
              tol: float) -> float:
    """The smallest t found with 0 <= f(t) <= tol in ``bracket`` (f increasing across
    it): regula falsi, Illinois. The bracket is widened to [0, hi] where f(lo)
    >= 0 already; ``kinked`` (eyelet friction): a bisection replaces the step
    whenever two steps have not halved the bracket (a kink of the map, where an
    eyelet sticks or slips, must not stall it; the frictionless map is smooth
    there and keeps its steps). It ends on the side that reaches the angle: the
    bracket's high end where f is not bracketed or not finite."""
    lo, hi = bracket
    f_lo, f_hi = f(lo), f(hi)
    if not f_lo < 0:
        lo, f_lo = 0.0, f(0.0)
    if not (f_lo < 0 <= f_hi):
        return hi
    side, reached = 0, f_hi
    widths = [hi - lo, hi - lo]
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
