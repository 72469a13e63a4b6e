"""Contact between the bodies: unilateral constraints g(alpha) >= 0, like slack cables.

A real stack cannot take a pose in which two of its bodies pass through each
other (:mod:`tenstack.kinematics.bodies`). Contact enters the statics exactly
as a slack cable does in length control: an equilibrium satisfies the KKT
conditions

    grad Pi - sum_k mu_k grad g_k = 0,  g_k >= 0,  mu_k >= 0,  mu_k g_k = 0,

with mu_k the contact forces, and its stability is judged on the tangent space
of the active constraints (cables and contacts together,
:mod:`tenstack.statics.stability`). Two kinds of constraint:

* :class:`Stop` -- inside one segment the bodies only touch as its own alpha
  moves them, so the certified alpha_contact of
  :func:`tenstack.analysis.contact.alpha_contact` (with the neighbouring
  segments' links) is an exact bound: g = alpha_contact - side * alpha_i, a
  linear inequality (multiplier: a torque);
* :class:`Touch` -- bodies of different segments (a curled stack) touch through
  a vertex-edge feature (signed normal distance, the side fixed when the contact
  is detected, minus c) or a vertex-vertex one (distance minus c), smooth
  constraints from :meth:`~tenstack.kinematics.bodies.StackBodies.derivatives`
  (multiplier: a force), found by :func:`tenstack.kinematics.clearance.touching`
  along the continuation.

The joint range |alpha| < pi stays (:data:`~tenstack.statics.model.ALPHA_LIMIT`).
A pose is *feasible* when every stop holds and every gap between bodies of
different segments is at least c (:func:`feasibility`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tenstack.kinematics.chain import base_frames
from tenstack.kinematics.clearance import (
    Feature,
    feature_distance,
    feature_point,
    feature_valid,
    smallest_gap,
    touching,
)
from tenstack.model.stack import segment_names
from tenstack.statics.model import FloatArray, StackModel, local_vertex

#: Constraint values below -FEASIBLE_RTOL x size are violations (a pose is infeasible);
#: an angle past its stop by more than FEASIBLE_RTOL rad (angles need no scale).
FEASIBLE_RTOL = 1e-9
#: A constraint becomes active in a solve once violated by more than this x size
#: (a stop: by this in rad).
ACTIVATE_RTOL = 1e-11


@dataclass(frozen=True)
class Stop:
    """Segment ``segment`` at its contact angle: side * alpha_i <= alpha_contact_i."""

    segment: int
    side: int

    @property
    def key(self) -> tuple[object, ...]:
        return ("stop", self.segment, self.side)


@dataclass(frozen=True)
class Touch:
    """Bodies of different segments touching through ``feature``."""

    feature: Feature

    @property
    def key(self) -> tuple[object, ...]:
        # the geometry, not the pair: a vertex where two bodies join (a spine's top
        # on its plate) is in two pairs, and the same constraint twice would make
        # the KKT matrix singular
        f = self.feature
        return ("touch", f.vertex, f.p, f.q)


Constraint = Stop | Touch


@dataclass(frozen=True)
class ConstraintEval:
    """Values g (k,), gradients (k, n) and Hessians (k, n, n) of active constraints."""

    g: FloatArray
    grad: FloatArray
    hess: FloatArray


def evaluate_constraints(m: StackModel, cons: Sequence[Constraint],
                         a: FloatArray) -> ConstraintEval:
    """g, grad g, Hess g of every constraint in ``cons`` at pose ``a``."""
    k, n = len(cons), m.n
    g, grad, hess = np.zeros(k), np.zeros((k, n)), np.zeros((k, n, n))
    P = J = H = None
    for r, c in enumerate(cons):
        if isinstance(c, Stop):
            g[r] = m.stops[c.segment] - c.side * a[c.segment]
            grad[r, c.segment] = -c.side
        else:
            if P is None:
                P, J, H = m.bodies.derivatives(a)
            assert J is not None and H is not None
            d, dd, d2d = feature_distance(c.feature, P, J, H)
            g[r], grad[r], hess[r] = d - m.clearance, dd, d2d
    return ConstraintEval(g, grad, hess)


def mirrored(m: StackModel, c: Constraint) -> Constraint:
    """The constraint of the mirror image (alpha -> -alpha: left and right swap)."""
    if isinstance(c, Stop):
        return Stop(c.segment, -c.side)
    names = m.bodies.vertices
    swap = str.maketrans("12", "21")

    def mv(v: int) -> int:
        seg, _, name = names[v].partition(".")
        return names.index(f"{seg}.{name.translate(swap)}")

    f = c.feature
    if f.edge:
        # the mirror turns the edge's direction and the side of its normal
        return Touch(Feature(f.pair, mv(f.vertex), mv(f.p), mv(f.q), -f.side))
    return Touch(Feature(f.pair, mv(f.vertex), mv(f.p)))


def stops_crossed(m: StackModel, a: FloatArray, active: Sequence[Constraint],
                  tol: float) -> list[Stop]:
    """The stops ``a`` violates by more than ``tol`` that are not in ``active``."""
    on = {c.key for c in active}
    out = []
    for i in np.flatnonzero(np.abs(a) > m.stops + tol):
        s = Stop(int(i), 1 if a[i] > 0 else -1)
        if s.key not in on:
            out.append(s)
    return out


# ------------------------------------------------------------------ reports

@dataclass(frozen=True)
class Contact:
    """A contact of an equilibrium: the two ``bodies``, the ``point`` (base frame of
    A) and the contact ``force`` >= 0 (a force; a stop's torque divided by the rate
    d(distance)/d alpha of its feature). ``feature`` says what touches what."""

    bodies: tuple[str, str]
    point: tuple[float, float]
    force: float
    feature: str

    def to_dict(self) -> dict[str, object]:
        return {"bodies": list(self.bodies), "point": list(self.point),
                "force": self.force if math.isfinite(self.force) else None,
                "feature": self.feature}


def _stop_bodies(m: StackModel, s: Stop) -> tuple[str, str]:
    names = segment_names(m.n)
    X = names[s.segment]
    world = {"base": "base" if s.segment == 0 else f"{names[s.segment - 1]} plate",
             "spine": f"{X} spine", "plate": f"{X} plate"}
    a, b = m.stop_info[s.segment].bodies
    return (world[a], world[b])


_VERTICES = ("a0", "a1", "a2", "b0", "c0", "d0", "d1", "d2", "e", "f")


def _split(names: str) -> list[str]:
    """'d1a2' -> ['d1', 'a2']: the vertex names of an edge in a feature."""
    out, i = [], 0
    while i < len(names):
        two = names[i:i + 2]
        if two in _VERTICES:
            out.append(two)
            i += 2
        else:
            out.append(names[i])
            i += 1
    return out


@functools.lru_cache(maxsize=256)
def _stop_rate(m: StackModel, i: int) -> float:
    """|d(distance)/d alpha| of segment i's stop feature at +alpha_contact (one-sided)."""
    info = m.stop_info[i]
    if not info.feature or " on " not in info.feature:
        return float("nan")
    segs = m.stack.segments
    below = segs[i - 1].h3 if i > 0 else 0.0
    above = segs[i + 1].h1 if i + 1 < m.n else 0.0
    v, rest = info.feature.split(" on ")
    names = [v, *_split(rest)]
    zs = [local_vertex(segs[i], nm, info.alpha, below, above) for nm in names]
    P = np.array([[z.real, z.imag] for z, _, _ in zs])
    J = np.array([[[d.real], [d.imag]] for _, d, _ in zs])
    H = np.array([[[[d2.real]], [[d2.imag]]] for _, _, d2 in zs])
    if len(names) == 3:
        f = Feature(0, 0, 1, 2, 1)
    else:
        f = Feature(0, 0, 1)
        if float(np.hypot(*(P[0] - P[1]))) <= 1e-12 * m.size:  # touching at zero distance
            return float(np.hypot(*(J[0, :, 0] - J[1, :, 0])))
    return abs(float(feature_distance(f, P, J, H)[1][0]))


