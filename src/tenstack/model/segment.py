"""One segment of the stack: geometry and kinematics (paper, section 2).

A segment has a base plate of half-width ``l1`` (points a1, a2), a spine of
three links ``h1`` (a0b0), ``h2`` (b0c0), ``h3`` (c0d0) whose two revolute joints
turn by the same angle alpha, and a moving plate of half-width ``l2`` (d1, d2)
that therefore turns by 2*alpha. Cables/springs run along a1d1 (loop 1) and
a2d2 (loop 2).

The functional core works on plain numbers or numpy arrays (broadcasting):
:func:`points`, :func:`rho_squared_coefficients`, :func:`rho`, :func:`drho`.
:class:`Segment` is a small frozen object over it.

Everything about the cable lengths follows from one fact, checked symbolically
in the tests against eqs. (6)-(7): rho1^2 is a trigonometric polynomial of
degree 2 in alpha (the degree-3 terms of eq. (7) cancel),

    rho1^2 = K + P cos a + Q sin a + R cos 2a + S sin 2a,

and, since the mechanism is symmetric about the spine, rho2(alpha) = rho1(-alpha).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.roots import certified

FloatArray = NDArray[np.float64]

#: Names of the design parameters, in the order every function takes them.
PARAMETERS = ("h1", "h2", "h3", "l1", "l2")

#: Names of the points of eqs. (2)-(5).
POINTS = ("a0", "a1", "a2", "b0", "c0", "d0", "d1", "d2")

#: The range of lengths a :class:`Segment` accepts: its largest length lies in
#: [MIN_LENGTH, MAX_LENGTH] and every nonzero length is at least
#: MIN_LENGTH_RATIO x the largest. Angles are scale-free, but floating point is
#: not: squares of lengths (eq. 7), energies (eq. 11, squares again) and the
#: exact root isolation of eq. (9) need the lengths to be of one order of
#: magnitude within these bounds (outside them ``home_length ** 2`` overflows,
#: products of lengths go subnormal, and FLINT's isolation of near-degenerate
#: quartics runs for minutes). Lengths are in any unit, so a design outside the
#: range is the same design in another unit.
MIN_LENGTH = 1e-50
MAX_LENGTH = 1e50
MIN_LENGTH_RATIO = 1e-13
#: The largest |alpha| the segment's methods take (rad): every pose repeats
#: every 2 pi, and beyond this sin and cos of 2 alpha lose their digits.
MAX_ANGLE = 1e6


def check_design(h1: Any, h2: Any, h3: Any, l1: Any, l2: Any) -> None:
    """Raise ``ValueError`` naming the first invalid parameter.

    Every value must be finite; the spine links ``h1, h2, h3`` are >= 0 and the
    plate half-widths ``l1, l2`` are > 0. Works on scalars and arrays (for an
    array the message names the first offending element).
    """
    for name, value in zip(PARAMETERS, (h1, h2, h3, l1, l2), strict=True):
        arr = np.asarray(value, dtype=float)
        positive = name.startswith("l")
        bad = ~np.isfinite(arr) | ((arr <= 0) if positive else (arr < 0))
        if np.any(bad):
            first = float(arr[bad].flat[0])
            need = "finite and > 0" if positive else "finite and >= 0"
            raise ValueError(f"{name} must be {need}, got {first!r}")


def check_range(h1: float, h2: float, h3: float, l1: float, l2: float) -> None:
    """Raise ``ValueError`` naming the parameter outside the range policy.

    The policy of :data:`MIN_LENGTH`, :data:`MAX_LENGTH` and
    :data:`MIN_LENGTH_RATIO` (for one design of valid, finite numbers; the
    batch kernels take arrays and check only :func:`check_design`'s rule).
    """
    values = dict(zip(PARAMETERS, (h1, h2, h3, l1, l2), strict=True))
    name, largest = max(values.items(), key=lambda kv: kv[1])
    if not MIN_LENGTH <= largest <= MAX_LENGTH:
        raise ValueError(f"{name} = {largest!r} is the largest length and must lie in "
                         f"[{MIN_LENGTH:g}, {MAX_LENGTH:g}] (lengths are in any unit: "
                         "choose one that brings it there)")
    for n, v in values.items():
        if 0 < v < MIN_LENGTH_RATIO * largest:
            raise ValueError(f"{n} = {v!r} is too small beside {name} = {largest!r}: every "
                             f"nonzero length must be at least {MIN_LENGTH_RATIO:g} x the "
                             "largest (give 0 or a larger value)")


def real_number(name: str, value: object) -> float:
    """``value`` as a float, or ``ValueError`` naming it: a real number (an int, a
    float, a numpy scalar), not text and not a bool."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    return float(value)


def check_angle(alpha: Any, name: str = "alpha") -> None:
    """Raise ``ValueError`` unless every joint angle is finite with |alpha| <= MAX_ANGLE."""
    a = np.asarray(alpha, dtype=float)
    bad = ~(np.abs(a) <= MAX_ANGLE)
    if np.any(bad):
        first = float(a[bad].flat[0])
        raise ValueError(f"{name} must be finite with |{name}| <= {MAX_ANGLE:g} rad, "
                         f"got {first!r}")


def rho_squared_coefficients(
    h1: Any, h2: Any, h3: Any, l1: Any, l2: Any
) -> tuple[Any, Any, Any, Any, Any]:
    """Coefficients (K, P, Q, R, S) of rho1^2 as a trigonometric polynomial.

    rho1^2 = K + P cos(a) + Q sin(a) + R cos(2a) + S sin(2a)   (eq. 7 expanded)

    Plain arithmetic only, so it serves floats, numpy arrays, ``Fraction`` (the
    certified path) and sympy symbols (the tests) alike.
    """
    K = h1 * h1 + h2 * h2 + h3 * h3 + l1 * l1 + l2 * l2
    P = 2 * h2 * (h1 + h3)
    Q = -2 * h2 * (l1 + l2)
    R = 2 * (h1 * h3 - l1 * l2)
    S = -2 * (h3 * l1 + h1 * l2)
    return K, P, Q, R, S


def loop_coefficients(
    h1: Any, h2: Any, h3: Any, l1: Any, l2: Any, *, loop: int
) -> tuple[Any, Any, Any, Any, Any]:
    """(K, P, Q, R, S) of rho_loop^2; loop 2 is loop 1 mirrored (alpha -> -alpha)."""
    K, P, Q, R, S = rho_squared_coefficients(h1, h2, h3, l1, l2)
    if loop == 1:
        return K, P, Q, R, S
    if loop == 2:
        return K, P, -Q, R, -S
    raise ValueError(f"loop must be 1 or 2, got {loop!r}")


def _trig(coeffs: tuple[Any, ...], alpha: Any, order: int) -> Any:
    """The order-th alpha-derivative of K + P cos a + Q sin a + R cos 2a + S sin 2a."""
    K, P, Q, R, S = coeffs
    c1, s1 = np.cos(alpha), np.sin(alpha)
    c2, s2 = np.cos(2 * alpha), np.sin(2 * alpha)
    if order == 0:
        return K + P * c1 + Q * s1 + R * c2 + S * s2
    if order == 1:
        return -P * s1 + Q * c1 - 2 * R * s2 + 2 * S * c2
    if order == 2:
        return -P * c1 - Q * s1 - 4 * R * c2 - 4 * S * s2
    raise ValueError("order must be 0, 1 or 2")


def rho_squared(h1: Any, h2: Any, h3: Any, l1: Any, l2: Any, alpha: Any, loop: int = 1,
                order: int = 0) -> FloatArray:
    """rho_loop^2 (order 0, eq. 7) or its first/second alpha-derivative (order 1 of
    loop 1 is eq. 9)."""
    return np.asarray(_trig(loop_coefficients(h1, h2, h3, l1, l2, loop=loop), alpha, order))


def _platform(h1: Any, h2: Any, h3: Any, alpha: Any) -> tuple[Any, Any, Any, Any]:
    """d0 = (xd, yd) and (cos 2a, sin 2a), the moving plate's direction (eq. 3)."""
    s1, c1, s2, c2 = np.sin(alpha), np.cos(alpha), np.sin(2 * alpha), np.cos(2 * alpha)
    return -h2 * s1 - h3 * s2, h1 + h2 * c1 + h3 * c2, c2, s2


def rho(h1: Any, h2: Any, h3: Any, l1: Any, l2: Any, alpha: Any, loop: int = 1) -> FloatArray:
    """Cable length rho_loop(alpha) = ||a_i - d_i|| (eq. 6), broadcasting.

    Computed from the points, not as sqrt(rho^2): where the cable length is
    near zero the square root would turn the rounding of rho^2 (about 1e-16)
    into an error of 1e-8.
    """
    if loop not in (1, 2):
        raise ValueError(f"loop must be 1 or 2, got {loop!r}")
    # loop 2 is loop 1 mirrored: rho2(alpha) = rho1(-alpha)
    xd, yd, c2, s2 = _platform(h1, h2, h3, alpha if loop == 1 else -np.asarray(alpha))
    return np.asarray(np.hypot(xd - l2 * c2 + l1, yd - l2 * s2))


def drho(h1: Any, h2: Any, h3: Any, l1: Any, l2: Any, alpha: Any, loop: int = 1) -> FloatArray:
    """d rho_loop / d alpha = (d rho^2/d alpha) / (2 rho); infinite where rho = 0."""
    g1 = rho_squared(h1, h2, h3, l1, l2, alpha, loop, order=1)
    r = rho(h1, h2, h3, l1, l2, alpha, loop)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(g1 / (2 * r))


def home_length(h1: Any, h2: Any, h3: Any, l1: Any, l2: Any) -> Any:
    """rho1 = rho2 at the home pose alpha = 0: sqrt((l1-l2)^2 + (h1+h2+h3)^2)."""
    return np.hypot(l1 - l2, h1 + h2 + h3)


def points(h1: Any, h2: Any, h3: Any, l1: Any, l2: Any, alpha: Any) -> dict[str, FloatArray]:
    """Every named point of the segment for the joint angle alpha (eqs. 2-5).

    Returns a dict name -> array of shape ``broadcast_shape + (2,)``.
    The moving plate d1d2 is centred on d0 and turned by 2*alpha.
    """
    h1, h2, h3, l1, l2, a = np.broadcast_arrays(*(np.asarray(v, float)
                                                  for v in (h1, h2, h3, l1, l2, alpha)))
    zero = np.zeros_like(a)
    xd, yd, c2, s2 = _platform(h1, h2, h3, a)           # eq. (3), d0
    pts = {
        "a0": (zero, zero),
        "a1": (-l1, zero),                              # eq. (2)
        "a2": (l1, zero),
        "b0": (zero, h1),
        "c0": (-h2 * np.sin(a), h1 + h2 * np.cos(a)),
        "d0": (xd, yd),
        "d1": (xd - l2 * c2, yd - l2 * s2),             # eq. (4)
        "d2": (xd + l2 * c2, yd + l2 * s2),             # eq. (5)
    }
    return {k: np.stack(np.broadcast_arrays(x, y), axis=-1) for k, (x, y) in pts.items()}


@dataclass(frozen=True)
class DirectSolution:
    """One pose alpha that gives the requested cable length.

    ``multiplicity`` is the exact multiplicity of the root for the given
    (rational) input; ``singular`` is True when the pose is a double solution,
    i.e. d(rho^2)/d alpha vanishes there: the pose is a singularity of that loop.
    ``interval`` is a certified enclosure of alpha.
    """

    alpha: float
    multiplicity: int
    singular: bool
    interval: tuple[float, float]


@dataclass(frozen=True)
class Segment:
    """An immutable segment design (h1, h2, h3, l1, l2), validated when made.

    Each parameter is a real number (not text, not a bool) under
    :func:`check_design`'s rule (finite; h >= 0, l > 0) and the range policy of
    :func:`check_range` (the largest length in [1e-50, 1e50], every nonzero
    length at least 1e-13 x the largest); a ``ValueError`` names the first
    parameter that is not. The methods are thin wrappers over the module's
    functions; they take alpha as a scalar or a numpy array, finite with
    |alpha| <= :data:`MAX_ANGLE`.
    """

    h1: float
    h2: float
    h3: float
    l1: float
    l2: float

    def __post_init__(self) -> None:
        values = [real_number(name, getattr(self, name)) for name in PARAMETERS]
        check_design(*values)
        check_range(*values)
        for name, v in zip(PARAMETERS, values, strict=True):
            object.__setattr__(self, name, v)

    @property
    def params(self) -> tuple[float, float, float, float, float]:
        """(h1, h2, h3, l1, l2)."""
        return (self.h1, self.h2, self.h3, self.l1, self.l2)

    @property
    def taper(self) -> float:
        """lambda = l2 / l1 (section 5)."""
        return self.l2 / self.l1

    @property
    def largest(self) -> float:
        """The largest of the five lengths (the design's scale)."""
        return max(self.params)

    def scaled(self, factor: float) -> Segment:
        """The same design with every length multiplied by ``factor``."""
        f = real_number("scale factor", factor)
        if not (math.isfinite(f) and f > 0):
            raise ValueError(f"scale factor must be finite and > 0, got {factor!r}")
        return Segment(*(f * v for v in self.params))

    def points(self, alpha: ArrayLike) -> dict[str, FloatArray]:
        """Named points for alpha (eqs. 2-5)."""
        check_angle(alpha)
        return points(*self.params, alpha)

    def rho(self, alpha: ArrayLike, loop: int = 1) -> FloatArray:
        """Cable length rho_loop(alpha) (eqs. 6-8)."""
        check_angle(alpha)
        return rho(*self.params, alpha, loop)

    def drho(self, alpha: ArrayLike, loop: int = 1) -> FloatArray:
        """d rho_loop / d alpha."""
        check_angle(alpha)
        return drho(*self.params, alpha, loop)

    def rho_squared(self, alpha: ArrayLike, loop: int = 1, order: int = 0) -> FloatArray:
        """rho_loop^2 or its alpha-derivatives; order 1 is eq. (9) for loop 1."""
        check_angle(alpha)
        return rho_squared(*self.params, alpha, loop, order)

    @property
    def home_length(self) -> float:
        """Cable length at the home pose (both loops)."""
        return float(home_length(*self.params))

    def direct(self, length: float, loop: int = 1) -> list[DirectSolution]:
        """Every alpha in (-pi, pi] with rho_loop(alpha) = length (direct kinematics).

        rho^2 - length^2 is a trigonometric polynomial of degree 2, a quartic
        in tan(alpha/2); its real roots are isolated exactly on the rational
        value of the inputs. An empty list means the length is unreachable.

        The length obeys the design's range policy: 0, or at least
        :data:`MIN_LENGTH_RATIO` x the largest length (a shorter one is 0 for
        this design, and its near-double roots would cost FLINT minutes). A
        length beyond h1 + h2 + h3 + l1 + l2 (the most the cable can span, by
        the triangle inequality) is unreachable without isolating anything.
        """
        length = real_number("cable length", length)
        if not math.isfinite(length) or length < 0:
            raise ValueError(f"cable length must be finite and >= 0, got {length!r}")
        if 0 < length < MIN_LENGTH_RATIO * self.largest:
            raise ValueError(f"cable length {length!r} is too small beside the design's "
                             f"largest length {self.largest!r}: give 0 or at least "
                             f"{MIN_LENGTH_RATIO:g} x it")
        if length > 2 * sum(self.params):
            return []
        K, P, Q, R, S = loop_coefficients(*certified.exact(self.params), loop=loop)
        L = certified.exact((length,))[0]
        roots = certified.circle_roots((K - L * L, P, Q, R, S))
        return [DirectSolution(r.midpoint, r.multiplicity, r.multiplicity >= 2, r.bounds)
                for r in roots]
