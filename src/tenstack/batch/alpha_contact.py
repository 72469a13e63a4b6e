"""The usable range min(alpha_sing, alpha_contact) for whole batches (numba, parallel).

The fast route of :func:`tenstack.analysis.contact.alpha_contact` for a
segment alone (no neighbouring links, as in the paper's sections 3-5), on the
window that matters for design, |alpha| < alpha_sing: :func:`usable_range`.
Per design it walks the contact conditions of
:func:`tenstack.analysis.contact_conditions.template_arrays` -- the same
integer forms the certified route evaluates exactly, in the same order:

1. the home test (bodies already closer than the clearance at alpha = 0),
   exactly where the sums are exact, as the certified route tests it;
2. the window |alpha| < best - W (best: the smallest contact so far, at first
   alpha_sing): Taylor enclosures of the condition, and of the position along
   the edge, on 1, 4, 16 pieces prove most conditions empty
   (:func:`tenstack.batch.contact_roots.cleared`); the rest have their roots
   isolated and bracketed (:func:`~tenstack.batch.contact_roots.window_roots`;
   two vertices meeting, :func:`~tenstack.batch.contact_roots.coincide`);
3. for a vertex-edge root, the projection on the edge, tested as the
   certified route tests it (on the edge, ends included; a projection within
   its error bound of an end goes to the certified route).

Two facts keep the kernel away from roots it could not isolate: a cable piece
of zero length (d1 on a1, d2 on a2, without clearance) is a minimum of rho_i^2,
hence a singular angle, never inside the window; and a condition of one
frequency (b0 to c0 is h2) is a constant, compared with c exactly.

Every decision is taken against a rounding-error bound; a design where one
cannot be taken (a double root inside the window, a projection at an end of
the edge, a coincidence of the design's lengths with c that only exact
arithmetic can tell) is handed to the certified route. The margin W = 4e-10
rad lets exact ties (a vertex on an edge's end is also on that end's vertex;
the spine flat on the base plate exactly at alpha_sing = pi/2) pass without a
decision: the result is within 1e-9 rad of the certified route (the tests
check it on random and adversarial designs).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.analysis.contact import alpha_contact as certified_alpha_contact
from tenstack.analysis.contact_conditions import norm2_coefficients, template_arrays
from tenstack.analysis.singularity import alpha_sing_certified
from tenstack.batch import contact_roots as cr
from tenstack.batch.parallel import flat_inputs, launch
from tenstack.batch.validity import valid_design
from tenstack.model.segment import Segment, check_design
from tenstack.roots import fast

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_EPS = fast._EPS
#: Margin (rad) below the best contact so far: roots closer to it than this are
#: not examined (a tie, or an answer that changes by less than W).
W = 4e-10
#: Largest cap: alpha_sing <= pi/2 always (section 3), plus the batch alpha_sing's
#: error bound (1e-9 rad: near a double root at pi/2 it is not a rounding hair).
CAP_MAX = math.pi / 2 + 1e-9
#: Designs per block (each block reuses its scratch arrays).
_BLOCK = 256
#: Batches up to this size run on the calling thread (no parallel launch).
_SERIAL = 1024

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")
_norm2 = _jit(norm2_coefficients)


@_jit
def _value(index: IntArray, coef: FloatArray, r: int, row: int, P: FloatArray) -> float:
    """Row ``row`` of condition r at the lengths P: one length times an integer (exact)."""
    return float(coef[r, row] * P[index[r, row]])


@_jit
def _contact_upto(P: FloatArray, c: float, cap: float, kind: IntArray, cable: IntArray,
                  pair: IntArray, side: IntArray, index: IntArray, coef: FloatArray,
                  hinge: IntArray, nfree: IntArray, joined_by: IntArray,
                  scratch: FloatArray, B: FloatArray,
                  roots: FloatArray, errs: FloatArray, stack: FloatArray) -> float:
    """min(cap, alpha_contact) of one design, cap <= its alpha_sing, or -1.0 when only
    the certified route can say (``scratch`` .. ``stack``: work space)."""
    if cap <= 0.0:
        return 0.0
    cr.basis(cap, B)
    d, g, q = scratch[0], scratch[1], scratch[2]
    nonzero = 0
    for k in range(5):
        if P[k] != 0.0:
            nonzero |= 1 << k
    best = cap
    T = math.tan(0.5 * (best - W)) if best > W else 0.0
    for r in range(kind.size):
        jb = joined_by[pair[r]]
        joined = jb < 0 or P[jb] == 0.0
        if joined and ((nfree[r] > 0 and hinge[r, 0] & nonzero == 0)
                       or (nfree[r] > 1 and hinge[r, 1] & nonzero == 0)):
            continue  # a vertex at the hinge
        cij = 0.0 if joined else c
        if kind[r] == 0:
            for k in range(6):
                d[k] = _value(index, coef, r, k, P)
            if cij == 0.0:
                # a cable piece of zero length: rho_i = 0 is a minimum of rho_i^2,
                # hence a singular angle of loop i, never below alpha_sing >= cap
                if cable[r] == 1 or T <= 0.0:
                    continue
                g[0], g[1], g[2], g[3], g[4] = d[0], d[2], -d[3], d[4], -d[5]  # Re D
                q[0], q[1], q[2], q[3], q[4] = d[1], d[3], d[2], d[5], d[4]    # Im D
                if cr.cleared(g, q, 2, 0.0, 0.0, B, cap):
                    continue
                if cr.coincide(d, T, roots, errs, stack) < 0.0:
                    return -1.0
                continue
            silent = 0
            for k in range(3):
                if d[2 * k] == 0.0 and d[2 * k + 1] == 0.0:
                    silent += 1
            if silent >= 2:
                # one frequency: a constant distance |z| (b0 to c0 is h2), compared with c
                # exactly (one of x, y is 0 on every such row: single lengths)
                x, y = d[0] + d[2] + d[4], d[1] + d[3] + d[5]
                if x != 0.0 and y != 0.0:
                    return -1.0
                dist = abs(x) + abs(y)
                if dist < cij:
                    return 0.0  # closer than c at home (and everywhere)
                continue  # never at distance c, or always (no isolated root): no event
            k0, a1, b1, a2, b2 = _norm2(d[0], d[1], d[2], d[3], d[4], d[5])
            M1 = (abs(d[2] * d[0]) + abs(d[3] * d[1]) + abs(d[4] * d[2]) + abs(d[5] * d[3])
                  + abs(d[3] * d[0]) + abs(d[2] * d[1]) + abs(d[5] * d[2]) + abs(d[4] * d[3]))
            M2 = abs(d[4] * d[0]) + abs(d[5] * d[1]) + abs(d[5] * d[0]) + abs(d[4] * d[1])
            k0 -= cij * cij
            e = 6.0 * _EPS * (max(k0 + cij * cij, 2.0 * M1, 2.0 * M2) + cij * cij)
            home = k0 + a1 + a2
            eh = 3.0 * e + 3.0 * _EPS * (abs(k0) + abs(a1) + abs(a2))
            if home < -eh:
                return 0.0  # already closer than c at home
            if home <= eh:
                # at distance c within rounding: exact when the home offset has a zero
                # component (e.g. l1 = l2 for a1 on d1), else only the certified route tells
                hx, hy = d[0] + d[2] + d[4], d[1] + d[3] + d[5]
                if not (cr.exact_sum(d[0], d[2], d[4]) and cr.exact_sum(d[1], d[3], d[5])
                        and (hx == 0.0 or hy == 0.0)):
                    return -1.0
                if abs(hx) + abs(hy) <= cij:
                    return 0.0  # closer than c, or a root at alpha = 0
                return -1.0
            if T <= 0.0:
                continue
            g[0], g[1], g[2], g[3], g[4] = k0, a1, b1, a2, b2
            if cr.cleared(g, q, 0, 0.0, 0.0, B, cap):
                continue
            n = cr.window_roots(k0, a1, b1, a2, b2, e, T, False, roots, errs, stack)
            if n < 0:
                return -1.0
            if n > 0:
                best = 2.0 * math.atan(abs(roots[0]))
                T = math.tan(0.5 * (best - W)) if best > W else 0.0
            continue
        length = _value(index, coef, r, 10, P)
        if length == 0.0 or (side[r] == -1 and cij == 0.0):
            continue
        for k in range(5):
            g[k] = _value(index, coef, r, k, P)          # n(alpha)
            q[k] = _value(index, coef, r, 5 + k, P)      # s(alpha)
        if cij > 0.0:
            # already closer than c at home: inside the edge, |n(0)| < c (sums of single
            # lengths: exact, then decided exactly, as the certified route decides them)
            n_home, s_home = g[0] + g[1] + g[3], q[0] + q[1] + q[3]
            en = 0.0 if cr.exact_sum(g[0], g[1], g[3]) else 4.0 * _EPS * (
                abs(g[0]) + abs(g[1]) + abs(g[3]) + cij)
            es = 0.0 if cr.exact_sum(q[0], q[1], q[3]) else 4.0 * _EPS * (
                abs(q[0]) + abs(q[1]) + abs(q[3]) + length)
            # each test three-valued (1 yes, 0 no, -1 undecided), strict as the certified one
            if es == 0.0:
                s_in = 1 if 0.0 < s_home < length else 0
            else:
                s_in = 1 if es < s_home < length - es else (
                    0 if s_home < -es or s_home > length + es else -1)
            if en == 0.0:
                n_in = 1 if abs(n_home) < cij else 0
            else:
                n_in = 1 if abs(n_home) < cij - en else (0 if abs(n_home) > cij + en else -1)
            if s_in == 1 and n_in == 1:
                return 0.0
            if s_in != 0 and n_in != 0:
                return -1.0
        if T <= 0.0:
            continue
        # single lengths (times 1 or 2) are exact; only the shift by c may round
        k0 = g[0] - side[r] * cij
        b = k0 - g[0]
        exact = (g[0] - (k0 - b)) + (-side[r] * cij - b) == 0.0
        g[0] = k0
        if cr.cleared(g, q, 1, 0.0, length, B, cap):
            continue
        n = cr.window_roots(g[0], g[1], g[2], g[3], g[4], 0.0 if exact else _EPS * abs(k0), T,
                          exact, roots, errs, stack)
        if n < 0:
            return -1.0
        D = abs(q[1]) + abs(q[2]) + 2.0 * abs(q[3]) + 2.0 * abs(q[4])
        for i in range(n):
            alpha = 2.0 * math.atan(abs(roots[i]))
            if alpha >= best - W:
                break
            # where on the edge, tested as the certified route tests it
            s = cr.trig_at(q[0], q[1], q[2], q[3], q[4], roots[i])
            es = 2.2 * errs[i] * D + 64.0 * _EPS * (abs(q[0]) + D)
            if s < -es or s > length + es:
                continue  # the vertex crosses the edge's line beside the edge
            if not (es <= s <= length - es):
                return -1.0  # at an end of the edge within rounding: the certified route
            best = alpha
            T = math.tan(0.5 * (best - W)) if best > W else 0.0
            break
    return best


@_jit
def _contact_range(h1: FloatArray, h2: FloatArray, h3: FloatArray, l1: FloatArray,
                   l2: FloatArray, c: FloatArray, cap: FloatArray, kind: IntArray,
                   cable: IntArray, pair: IntArray, side: IntArray, index: IntArray,
                   coef: FloatArray, hinge: IntArray, nfree: IntArray, joined_by: IntArray,
                   start: int, stop: int, out: FloatArray) -> None:
    """min(cap, alpha_contact) of designs start .. stop-1 into ``out``: -1 where only
    the certified route can decide, NaN for an invalid input."""
    P = np.empty(5)
    scratch = np.empty((3, 6))
    B = np.empty((4, 21))
    roots = np.empty(8)
    errs = np.empty(8)
    stack = np.empty((cr.STACK, 2))
    for i in range(start, stop):
        if not (valid_design(h1[i], h2[i], h3[i], l1[i], l2[i]) and 0.0 <= c[i] < math.inf
                and 0.0 <= cap[i] <= CAP_MAX):
            out[i] = math.nan
            continue
        P[0], P[1], P[2], P[3], P[4] = h1[i], h2[i], h3[i], l1[i], l2[i]
        out[i] = _contact_upto(P, c[i], cap[i], kind, cable, pair, side, index, coef,
                               hinge, nfree, joined_by, scratch, B, roots, errs, stack)


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _contact_kernel(h1: FloatArray, h2: FloatArray, h3: FloatArray, l1: FloatArray,
                    l2: FloatArray, c: FloatArray, cap: FloatArray, kind: IntArray,
                    cable: IntArray, pair: IntArray, side: IntArray, index: IntArray,
                    coef: FloatArray, hinge: IntArray, nfree: IntArray, joined_by: IntArray,
                    out: FloatArray) -> None:
    """:func:`_contact_range` of every design, blocks of designs in parallel."""
    n = out.size
    for blk in numba.prange((n + _BLOCK - 1) // _BLOCK):
        _contact_range(h1, h2, h3, l1, l2, c, cap, kind, cable, pair, side, index, coef, hinge,
                       nfree, joined_by, blk * _BLOCK, min(n, (blk + 1) * _BLOCK), out)


def _run(params: list[FloatArray], c: FloatArray, cap: FloatArray) -> FloatArray:
    t = template_arrays()
    out = np.empty(params[0].size)
    args = (*params, c, cap, t.kind, t.cable, t.pair, t.side, t.index, t.coef, t.hinge,
            t.nfree, t.joined_by)
    if out.size > _SERIAL:
        launch(_contact_kernel, *args, out)
    elif out.size:
        # a few designs (a generation of differential evolution): waking the
        # parallel threads would cost more than the work
        serial: Callable[..., None] = _contact_range
        serial(*args, 0, out.size, out)
    return out


def _validate(params: list[FloatArray], c: FloatArray, cap: FloatArray) -> None:
    """Raise ValueError naming the first invalid input (the kernel gave NaN)."""
    check_design(*params)
    if np.any(~np.isfinite(c) | (c < 0)):
        raise ValueError("clearance must be finite and >= 0")
    if np.any(~np.isfinite(cap) | (cap < 0) | (cap > CAP_MAX)):
        raise ValueError("alpha_sing must lie in [0, pi/2]")


def _flat(h1: ArrayLike, h2: ArrayLike, h3: ArrayLike, l1: ArrayLike, l2: ArrayLike,
          clearance: ArrayLike, alpha_sing: ArrayLike | None
          ) -> tuple[tuple[int, ...], list[FloatArray], FloatArray, FloatArray]:
    from tenstack.batch.alpha_sing import alpha_sing as _alpha_sing

    params = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64)
                                   for v in (h1, h2, h3, l1, l2)))
    a = _alpha_sing(*params) if alpha_sing is None else np.asarray(alpha_sing, np.float64)
    shape, flat = flat_inputs(*params, clearance, a)
    return shape, flat[:5], flat[5], flat[6]


def usable_range(h1: ArrayLike, h2: ArrayLike, h3: ArrayLike, l1: ArrayLike, l2: ArrayLike,
                 clearance: ArrayLike = 0.0, *, alpha_sing: ArrayLike | None = None
                 ) -> FloatArray:
    """min(alpha_sing, alpha_contact) for a batch of segments alone, rad (broadcasting).

    ``clearance`` c >= 0 as in :func:`tenstack.analysis.contact.alpha_contact`;
    ``alpha_sing`` (the designs' own, e.g. from
    :func:`tenstack.batch.alpha_sing.alpha_sing`) is computed when not given.
    Within 1e-9 rad of :func:`usable_range_certified`, which decides every
    design the kernel cannot. Raises ``ValueError`` naming the parameter if an
    input is invalid.
    """
    shape, params, c, cap = _flat(h1, h2, h3, l1, l2, clearance, alpha_sing)
    out = _run(params, c, cap)
    rest = np.flatnonzero(~(out >= 0))
    if rest.size and np.isnan(out[rest]).any():
        _validate(params, c, cap)
    for i in rest:
        seg = Segment(*(float(a[i]) for a in params))
        out[i] = min(float(cap[i]), certified_alpha_contact(seg, float(c[i])).alpha)
    return out.reshape(shape)


def usable_range_certified(segment: Segment, clearance: float = 0.0) -> float:
    """min(alpha_sing, alpha_contact) of one segment alone by the certified routes."""
    return min(alpha_sing_certified(segment), certified_alpha_contact(segment, clearance).alpha)


def fallback_fraction(h1: ArrayLike, h2: ArrayLike, h3: ArrayLike, l1: ArrayLike,
                      l2: ArrayLike, clearance: ArrayLike = 0.0) -> float:
    """Share of designs the kernel hands to the certified route (diagnostics)."""
    _shape, params, c, cap = _flat(h1, h2, h3, l1, l2, clearance, None)
    out = _run(params, c, cap)
    return float(np.mean(out < 0)) if out.size else 0.0


__all__ = ["W", "fallback_fraction", "usable_range", "usable_range_certified"]
