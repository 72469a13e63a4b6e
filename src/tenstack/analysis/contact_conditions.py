"""The contact conditions of one segment, as integer linear forms in its lengths.

Every vertex of a segment's bodies (:mod:`tenstack.kinematics.bodies`) is a
phasor sum p = sum_m L_m i^q_m exp(i k_m alpha) whose lengths L_m are the
segment's own (h1, h2, h3, l1, l2, and the neighbours' links ``below`` and
``above``). Read with symbolic lengths, each Fourier coefficient of a vertex
is an integer combination of them: a *form*. Every contact condition of
:mod:`tenstack.analysis.contact` is then built from forms once, here, and
evaluated on the numbers of a design by two routes:

* exactly, on the rational value of the inputs (the certified
  :func:`tenstack.analysis.contact.alpha_contact`);
* in floating point, for whole batches (:mod:`tenstack.batch.alpha_contact`),
  from the arrays of :func:`template_arrays`.

A vertex-edge condition is written in the frame of the edge's body (turned by
0, alpha or 2 alpha: frequency shift -k), where the edge is axis-aligned; its
signed normal distance n(alpha) and its position along the edge s(alpha) are
linear in the lengths. A vertex-vertex condition is |p_v - p_w|^2 - c^2, a
quadratic in the lengths: the difference's coefficients are forms and
:func:`norm2_coefficients` squares them. Every condition is a trigonometric
polynomial of degree 2 in alpha, (k0, a1, b1, a2, b2) as in
:mod:`tenstack.roots.certified`.

Which conditions apply depends on the design only through zeros: an edge of
length 0 is absent, and bodies joined at a hinge (always base-spine at b0 and
spine-plate at c0; base-plate at b0 when h2 = 0) keep no clearance and ignore
their vertices that sit at the hinge.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tenstack.kinematics.bodies import segment_bodies, segment_points

IntArray = NDArray[np.int64]

#: The lengths of a segment the forms combine, in order (the neighbours' links last).
LENGTHS = ("h1", "h2", "h3", "l1", "l2", "below", "above")
#: Frequencies of a form's rows: -2 .. 2 (row k + 2).
_FREQS = 5
#: (re, im) of i**q.
_QUARTER = ((1, 0), (0, 1), (-1, 0), (0, -1))
#: Each body's frame: its turn (frequency) and the vertex at its origin.
FRAMES = {"base": (0, "a0"), "spine": (1, "b0"), "plate": (2, "d0")}
#: Body pairs in the order the conditions are listed: (first, second, hinge vertex,
#: length whose zero joins them, or None: always joined).
PAIRS: tuple[tuple[int, int, str, str | None], ...] = (
    (0, 1, "b0", None), (0, 2, "b0", "h2"), (1, 2, "c0", None))


@dataclass(frozen=True)
class _Length:
    """A symbolic length: the index of the parameter it stands for."""

    index: int


def laurent_parts(z: Any) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    """(Re, Im) of sum_k z_k exp(i k alpha), k = -2..2, as (k0, a1, b1, a2, b2) each.

    ``z`` holds the five (x_k, y_k) = (Re z_k, Im z_k) for k = -2 .. 2; plain
    arithmetic, so it serves integer forms (numpy), Fractions and floats.
    """
    (xm2, ym2), (xm1, ym1), (x0, y0), (x1, y1), (x2, y2) = z
    re = (x0, x1 + xm1, -y1 + ym1, x2 + xm2, -y2 + ym2)
    im = (y0, y1 + ym1, x1 - xm1, y2 + ym2, x2 - xm2)
    return re, im


def norm2_coefficients(x0: Any, y0: Any, x1: Any, y1: Any, x2: Any, y2: Any
                       ) -> tuple[Any, Any, Any, Any, Any]:
    """(k0, a1, b1, a2, b2) of |z0 + z1 e^{i a} + z2 e^{2 i a}|^2, z_k = x_k + i y_k.

    |.|^2 = sum_m w_m e^{i m a} with w_m = sum_{j - k = m} z_j conj(z_k) and
    w_{-m} = conj(w_m), so a_m = 2 Re w_m, b_m = -2 Im w_m. For d1 - a1 it is
    rho1^2 of eq. (7) (the tests check it against
    :func:`tenstack.model.segment.rho_squared_coefficients`). Plain arithmetic
    (numba compiles it for the batch route).
    """
    k0 = x0 * x0 + y0 * y0 + x1 * x1 + y1 * y1 + x2 * x2 + y2 * y2
    w1r = x1 * x0 + y1 * y0 + x2 * x1 + y2 * y1
    w1i = y1 * x0 - x1 * y0 + y2 * x1 - x2 * y1
    w2r = x2 * x0 + y2 * y0
    w2i = y2 * x0 - x2 * y0
    return k0, 2 * w1r, -2 * w1i, 2 * w2r, -2 * w2i


@dataclass(frozen=True, eq=False)
class ConditionTemplate:
    """One contact condition of a segment, as forms over :data:`LENGTHS`.

    ``kind`` "vv": vertex ``vertex`` reaches vertex ``other``; ``diff`` (6, P)
    holds the forms of (x0, y0, x1, y1, x2, y2) of their difference. "ve": the
    vertex reaches the edge ``other`` (named by its two vertices) at signed
    normal distance ``side`` x c; ``normal``, ``along`` (5, P) are the forms of
    n(alpha) and s(alpha), ``length`` (P,) the edge's length. ``free`` are the
    forms (10 P each, flattened) of the condition's vertices minus the hinge of
    ``pair``: where the pair is joined a vertex whose form vanishes sits at the
    hinge and the condition is left out.
    """

    kind: str
    pair: int
    bodies: tuple[str, str]
    feature: str
    vertex: str
    other: str
    free: tuple[IntArray, ...]
    diff: IntArray | None = None
    normal: IntArray | None = None
    along: IntArray | None = None
    length: IntArray | None = None
    side: int = 1


def _forms(nparams: int) -> dict[str, IntArray]:
    """Every vertex as a form (5 frequencies, re/im, nparams) in the segment's base frame."""
    sym = [_Length(i) for i in range(nparams)]
    below, above = (sym[5], sym[6]) if nparams == 7 else (0, 0)
    out = {}
    h1, h2, h3, l1, l2 = sym[:5]
    for name, terms in segment_points(h1, h2, h3, l1, l2, below=below, above=above).items():
        f = np.zeros((_FREQS, 2, nparams), np.int64)
        for t in terms:
            if isinstance(t.length, _Length):  # a literal 0 (no neighbour) adds nothing
                re, im = _QUARTER[t.quarter]
                f[t.k + 2, 0, t.length.index] += re
                f[t.k + 2, 1, t.length.index] += im
        out[name] = f
    return out


