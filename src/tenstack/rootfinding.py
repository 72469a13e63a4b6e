"""Real roots of degree-2 trigonometric polynomials on the circle.

Every question the paper asks of one segment (singular poses, eq. 10; poses
for a given cable length, eq. 7) is the zero set of

    g(a) = k0 + a1 cos a + b1 sin a + a2 cos 2a + b2 sin 2a ,   a in (-pi, pi].

The half-angle substitution t = tan(a/2) turns ``(1+t^2)^2 g`` into a quartic
p(t) (:func:`half_angle_quartic`); its leading coefficient is g(pi), so a
degree drop means roots at a = pi. Two routes solve it:

* :func:`circle_roots` -- certified: exact rational coefficients, real-root
  isolation by FLINT/Arb (``fmpz_poly.complex_roots``, which returns real roots
  with exactly zero imaginary part and exact multiplicities), each root
  returned with a guaranteed enclosing interval.
* :func:`smallest_root_kernel` -- fast and floating point, for batches: roots
  of p, p', p'', p''' are bracketed recursively (each derivative's roots cut
  the interval into pieces where the next one down is monotone), refined by
  safeguarded Newton, with a rounding-error bound that flags every design whose
  answer the float computation cannot decide (near-double roots, multiple
  roots). Flagged designs go to the certified route.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import flint
import numba
import numpy as np

#: Working precision (bits) of the certified route.
CERTIFIED_PREC = 212


class DegenerateError(ValueError):
    """The trigonometric polynomial vanishes identically: no isolated roots."""


def exact(values: Iterable[Any]) -> tuple[Fraction, ...]:
    """The exact rational value of each float (no rounding: Fraction(float) is exact)."""
    return tuple(Fraction(float(v)) for v in values)


def half_angle_quartic(k0: Any, a1: Any, b1: Any, a2: Any, b2: Any,
                       absolute: bool = False) -> tuple[Any, Any, Any, Any, Any]:
    """Coefficients (c0, c1, c2, c3, c4) of p(t) = (1+t^2)^2 g(2 atan t).

    With ``absolute=True`` the inputs are magnitudes and the result bounds the
    magnitude of every term (used for rounding-error bounds). Plain arithmetic,
    for floats, Fractions and sympy alike.
    """
    s = 1 if absolute else -1
    c0 = k0 + a1 + a2
    c1 = 2 * b1 + 4 * b2
    c2 = 2 * k0 + s * 6 * a2
    c3 = 2 * b1 + s * 4 * b2
    c4 = k0 + s * a1 + a2
    return c0, c1, c2, c3, c4


def trig_derivative(k0: Any, a1: Any, b1: Any, a2: Any, b2: Any) -> tuple[Any, Any, Any, Any, Any]:
    """Coefficients of dg/da for g = k0 + a1 cos + b1 sin + a2 cos2 + b2 sin2."""
    return 0 * k0, b1, -a1, 2 * b2, -2 * a2


# ---------------------------------------------------------------- certified


@dataclass(frozen=True)
class CircleRoot:
    """A root of g on (-pi, pi], certified: ``lower <= alpha <= upper``."""

    lower: float
    upper: float
    multiplicity: int
    midpoint: float

    @property
    def bounds(self) -> tuple[float, float]:
        return (self.lower, self.upper)

    def negated(self) -> CircleRoot:
        """The root of g(-a): -alpha, kept in (-pi, pi] (so pi stays pi)."""
        if self.lower == math.pi or (self.lower <= math.pi <= self.upper and self.upper > 3):
            return self
        return CircleRoot(-self.upper, -self.lower, self.multiplicity, -self.midpoint)


def _outward(x: Any) -> tuple[float, float]:
    """Float interval enclosing the arb ball x."""
    lo = float(x.lower())
    hi = float(x.upper())
    return math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)


def circle_roots(coeffs: Sequence[Fraction]) -> list[CircleRoot]:
    """Every root of g on (-pi, pi], exactly isolated, sorted by alpha.

    ``coeffs`` = (k0, a1, b1, a2, b2) as exact rationals. Raises
    :class:`DegenerateError` if g is identically zero.
    """
    k0, a1, b1, a2, b2 = coeffs
    c = [Fraction(v) for v in half_angle_quartic(k0, a1, b1, a2, b2)]
    if all(v == 0 for v in c):
        raise DegenerateError("the polynomial vanishes identically: every angle is a root")
    den = math.lcm(*(v.denominator for v in c))
    poly: Any = flint.fmpz_poly([int(v * den) for v in c])
    old = flint.ctx.prec
    flint.ctx.prec = CERTIFIED_PREC
    try:
        found: list[CircleRoot] = []
        for z, mult in poly.complex_roots():
            if not z.imag.is_zero():
                continue
            alpha = 2 * z.real.atan()
            lo, hi = _outward(alpha)
            found.append(CircleRoot(lo, hi, int(mult), float(alpha.mid())))
        drop = 4 - poly.degree()
        if drop > 0:  # t = infinity, i.e. alpha = pi exactly
            found.append(CircleRoot(math.pi, math.nextafter(math.pi, 4.0), drop, math.pi))
    finally:
        flint.ctx.prec = old
    return sorted(found, key=lambda r: r.midpoint)


# ---------------------------------------------------------------- fast path

_EPS = 2.220446049250313e-16
#: Half-width of the t-interval searched by the fast kernel: |alpha| <= 2 atan(1.25).
T_SEARCH = 1.25
#: A root whose rounding-error bound exceeds this (in t) is left to the certified route.
ROOT_TOL = 2e-10
#: A critical value within this many error bounds of zero may hide a double root.
CRIT_FACTOR = 8.0

_jit = numba.njit(cache=True, nogil=True)
_half_angle_quartic = _jit(half_angle_quartic)


@_jit
def _eval(c0: float, c1: float, c2: float, c3: float, c4: float,
          order: int, t: float) -> tuple[float, float]:
    """(p^(order)(t), p^(order+1)(t)) by Horner."""
    if order == 0:
        return ((((c4 * t + c3) * t + c2) * t + c1) * t + c0,
                ((4 * c4 * t + 3 * c3) * t + 2 * c2) * t + c1)
    if order == 1:
        return (((4 * c4 * t + 3 * c3) * t + 2 * c2) * t + c1,
                (12 * c4 * t + 6 * c3) * t + 2 * c2)
    if order == 2:
        return (12 * c4 * t + 6 * c3) * t + 2 * c2, 24 * c4 * t + 6 * c3
    return 24 * c4 * t + 6 * c3, 24 * c4


@_jit
def _refine(c0: float, c1: float, c2: float, c3: float, c4: float, order: int,
            lo: float, hi: float, flo: float) -> float:
    """Root of p^(order) in [lo, hi], which brackets a sign change (flo = value at lo).

    Safeguarded Newton: a Newton step is taken when it stays inside the
    bracket and halves it at least as fast as bisection would; else bisect.
    """
    x = 0.5 * (lo + hi)
    dx_old = hi - lo
    for _ in range(200):
        fx, dfx = _eval(c0, c1, c2, c3, c4, order, x)
        if fx == 0.0:
            return x
        if (fx < 0.0) == (flo < 0.0):
            lo = x
        else:
            hi = x
        if hi - lo <= 2.0 * _EPS * max(abs(lo), abs(hi), 1e-300):
            break
        step = fx / dfx if dfx != 0.0 else math.inf
        xn = x - step
        if lo < xn < hi and abs(step) < 0.5 * dx_old:
            dx_old = abs(step)
            if xn == x:
                break
            x = xn
        else:
            dx_old = hi - lo
            x = 0.5 * (lo + hi)
    return x


@_jit
def _level_roots(c0: float, c1: float, c2: float, c3: float, c4: float, order: int,
                 lo: float, hi: float, cuts: np.ndarray, ncut: int,
                 out: np.ndarray) -> int:
    """Roots of p^(order) in [lo, hi], given the sorted roots ``cuts`` of
    p^(order+1) (between cuts p^(order) is monotone). Returns the count."""
    n = 0
    a = lo
    fa = _eval(c0, c1, c2, c3, c4, order, a)[0]
    if fa == 0.0:
        out[n] = a
        n += 1
    for k in range(ncut + 1):
        b = cuts[k] if k < ncut else hi
        fb = _eval(c0, c1, c2, c3, c4, order, b)[0]
        if fb == 0.0:
            if n == 0 or out[n - 1] != b:
                out[n] = b
                n += 1
        elif fa != 0.0 and (fa < 0.0) != (fb < 0.0):
            out[n] = _refine(c0, c1, c2, c3, c4, order, a, b, fa)
            n += 1
        a, fa = b, fb
    return n


@_jit
def smallest_root_kernel(k0: float, a1: float, b1: float, a2: float, b2: float,
                         scale: float, work: np.ndarray) -> float:
    """|alpha| of the root of g nearest to alpha = 0 within |t| <= T_SEARCH.

    Returns -1.0 when the float computation cannot decide the answer to
    ROOT_TOL (or finds no root): the caller must use :func:`circle_roots`.
    ``scale`` bounds the magnitude of the products that formed the
    coefficients (their rounding error is counted with it); ``work`` is a
    scratch array of length >= 25.
    """
    c0, c1, c2, c3, c4 = _half_angle_quartic(k0, a1, b1, a2, b2, False)
    m0, m1, m2, m3, m4 = _half_angle_quartic(abs(k0), abs(a1), abs(b1), abs(a2), abs(b2), True)
    lo, hi = -T_SEARCH, T_SEARCH
    cuts = work[0:4]
    nxt = work[4:8]
    seen = work[8:20]  # the cuts of every level: where roots may hide
    nseen = 0
    ncut = 0
    for order in (3, 2, 1):
        ncut_new = _level_roots(c0, c1, c2, c3, c4, order, lo, hi, cuts, ncut, nxt)
        for i in range(ncut_new):
            cuts[i] = nxt[i]
            seen[nseen] = nxt[i]
            nseen += 1
        ncut = ncut_new
    roots = work[20:25]
    nroot = _level_roots(c0, c1, c2, c3, c4, 0, lo, hi, cuts, ncut, roots)
    best = math.inf
    for i in range(nroot):
        if abs(roots[i]) < best:
            best = abs(roots[i])
    if best == math.inf:
        return -1.0
    # Which answers can the rounding error change? Error bound of p(t):
    # Horner (about 8 eps) on the terms plus the coefficients' own rounding.
    for i in range(nseen + nroot):
        t = seen[i] if i < nseen else roots[i - nseen]
        if abs(t) > best + 1e-6:
            continue
        s = (1.0 + t * t) ** 2
        delta = 16.0 * _EPS * ((((m4 * abs(t) + m3) * abs(t) + m2) * abs(t) + m1) * abs(t)
                                + m0 + 8.0 * scale * s)
        val, slope = _eval(c0, c1, c2, c3, c4, 0, t)
        if i < nseen:
            # p within rounding of zero at a root of p', p'' or p''': a double
            # root may hide here, or close roots be merged (near-triple roots
            # hide the critical points of p themselves, hence every level)
            if abs(val) <= CRIT_FACTOR * delta:
                return -1.0
        elif abs(slope) * ROOT_TOL <= delta:
            return -1.0  # this root is not known to ROOT_TOL
    return 2.0 * math.atan(best)