def contact_reports(m: StackModel, cons: Sequence[Constraint], mu: FloatArray,
                    a: FloatArray) -> tuple[Contact, ...]:
    """What the active constraints of an equilibrium at ``a`` are, physically."""
    if not cons:
        return ()
    out = []
    P = m.bodies.positions(a) if any(isinstance(c, Touch) for c in cons) else None
    origins, theta = base_frames(m.stack, a)
    for c, f in zip(cons, mu, strict=True):
        if isinstance(c, Stop):
            info = m.stop_info[c.segment]
            x, y = info.point
            x = c.side * x
            th = float(theta[c.segment])
            o = origins[c.segment]
            pt = (float(o[0] + math.cos(th) * x - math.sin(th) * y),
                  float(o[1] + math.sin(th) * x + math.cos(th) * y))
            feat = info.feature if c.side > 0 else _mirror(info.feature)
            out.append(Contact(_stop_bodies(m, c), pt, float(f) / _stop_rate(m, c.segment),
                               f"{feat} (segment {segment_names(m.n)[c.segment]})"))
        else:
            assert P is not None
            ft = c.feature
            i, j = m.checks.pairs[ft.pair]
            names = m.bodies.vertices
            what = (f"{names[ft.vertex]} on {names[ft.p]}-{names[ft.q]}" if ft.edge
                    else f"{names[ft.vertex]} on {names[ft.p]}")
            p = feature_point(ft, P)
            out.append(Contact((m.bodies.bodies[i].name, m.bodies.bodies[j].name),
                               (float(p[0]), float(p[1])), float(f), what))
    return tuple(out)