def _shift(f: IntArray, k: int) -> IntArray:
    """The form times exp(-i k alpha): the vertex read in a frame turned by k alpha."""
    if k == 0:
        return f
    if np.any(f[:k]):
        raise AssertionError("frequency below -2 in a contact condition of one segment")
    out = np.zeros_like(f)
    out[: _FREQS - k] = f[k:]
    return out


def _parts(f: IntArray) -> tuple[IntArray, IntArray]:
    re, im = laurent_parts([(f[j, 0], f[j, 1]) for j in range(_FREQS)])
    return np.array(re), np.array(im)


def _vertices(body_vertices: tuple[str, ...], forms: dict[str, IntArray]) -> list[str]:
    """The body's vertices without repeats (with no neighbour, f is a0 and e is d0)."""
    out: list[str] = []
    for v in body_vertices:
        if not any(np.array_equal(forms[v], forms[w]) for w in out):
            out.append(v)
    return out


@lru_cache(maxsize=2)
def condition_templates(neighbours: bool) -> tuple[ConditionTemplate, ...]:
    """Every vertex-vertex and vertex-edge condition of one segment, in a fixed order.

    ``neighbours``: with the links ``below`` and ``above`` of the adjacent
    segments (7 lengths), else the segment alone (5 lengths). Order: the pairs
    of :data:`PAIRS`; in each, vertex-vertex, then the first body's vertices on
    the second's edges, then the reverse; edges, vertices and sides (+c, -c) in
    the order of :mod:`tenstack.kinematics.bodies`. The first condition to
    reach a given |alpha| names the contact.
    """
    nparams = 7 if neighbours else 5
    forms = _forms(nparams)
    one = 1 if neighbours else 0
    bodies, _joints = segment_bodies(1, 1, 1, below=one, above=one)
    rows: list[ConditionTemplate] = []
    for p, (i, j, hinge, _when) in enumerate(PAIRS):
        X, Y = bodies[i], bodies[j]
        vx, vy = _vertices(X.vertices, forms), _vertices(Y.vertices, forms)

        def free(*vs: str, hinge: str = hinge) -> tuple[IntArray, ...]:
            return tuple((forms[v] - forms[hinge]).reshape(-1) for v in vs)

        for v in vx:
            for w in vy:
                d = forms[v] - forms[w]
                if np.any(d[:2]):
                    raise AssertionError("a vertex of one segment with a negative frequency")
                diff = np.array([d[2, 0], d[2, 1], d[3, 0], d[3, 1], d[4, 0], d[4, 1]])
                rows.append(ConditionTemplate("vv", p, (X.name, Y.name), f"{v} on {w}", v, w,
                                              free(v, w), diff=diff))
        for vbody, vs, ebody in ((X, vx, Y), (Y, vy, X)):
            k, origin = FRAMES[ebody.name]
            for a, b in ebody.edges:
                fa, fb = (_shift(forms[q] - forms[origin], k) for q in (a, b))
                if np.any(fa[[0, 1, 3, 4]]) or np.any(fb[[0, 1, 3, 4]]):
                    raise AssertionError(f"edge {a}{b} moves in its own frame")
                edge = fb[2] - fa[2]                       # (re, im) forms
                axis = [n for n in (0, 1) if np.any(edge[n])]
                if len(axis) != 1 or (np.any(edge[axis[0]] > 0) and np.any(edge[axis[0]] < 0)):
                    raise AssertionError(f"edge {a}{b} is not axis-aligned in its frame")
                sign = 1 if np.any(edge[axis[0]] > 0) else -1
                ux, uy = (sign, 0) if axis[0] == 0 else (0, sign)
                length = sign * edge[axis[0]]
                for v in vs:
                    rel = _shift(forms[v] - forms[origin], k).copy()
                    rel[2] -= fa[2]
                    re, im = _parts(rel)
                    normal, along = ux * im - uy * re, ux * re + uy * im
                    for side in (1, -1):
                        rows.append(ConditionTemplate(
                            "ve", p, (vbody.name, ebody.name), f"{v} on {a}{b}", v, f"{a}{b}",
                            free(v), normal=normal, along=along, length=length, side=side))
    return tuple(rows)


