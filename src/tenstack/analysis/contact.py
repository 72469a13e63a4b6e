"""The first contact of a segment's bodies: alpha_contact, certified.

The paper takes the travel of a segment to end at its singularity, alpha_sing
(section 3). A real segment may stop earlier: two of its bodies (the base
plate with its link a0b0, the link b0c0, the link c0d0 with the moving plate;
see :mod:`tenstack.kinematics.bodies`) touch. ``alpha_contact`` is the smallest
|alpha| at which they do, for a clearance c >= 0 (plate and link thickness:
bodies that are not joined keep a distance >= c); the usable range of the
segment is min(alpha_sing, alpha_contact).

Contact first happens where a vertex of one body reaches distance c from an
edge of another (its projection inside the edge), or two vertices reach
distance c. Written in the frame of the body the edge belongs to, every such
condition is a trigonometric polynomial of degree 2 in alpha -- the frames of
one segment differ by turns of 0, alpha or 2 alpha, and the segment read from
its moving plate is the same chain reversed -- so its roots are isolated
exactly on the rational value of the inputs, like the singular angles
(:func:`tenstack.roots.certified.circle_roots`). The conditions themselves are
built once as integer forms in the lengths
(:mod:`tenstack.analysis.contact_conditions`), which the batch kernel
(:mod:`tenstack.batch.alpha_contact`) evaluates in floating point. The
segment is symmetric about its spine, so the contact angles of -alpha are
those of alpha mirrored.

Bodies joined at a hinge always share that point; they may still not fold
onto each other: their other vertices may not cross the other body's edges
(the clearance, a distance between bodies, is kept by the bodies that are not
joined; near a hinge the bodies meet by construction).
Examples of the paper: the unit design (h = 1, 1, 1, l = 1, 1) touches at
alpha = 1.1468, where d1 lands on a1 -- the root of eq. (10) there is a pose
with a cable piece of zero length; with h1 = 0 the link b0c0 lies flat on the
base plate at alpha = pi/2, where section 5's optimum alpha_sing = pi/2 sits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tenstack.analysis.contact_conditions import (
    LENGTHS,
    PAIRS,
    ConditionTemplate,
    condition_templates,
    norm2_coefficients,
)
from tenstack.kinematics.bodies import segment_bodies, segment_points
from tenstack.kinematics.clearance import penetration, point_segment
from tenstack.model.segment import Segment
from tenstack.roots import certified

_ZERO = certified.exact_fmpq((0.0,))[0]


@dataclass(frozen=True)
class ContactAngle:
    """The first contact of one segment's bodies, in |alpha| (radians).

    ``alpha`` is alpha_contact (pi when nothing touches before the joint range
    ends; 0 when the bodies already touch at home), ``interval`` a certified
    enclosure of it, ``bodies`` the two bodies that touch, ``feature`` what
    touches what (e.g. "d1 on a1", "c0 on a1a2"), ``point`` the contact point
    in the segment's base frame at +alpha_contact.
    """

    alpha: float
    interval: tuple[float, float]
    bodies: tuple[str, str]
    feature: str
    point: tuple[float, float]


def _value(c: Sequence[Any], alpha: float) -> float:
    k0, a1, b1, a2, b2 = (certified.to_float(v) for v in c)
    return (k0 + a1 * math.cos(alpha) + b1 * math.sin(alpha) + a2 * math.cos(2 * alpha)
            + b2 * math.sin(2 * alpha))


@dataclass(frozen=True)
class _Condition:
    coeffs: tuple[Any, ...]               # = 0 at the event (flint.fmpq)
    check: tuple[Any, ...] | None         # projection, valid in [0, length]
    length: float
    bodies: tuple[str, str]
    feature: str
    vertex: str
    side: int = 1                         # vertex-edge: the root of n = side * c
    clearance: float = 0.0


def _apply(form: NDArray[np.int64], params: Sequence[Any]) -> tuple[Any, ...]:
    """The values of the rows of an integer form (..., P) at exact lengths ``params``
    (``flint.fmpq``)."""
    return tuple(sum((x * params[j] for j, x in row), _ZERO) for row in _terms(form))


_TERMS: dict[tuple[bytes, tuple[int, ...]], tuple[tuple[tuple[int, int], ...], ...]] = {}


def _terms(form: NDArray[np.int64]) -> tuple[tuple[tuple[int, int], ...], ...]:
    """The nonzero (index, coefficient) pairs of each row of ``form``, as Python ints
    (the templates are few and fixed: each is read into Python once)."""
    key = (form.tobytes(), form.shape)
    if key not in _TERMS:
        rows = form.reshape(-1, form.shape[-1])
        _TERMS[key] = tuple(tuple((j, int(x)) for j, x in enumerate(row.tolist()) if x)
                            for row in rows)
    return _TERMS[key]


def _at_hinge(t: ConditionTemplate, params: Sequence[Any]) -> bool:
    """Does a vertex of ``t`` sit at the hinge of its pair (its form vanishes here)?"""
    return any(not any(_apply(f.reshape(-1, len(params)), params)) for f in t.free)


def contact_conditions(segment: Segment, clearance: float = 0.0, below: float = 0.0,
                       above: float = 0.0) -> list[_Condition]:
    """Every vertex-edge and vertex-vertex contact condition of one segment, exact
    (FLINT rationals: the exact values of the float inputs)."""
    neighbours = below != 0 or above != 0
    values = (*segment.params, below, above) if neighbours else segment.params
    params = certified.exact_fmpq(values)
    c = certified.exact_fmpq((clearance,))[0]
    conds: list[_Condition] = []
    for t in condition_templates(neighbours):
        when = PAIRS[t.pair][3]
        joined = when is None or params[LENGTHS.index(when)] == 0
        if joined and _at_hinge(t, params):
            continue
        # joined bodies may not fold onto each other: their lines may not cross,
        # whatever the clearance (which is kept by the bodies that are not joined)
        cij = _ZERO if joined else c
        if t.kind == "vv":
            assert t.diff is not None
            k0, *rest = norm2_coefficients(*_apply(t.diff, params))
            conds.append(_Condition((k0 - cij * cij, *rest), None, 0.0, t.bodies, t.feature,
                                    t.vertex))
            continue
        assert t.normal is not None and t.along is not None and t.length is not None
        length = _apply(t.length, params)[0]
        if length == 0 or (t.side == -1 and cij == 0):
            continue  # an edge of length 0 is absent; with c = 0 one side is the other
        n0, *n = _apply(t.normal, params)
        conds.append(_Condition((n0 - t.side * cij, *n), _apply(t.along, params),
                                certified.to_float(length), t.bodies, t.feature, t.vertex,
                                t.side, certified.to_float(cij)))
    return conds


def _check_inputs(clearance: float, below: float, above: float) -> float:
    c = float(clearance)
    if not (math.isfinite(c) and c >= 0):
        raise ValueError(f"clearance must be finite and >= 0, got {clearance!r}")
    for name, v in (("below", below), ("above", above)):
        if not (math.isfinite(float(v)) and float(v) >= 0):
            raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
    return c


def alpha_contact(segment: Segment, clearance: float = 0.0, below: float = 0.0,
                  above: float = 0.0) -> ContactAngle:
    """The smallest |alpha| at which two bodies of ``segment`` touch (certified).

    ``clearance`` is c >= 0; ``below``/``above`` the links of the neighbouring
    segments fixed to the base and moving plates (their h3 and h1; 0 for a
    segment alone, as in the paper's sections 3-5).
    """
    c = _check_inputs(clearance, below, above)
    conds = contact_conditions(segment, c, below, above)
    home = next((cond for cond in conds if _closer_at_home(cond)), None)
    if home is not None:
        point = _point(segment, home.vertex, 0.0, below, above)
        return ContactAngle(0.0, (0.0, 0.0), home.bodies, home.feature, point)
    best: tuple[float, certified.CircleRoot, _Condition] | None = None
    for cond in conds:
        if best is not None and _clear_within(cond.coeffs, best[0]):
            continue  # no root as near home as the best one: none of its roots can win
        try:
            roots = certified.circle_roots(cond.coeffs)
        except certified.DegenerateError:
            continue  # identically at distance c along a line: entering it is a vertex event
        for r in roots:
            a = abs(r.midpoint)
            if best is not None and a >= best[0]:
                continue
            if cond.check is not None and not _on_edge(cond.check, r, cond.length):
                continue
            best = (a, r, cond)
    if best is None:
        return ContactAngle(math.pi, (math.pi, math.pi), ("", ""), "joint range |alpha| < pi",
                            (math.nan, math.nan))
    a, root, cond = best
    lo, hi = sorted((abs(root.lower), abs(root.upper)))
    if root.lower <= 0 <= root.upper:
        lo = 0.0
    point = _point(segment, cond.vertex, a, below, above)
    return ContactAngle(a, (lo, hi), cond.bodies, cond.feature, point)


def _clear_within(coeffs: Sequence[Any], alpha: float) -> bool:
    """Whether the condition has no root with |a| <= alpha (1 + 1e-12): its rigorous
    enclosure over that interval excludes 0. Its roots then all lie beyond the
    best one found (their certified midpoints too), which the search skips
    anyway: isolating them is spared, the answer is the same."""
    reach = alpha * (1.0 + 1e-12)
    lo, hi = certified.trig_enclosure(coeffs, -reach, reach)
    return lo > 0 or hi < 0


def _on_edge(check: Sequence[Any], root: certified.CircleRoot, length: float) -> bool:
    """Whether the vertex's foot can lie on the edge, 0 <= t <= length, at ``root``.

    t is enclosed rigorously over the root's certified interval, so the test
    is scale-free. Where the enclosure straddles an end of the edge the foot is
    counted on it: a contact is never missed, and one counted there is within
    rounding of the edge's end (where that end's vertex-vertex condition has
    its root too).
    """
    lo, hi = certified.trig_enclosure(check, root.lower, root.upper)
    return hi >= 0 and lo <= length


def _closer_at_home(cond: _Condition) -> bool:
    """Whether the bodies are already closer than the clearance at alpha = 0.

    A vertex-vertex condition is d^2 - c^2, a vertex-edge one n - c or n + c
    (n the signed normal distance): at home each side must still be outside.
    """
    value = _value(cond.coeffs, 0.0)
    if cond.check is None:
        return value < 0
    if cond.clearance == 0:
        return False  # lines have no inside: only a crossing is a contact
    normal = value + cond.side * cond.clearance
    return 0 < _value(cond.check, 0.0) < cond.length and abs(normal) < cond.clearance


def _positions(segment: Segment, alpha: float, below: float, above: float
               ) -> dict[str, NDArray[np.float64]]:
    """Every body vertex of the segment at ``alpha``, base frame (the phasor sums)."""
    out = {}
    for name, terms in segment_points(*segment.params, below=below, above=above).items():
        z = sum((t.length * (1j ** t.quarter) * complex(math.cos(t.k * alpha),
                                                        math.sin(t.k * alpha))
                 for t in terms), 0j)
        out[name] = np.array([z.real, z.imag])
    return out


def _point(segment: Segment, vertex: str, alpha: float, below: float,
           above: float) -> tuple[float, float]:
    x, y = _positions(segment, alpha, below, above)[vertex]
    return (float(x), float(y))


@dataclass(frozen=True)
class PoseGap:
    """How far the bodies of one segment are from touching at one pose.

    ``gap`` is the smallest, over the pairs of bodies, of the distance between
    them minus the clearance c where it applies (bodies not joined; joined
    bodies are measured away from their hinge and keep 0); where bodies that
    are not joined pass through each other it is minus their penetration
    minus c. ``bodies``/``feature`` name where it is smallest. The pose is
    feasible where |alpha| <= alpha_contact (:func:`alpha_contact`, certified);
    there the gap is >= 0 (up to rounding).
    """

    gap: float
    bodies: tuple[str, str]
    feature: str


def pose_gap(segment: Segment, alpha: float, clearance: float = 0.0, below: float = 0.0,
             above: float = 0.0) -> PoseGap:
    """:class:`PoseGap` of ``segment`` at the joint angle ``alpha`` (radians)."""
    c = _check_inputs(clearance, below, above)
    if not math.isfinite(alpha):
        raise ValueError(f"alpha must be finite, got {alpha!r}")
    pos = _positions(segment, alpha, below, above)
    bodies, joints = segment_bodies(*segment.params[:3], below=below, above=above)
    best = PoseGap(math.inf, ("", ""), "")
    for i, j, _hinge, _when in PAIRS:
        joint = next((jt.vertex for jt in joints if {jt.first, jt.second} == {i, j}), None)
        X, Y = bodies[i], bodies[j]
        at = pos[joint] if joint is not None else None
        for vb, eb in ((X, Y), (Y, X)):
            for v in vb.vertices:
                if at is not None and np.array_equal(pos[v], at):
                    continue  # a vertex at the hinge
                for a, b in eb.edges:
                    d, s = point_segment(pos[v], pos[a], pos[b])
                    foot = pos[a] + float(s) * (pos[b] - pos[a])
                    if at is not None and np.allclose(foot, at, rtol=0, atol=1e-12):
                        continue  # the distance to the hinge itself never changes
                    g = float(d) - (0.0 if at is not None else c)
                    if g < best.gap:
                        best = PoseGap(g, (vb.name, eb.name), f"{v} to {a}{b}")
        if joint is None:
            for a, b in X.edges:
                for p, q in Y.edges:
                    depth = float(penetration(pos[a], pos[b], pos[p], pos[q]))
                    if depth > 0 and -depth - c < best.gap:
                        best = PoseGap(-depth - c, (X.name, Y.name), f"{a}{b} crosses {p}{q}")
    return best


def usable_range(alpha_sing: float, contact: ContactAngle) -> float:
    """min(alpha_sing, alpha_contact): how far the segment really bends."""
    return min(alpha_sing, contact.alpha)


__all__ = ["ContactAngle", "PoseGap", "alpha_contact", "contact_conditions", "pose_gap",
           "usable_range"]
