"""Roots of one contact condition in a window of alpha, in floating point (numba).

The numerical core of :mod:`tenstack.batch.alpha_contact`: every function
here proves its answer against a rounding-error bound or says it cannot
(-1), so the kernel can hand the design to the certified route.

* :func:`cleared` -- no root in [-A, A] at all, from Taylor enclosures of the
  condition (and of the position along the edge) on 1, 4 and 16 pieces: the
  cheap test that settles almost every condition of almost every design;
* :func:`window_roots` -- every root of the half-angle quartic in |t| < T,
  isolated by Descartes' rule of signs on Moebius transforms
  (:func:`tenstack.roots.fast._variations`), refined and bracketed
  (:func:`tenstack.roots.fast._bracket`), with exact roots at alpha = 0
  divided out where the coefficients are exact;
* :func:`coincide` -- two vertices meeting (|D|^2 = 0 has only double roots,
  which floating point cannot isolate): a common root of Re D and Im D.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from tenstack.roots import fast

FloatArray = NDArray[np.float64]

_EPS = fast._EPS
#: Depth of the bisection stack and the shortest interval it splits.
STACK = 64
_MIN_WIDTH = 1e-12

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")


@_jit
def _horner(c0: float, c1: float, c2: float, c3: float, c4: float, t: float) -> float:
    return (((c4 * t + c3) * t + c2) * t + c1) * t + c0


@_jit
def _isolate(c0: float, c1: float, c2: float, c3: float, c4: float, m0: float, m1: float,
             m2: float, m3: float, m4: float, v: float, lo: float, hi: float,
             roots: FloatArray, errs: FloatArray, stack: FloatArray) -> int:
    """Every root of p in (lo, hi), each proven to within errs[k] <= ROOT_TOL / 2.

    Descartes' bound on the Moebius transform of each interval: 0 variations,
    no root; 1 with decided, opposite end signs, one root (refined, then a
    sign change proven around it); else split near the middle at a point
    where p's sign is decided. Returns the count, or -1 when undecided.
    """
    n = 0
    stack[0, 0], stack[0, 1] = lo, hi - lo
    top = 1
    while top > 0:
        top -= 1
        a, w = stack[top, 0], stack[top, 1]
        nv, s_lo, s_hi = fast._variations(c0, c1, c2, c3, c4, v, a, w)
        if nv == 0:
            continue
        if nv == 1 and s_lo != 0 and s_hi != 0 and s_lo != s_hi:
            t = fast._refine(c0, c1, c2, c3, c4, 0, a, a + w, _horner(c0, c1, c2, c3, c4, a))
            h = fast._bracket(c0, c1, c2, c3, c4, m0, m1, m2, m3, m4, v, t)
            if h < 0.0 or n == 4:
                return -1
            roots[n], errs[n] = t, h
            n += 1
            continue
        if w <= _MIN_WIDTH or top + 2 > STACK:
            return -1
        mid = math.nan
        for frac in (0.5, 0.4375, 0.5625, 0.375):
            x = a + frac * w
            if abs(_horner(c0, c1, c2, c3, c4, x)) > fast._bound(m0, m1, m2, m3, m4, v, x):
                mid = x
                break
        if mid != mid:
            return -1
        stack[top, 0], stack[top, 1] = mid, a + w - mid
        stack[top + 1, 0], stack[top + 1, 1] = a, mid - a
        top += 2
    return n


@_jit
def trig_at(k0: float, a1: float, b1: float, a2: float, b2: float, t: float) -> float:
    """k0 + a1 cos a + b1 sin a + a2 cos 2a + b2 sin 2a at a = 2 atan t (rational in t)."""
    u = 1.0 + t * t
    c = (1.0 - t * t) / u
    s = 2.0 * t / u
    return k0 + a1 * c + b1 * s + a2 * (c * c - s * s) + b2 * (2.0 * s * c)


@_jit
def exact_sum(x: float, y: float, z: float) -> bool:
    """Is the float sum (x + y) + z the exact sum? (Knuth's two-sum of each addition.)"""
    s = x + y
    b = s - x
    if (x - (s - b)) + (y - b) != 0.0:
        return False
    t = s + z
    b = t - s
    return (s - (t - b)) + (z - b) == 0.0


@_jit
def window_roots(k0: float, a1: float, b1: float, a2: float, b2: float, e: float, T: float,
                  exact: bool, roots: FloatArray, errs: FloatArray, stack: FloatArray) -> int:
    """Roots of k0 + a1 cos + b1 sin + a2 cos 2 + b2 sin 2 with |t| < T, nearest first.

    ``e`` bounds the error of each of the five coefficients; ``exact``: they are
    exact, so a root at alpha = 0 (p(0) = 0, or p(0) = p'(0) = 0, by exact
    sums) is known exactly and divided out. Returns the count (roots[k] in t,
    proven within errs[k]), or -1 when undecided (p within rounding of 0
    identically or at +-T, or a root not isolated).
    """
    c0, c1, c2, c3, c4 = fast._half_angle_quartic(k0, a1, b1, a2, b2, False)
    m0, m1, m2, m3, m4 = fast._half_angle_quartic(abs(k0), abs(a1), abs(b1), abs(a2),
                                                  abs(b2), True)
    # the quartic's coefficients combine the five with weights summing to <= 8
    v = 8.0 * e + 4.0 * _EPS * max(m0, m1, m2, m3, m4)
    at0 = 0
    if exact and c0 == 0.0 and exact_sum(k0, a1, a2):
        at0 = 1
        if c1 == 0.0 and exact_sum(2.0 * b1, 4.0 * b2, 0.0):
            at0 = 2
            if c2 == 0.0:
                return -1  # a triple root at home
            c0, c1, c2, c3, c4 = c2, c3, c4, 0.0, 0.0
            m0, m1, m2, m3, m4 = m2, m3, m4, 0.0, 0.0
        else:
            c0, c1, c2, c3, c4 = c1, c2, c3, c4, 0.0
            m0, m1, m2, m3, m4 = m1, m2, m3, m4, 0.0
    for k in range(at0):
        roots[k], errs[k] = 0.0, 0.0
    err0 = fast._bound(m0, m1, m2, m3, m4, v, 0.0)
    if abs(c0) <= err0 and max(abs(c1), abs(c2), abs(c3), abs(c4)) <= v:
        return -1  # identically zero within rounding: only exact arithmetic can tell
    reach = (((abs(c4) + v) * T + abs(c3) + v) * T + abs(c2) + v) * T + abs(c1) + v
    if abs(c0) - err0 > reach * T:
        return at0  # |p(t)| >= |p(0)| - sum |c_k| |t|^k > 0 on the window
    if (abs(_horner(c0, c1, c2, c3, c4, -T)) <= fast._bound(m0, m1, m2, m3, m4, v, -T)
            or abs(_horner(c0, c1, c2, c3, c4, T)) <= fast._bound(m0, m1, m2, m3, m4, v, T)):
        return -1
    n = _isolate(c0, c1, c2, c3, c4, m0, m1, m2, m3, m4, v, -T, T, roots[at0:], errs[at0:],
                 stack)
    if n < 0:
        return -1
    n += at0
    for i in range(1, n):  # a handful: insertion sort by |t|
        k = i
        while k > 0 and abs(roots[k]) < abs(roots[k - 1]):
            roots[k], roots[k - 1] = roots[k - 1], roots[k]
            errs[k], errs[k - 1] = errs[k - 1], errs[k]
            k -= 1
    return n


@_jit
def coincide(d: FloatArray, T: float, roots: FloatArray, errs: FloatArray,
              stack: FloatArray) -> float:
    """The nearest |t| < T where z0 + z1 e^{ia} + z2 e^{2ia} = 0 (d = x0, y0, .., y2):
    inf if nowhere, -1 when undecided.

    |D|^2 has only double roots, which floating point cannot isolate; a common
    root of Re D and Im D (each exact here: single lengths) can be excluded:
    disjoint certified enclosures of their roots prove that there is none.
    """
    x0, y0, x1, y1, x2, y2 = d[0], d[1], d[2], d[3], d[4], d[5]
    n_re = window_roots(x0, x1, -y1, x2, -y2, 0.0, T, True, roots, errs, stack)
    if n_re == 0:
        return math.inf
    n_im = window_roots(y0, y1, x1, y2, x2, 0.0, T, True, roots[4:], errs[4:], stack)
    if n_im == 0:
        return math.inf
    if n_re < 0 or n_im < 0:
        return -1.0
    for i in range(n_re):
        for k in range(4, 4 + n_im):
            if abs(roots[i] - roots[k]) <= 2.0 * (errs[i] + errs[k]):
                return -1.0  # a touch, or a near miss only exact arithmetic tells apart
    return math.inf


@_jit
def basis(A: float, B: FloatArray) -> None:
    """cos m, sin m, cos 2m, sin 2m (rows of B) at the centres m of 1, 4 and 16 equal
    pieces of [-A, A] (columns 0, 1-4, 5-20; piece k of 4 holds pieces 4k..4k+3 of 16)."""
    col = 0
    for K in (1, 4, 16):
        h = A / K
        cs, ss = math.cos(2.0 * h), math.sin(2.0 * h)
        co, si = math.cos(h - A), math.sin(h - A)
        for _ in range(K):
            B[0, col], B[1, col] = co, si
            B[2, col], B[3, col] = co * co - si * si, 2.0 * si * co
            co, si = co * cs - si * ss, si * cs + co * ss
            col += 1


@_jit
def _excludes(k0: float, a1: float, b1: float, a2: float, b2: float, lo: float, hi: float,
              B: FloatArray, col: int, h: float) -> bool:
    """Does g = k0 + a1 cos + b1 sin + a2 cos 2 + b2 sin 2 stay outside [lo, hi] on the
    piece of half-width h centred at column ``col`` of B?

    Two Taylor enclosures around the centre m, intersected: g(m) +- |g'(m)| h +-
    max|g''| h^2 / 2, and the range of g(m) + g'(m) d + g''(m) d^2 / 2 on [-h, h]
    +- max|g'''| h^3 / 6; with a margin for the rounding of the basis.
    """
    C, S, C2, S2 = B[0, col], B[1, col], B[2, col], B[3, col]
    g = k0 + a1 * C + b1 * S + a2 * C2 + b2 * S2
    g1 = -a1 * S + b1 * C - 2.0 * a2 * S2 + 2.0 * b2 * C2
    g2 = -a1 * C - b1 * S - 4.0 * a2 * C2 - 4.0 * b2 * S2
    L2 = abs(a1) + abs(b1) + 4.0 * abs(a2) + 4.0 * abs(b2)
    L3 = abs(a1) + abs(b1) + 8.0 * abs(a2) + 8.0 * abs(b2)
    margin = 1e-12 * (abs(k0) + L3)
    r1 = abs(g1) * h + 0.5 * L2 * h * h + margin
    # the quadratic's range: its ends, and its vertex where it falls inside
    qa = g - g1 * h + 0.5 * g2 * h * h
    qb = g + g1 * h + 0.5 * g2 * h * h
    qlo, qhi = min(qa, qb), max(qa, qb)
    if g2 != 0.0 and abs(g1) < abs(g2) * h:
        qv = g - 0.5 * g1 * g1 / g2
        qlo, qhi = min(qlo, qv), max(qhi, qv)
    r3 = L3 * h * h * h / 6.0 + margin
    low = max(g - r1, qlo - r3)
    high = min(g + r1, qhi + r3)
    return bool(low > hi or high < lo)


@_jit
def _piece_clear(p: FloatArray, q: FloatArray, mode: int, qlo: float, qhi: float,
                 B: FloatArray, col: int, h: float) -> bool:
    if _excludes(p[0], p[1], p[2], p[3], p[4], 0.0, 0.0, B, col, h):
        return True
    if mode == 0:
        return False
    return _excludes(q[0], q[1], q[2], q[3], q[4], qlo, qhi, B, col, h)


@_jit
def cleared(p: FloatArray, q: FloatArray, mode: int, qlo: float, qhi: float, B: FloatArray,
             A: float) -> bool:
    """No alpha in [-A, A] with p = 0 (mode 0), with p = 0 and q in [qlo, qhi] (1), or
    with p = q = 0 (2)? Proven on 1, then 4, then 16 pieces (only where needed)."""
    if _piece_clear(p, q, mode, qlo, qhi, B, 0, A):
        return True
    for k in range(4):
        if _piece_clear(p, q, mode, qlo, qhi, B, 1 + k, 0.25 * A):
            continue
        for i in range(4):
            if not _piece_clear(p, q, mode, qlo, qhi, B, 5 + 4 * k + i, 0.0625 * A):
                return False
    return True