def _mirror(feature: str) -> str:
    """The feature of -alpha: the segment mirrored about its spine swaps 1 and 2."""
    return feature.translate(str.maketrans("12", "21"))


@dataclass(frozen=True)
class Feasibility:
    """Whether a pose can be taken: every stop holds and no bodies pass through each
    other; ``min_clearance`` is the smallest distance between bodies that may not
    touch, minus c (negative where they pass through each other)."""

    feasible: bool
    min_clearance: float


def feasibility(m: StackModel, a: FloatArray) -> Feasibility:
    """The stops and the gaps of every pair of bodies that is not joined, at ``a``."""
    if not np.all(np.isfinite(a)):
        return Feasibility(False, float("nan"))
    tol = FEASIBLE_RTOL * m.size
    low = smallest_gap(m.separation, a) - m.clearance
    # an angle's tolerance is in radians, a gap's scales with the design
    ok = bool(np.all(np.abs(a) <= m.stops + FEASIBLE_RTOL)) and \
        smallest_gap(m.checks, a) >= m.clearance - tol
    return Feasibility(ok, low)


def touches_to_add(m: StackModel, a_ref: FloatArray, a: FloatArray,
                   contacts: tuple[Constraint, ...]) -> tuple[Constraint, ...] | None:
    """``contacts`` of a pose ``a`` with the touches to add where bodies of different
    segments come closer than c (the touching feature found from ``a_ref``, the
    step's start), a touch's feature updated where it moved on, or None (none to
    change). (The friction return mapping's active set of contacts.)"""
    tol = ACTIVATE_RTOL * m.size
    cons = contacts
    P = None
    if any(isinstance(c, Touch) for c in cons):
        P = m.bodies.positions(a)
        cons = tuple(Touch(feature_valid(c.feature, P)) if isinstance(c, Touch) else c
                     for c in contacts)
        if any(x.key != y.key for x, y in zip(cons, contacts, strict=True)):
            return cons
    if smallest_gap(m.checks, a) >= m.clearance - tol:
        return None
    if P is None:
        P = m.bodies.positions(a)
    on = {c.key for c in cons}
    P_ref = m.bodies.positions(a_ref)
    new = [t for t in (Touch(f) for f in touching(m.checks, P_ref, P, m.clearance, tol))
           if t.key not in on]
    return (*cons, *new) if new else None