@dataclass(frozen=True, eq=False)
class TemplateArrays:
    """The templates of the segment alone as arrays, for a compiled kernel.

    Every entry of these forms is one length times an integer (checked here),
    so a row is stored as (``index``, ``coef``): its value is coef x P[index]
    (coef 0: the row is 0). Per condition r: ``kind`` (0 vv, 1 ve), ``pair``,
    ``side``; rows 0-4 normal, 5-9 along, 10 length (ve), or rows 0-5 the
    difference (vv); ``hinge`` (R, 2) the bit masks of the lengths the forms of
    its (``nfree``, up to two) vertices minus the hinge involve -- a vertex sits
    at the hinge when all of them are 0; ``cable`` marks a1 on d1 and a2 on d2
    (a cable piece of zero length); per pair ``joined_by`` the index of the
    length whose zero joins it (-1: always joined).
    """

    kind: IntArray
    cable: IntArray
    pair: IntArray
    side: IntArray
    index: IntArray
    coef: NDArray[np.float64]
    hinge: IntArray
    nfree: IntArray
    joined_by: IntArray


def _single(form: IntArray) -> tuple[int, int]:
    """(index, coefficient) of a form with at most one nonzero entry."""
    nz = np.flatnonzero(form)
    if nz.size > 1:
        raise AssertionError("a contact form combines two lengths")
    return (int(nz[0]), int(form[nz[0]])) if nz.size else (0, 0)


@lru_cache(maxsize=1)
def template_arrays() -> TemplateArrays:
    """:func:`condition_templates` of the segment alone (5 lengths) as arrays."""
    rows = condition_templates(False)
    R = len(rows)
    kind = np.zeros(R, np.int64)
    cable = np.array([int({t.vertex, t.other} in ({"a1", "d1"}, {"a2", "d2"})) for t in rows],
                     np.int64)
    pair = np.array([t.pair for t in rows], np.int64)
    side = np.array([t.side for t in rows], np.int64)
    index = np.zeros((R, 11), np.int64)
    coef = np.zeros((R, 11))
    hinge = np.zeros((R, 2), np.int64)
    nfree = np.array([len(t.free) for t in rows], np.int64)
    for r, t in enumerate(rows):
        if t.kind == "vv":
            assert t.diff is not None
            forms = list(t.diff)
        else:
            assert t.normal is not None and t.along is not None and t.length is not None
            kind[r] = 1
            forms = [*t.normal, *t.along, t.length]
        for k, f in enumerate(forms):
            index[r, k], coef[r, k] = _single(f)
        for n, f in enumerate(t.free):
            used = np.flatnonzero(f.reshape(-1, 5).any(axis=0))
            hinge[r, n] = int(sum(1 << int(j) for j in used))
    joined_by = np.array([-1 if when is None else LENGTHS.index(when)
                          for *_, when in PAIRS], np.int64)
    return TemplateArrays(kind, cable, pair, side, index, coef, hinge, nfree, joined_by)


__all__ = [
    "FRAMES",
    "LENGTHS",
    "PAIRS",
    "ConditionTemplate",
    "TemplateArrays",
    "condition_templates",
    "laurent_parts",
    "norm2_coefficients",
    "template_arrays",
]
