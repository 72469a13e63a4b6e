"""Real roots of degree-2 trigonometric polynomials on the circle.

Every question the paper asks of one segment (singular poses, eq. 9; poses
for a given cable length, eq. 7) is the zero set of

    g(a) = k0 + a1 cos a + b1 sin a + a2 cos 2a + b2 sin 2a ,   a in (-pi, pi].

The half-angle substitution t = tan(a/2) turns ``(1+t^2)^2 g`` into a quartic
p(t) (:func:`half_angle_quartic`); its leading coefficient is g(pi), so a
degree drop means roots at a = pi. Two routes solve it:

* :func:`circle_roots` -- certified: exact rational coefficients, real-root
  isolation by FLINT/Arb (``fmpz_poly.complex_roots``, which returns real roots
  with exactly zero imaginary part and exact multiplicities), each root
  returned with a guaranteed enclosing interval.
* :func:`tenstack.roots.fast.smallest_root_kernel` -- fast and floating point, for batches: roots
  of p, p', p'', p''' are bracketed recursively (each derivative's roots cut
  the interval into pieces where the next one down is monotone), refined by
  safeguarded Newton, with a rounding-error bound that flags every design whose
  answer the float computation cannot decide (near-double roots, multiple
  roots). Flagged designs go to the certified route.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import flint

#: Working precision (bits) of the certified route.
CERTIFIED_PREC = 212

# python-flint keeps one working precision for the whole process (``flint.ctx``
# is not thread-local), so ``ctx.workprec`` restores it on exit, error or not,
# but cannot keep it from other threads. The lock makes every certified call
# of tenstack run alone at CERTIFIED_PREC (otherwise a thread finishing first
# would restore the old precision under a thread still working). Residual
# limitation: flint code outside tenstack running in another thread during a
# call sees CERTIFIED_PREC.
_PREC_LOCK = threading.Lock()


class DegenerateError(ValueError):
    """The trigonometric polynomial vanishes identically: no isolated roots."""


def exact(values: Iterable[Any]) -> tuple[Fraction, ...]:
    """The exact rational value of each float (no rounding: Fraction(float) is exact)."""
    return tuple(Fraction(float(v)) for v in values)


def exact_fmpq(values: Iterable[Any]) -> tuple[Any, ...]:
    """:func:`exact` as FLINT rationals (``flint.fmpq``): the same values, whose
    arithmetic runs in C (the contact conditions build hundreds per segment)."""
    return tuple(flint.fmpq(*float(v).as_integer_ratio()) for v in values)


def _fmpq(v: Any) -> Any:
    """A Fraction, int or fmpq as an fmpq (the same value)."""
    if isinstance(v, flint.fmpq):
        return v
    f = Fraction(v)
    return flint.fmpq(f.numerator, f.denominator)


def to_float(v: Any) -> float:
    """The float nearest an exact rational (Fraction or fmpq), as ``float(Fraction)``
    rounds it: the integer quotient p / q, correctly rounded."""
    if isinstance(v, flint.fmpq):
        return int(v.p) / int(v.q)
    return float(v)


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

    ``coeffs`` = (k0, a1, b1, a2, b2) as exact rationals (Fractions or fmpq).
    Raises :class:`DegenerateError` if g is identically zero.
    """
    k0, a1, b1, a2, b2 = (_fmpq(v) for v in coeffs)
    c = half_angle_quartic(k0, a1, b1, a2, b2)
    if all(v == 0 for v in c):
        raise DegenerateError("the polynomial vanishes identically: every angle is a root")
    den = math.lcm(*(int(v.q) for v in c))
    poly: Any = flint.fmpz_poly([int(v.p) * (den // int(v.q)) for v in c])
    with _PREC_LOCK, flint.ctx.workprec(CERTIFIED_PREC):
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
    return sorted(found, key=lambda r: r.midpoint)


def trig_enclosure(coeffs: Sequence[Fraction], lower: float, upper: float) -> tuple[float, float]:
    """A rigorous enclosure (lo, hi) of g over alpha in [lower, upper] (Arb balls).

    ``coeffs`` = (k0, a1, b1, a2, b2) exact; used to decide a sign at a
    certified root (its interval) without a tolerance, whatever the scale.
    """
    if not lower <= upper:
        raise ValueError(f"empty interval [{lower!r}, {upper!r}]")
    with _PREC_LOCK, flint.ctx.workprec(CERTIFIED_PREC):
        a = flint.arb(0.5 * lower + 0.5 * upper, 0.5 * upper - 0.5 * lower)
        # the midpoint and radius above may round: widen by the interval's ulp
        a = a.union(flint.arb(lower)).union(flint.arb(upper))
        k0, a1, b1, a2, b2 = (flint.arb(_fmpq(v)) for v in coeffs)
        g = k0 + a1 * a.cos() + b1 * a.sin() + a2 * (2 * a).cos() + b2 * (2 * a).sin()
        return _outward(g)
