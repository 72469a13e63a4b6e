"""Spring energy and stability of one segment (paper, section 4).

Two springs of stiffness k1, k2 act along a1d1 and a2d2 with free length l0,
by default 40 % of the home length (the paper's choice). Eq. (11):

    E(alpha) = 1/2 (k1 (rho1 - l0)^2 + k2 (rho2 - l0)^2).

Written with g_i = rho_i^2 (a trigonometric polynomial, see
:mod:`tenstack.model.segment`), E = 1/2 sum k_i (g_i - 2 l0 sqrt(g_i) + l0^2), so

    E'  = 1/2 sum k_i g_i' (1 - l0 / rho_i),
    E'' = 1/2 sum k_i [g_i'' (1 - l0 / rho_i) + l0 g_i'^2 / (2 rho_i^3)],

and the paper's total energy E_t = int_{-a_s}^{a_s} E d alpha has the closed
part int g_i = 2 a K + 2 P sin a + R sin 2a; only int rho needs quadrature.
Inside (-alpha_sing, alpha_sing) neither g_i has a critical point (those are
the singular angles), so rho_i is monotone there and any kink-like minimum of
rho sits at an end of the interval; adaptive Gauss-Kronrod (QUADPACK) with
extrapolation handles it.

The spring law (:data:`tenstack.model.springs.SPRING_LAWS`) is the springs'
``law``: ``linear`` is eq. (11) as written (a spring shorter than l0 pushes);
``tension-only`` drops a spring's term where rho_i < l0 (slack: no force, no
energy). Where taut the closed forms above hold; where slack the spring adds
0 to E, E' and E''. E' is continuous at the kink rho_i = l0 (its factor
rho_i - l0 vanishes), E'' jumps there: :func:`energy` gives the slack side's
value at the kink itself, :func:`home_stability` both one-sided values. E_t
is split at the kinks -- the poses where rho_i = l0, found exactly by the
direct kinematics (:meth:`tenstack.model.segment.Segment.direct`, certified)
-- and summed over the taut pieces: int rho_i^2 in closed form, int rho_i by
QUADPACK, smooth inside each piece.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.analysis.singularity import singularities
from tenstack.model.segment import Segment, home_length, loop_coefficients, rho, rho_squared
from tenstack.model.springs import PAPER_FREE_LENGTH_RATIO, Springs

HomeStability = Literal["stable", "unstable", "neutral"]


def energy(segment: Segment, springs: Springs, alpha: ArrayLike, order: int = 0,
           l0: float | None = None) -> NDArray[np.float64]:
    """E(alpha) (eq. 11) or its first or second derivative, in closed form.

    Under the ``tension-only`` law a spring adds nothing where rho_i <= l0.
    """
    if order not in (0, 1, 2):
        raise ValueError("order must be 0, 1 or 2")
    l0 = springs.l0(segment) if l0 is None else l0
    total = np.zeros(np.shape(alpha))
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, loop in ((springs.k1, 1), (springs.k2, 2)):
            r = rho(*segment.params, alpha, loop)
            if order == 0:
                term = 0.5 * k * (r - l0) ** 2
            else:
                g1 = rho_squared(*segment.params, alpha, loop, order=1)
                if order == 1:
                    term = 0.5 * k * g1 * (1 - l0 / r)
                else:
                    g2 = rho_squared(*segment.params, alpha, loop, order=2)
                    term = 0.5 * k * (g2 * (1 - l0 / r) + l0 * g1**2 / (2 * r**3))
            if springs.law == "tension-only":
                term = np.where(r > l0, term, 0.0)
            total = total + term
    return total


def closed_integral_rho_squared(home_sq: float, P: float, R: float, a: float, sin_a: float,
                                sin_2a: float) -> float:
    """int_{-a}^{a} rho^2 d alpha = 2aK + 2P sin a + R sin 2a (the sine terms are odd).

    Written around alpha = 0 as 2a rho_home^2 + 2P (sin a - a) + R (sin 2a - 2a),
    since K + P + R = rho_home^2: for small a the three terms of the first form
    cancel to a^3 and lose every digit. sin x - x comes from its series where
    |x| < 1/2. Plain scalar math, so numba can jit it; the sines are passed in
    so a batch kernel can get them without libm calls.
    """
    total = 2.0 * a * home_sq
    for coef, x, sin_x in ((2.0 * P, a, sin_a), (R, 2.0 * a, sin_2a)):
        if abs(x) >= 0.5:
            total += coef * (sin_x - x)
            continue
        x2 = x * x
        term = -x * x2 / 6.0
        series = term
        for n in range(2, 11):  # x^21/21! < 1e-19 |x|^3 for |x| < 1/2
            term *= -x2 / ((2 * n) * (2 * n + 1))
            series += term
        total += coef * series
    return total


def integral_rho_squared(segment: Segment, a: float, loop: int = 1) -> float:
    """int_{-a}^{a} rho_loop^2 d alpha, closed form (the sine terms are odd)."""
    _K, P, _Q, R, _S = loop_coefficients(*segment.params, loop=loop)
    home_sq = segment.home_length ** 2
    return float(closed_integral_rho_squared(home_sq, P, R, a, math.sin(a), math.sin(2 * a)))


def integral_rho(segment: Segment, a: float) -> float:
    """int_{-a}^{a} rho_1 d alpha (= the same for rho_2), adaptive quadrature."""
    return _quad_rho(segment, -a, a)


def _quad_rho(segment: Segment, u: float, v: float) -> float:
    """int_u^v rho_1 d alpha, adaptive quadrature (QUADPACK)."""
    if u == v:
        return 0.0
    from scipy import integrate  # imported here: scipy costs 0.4 s at start-up

    h = segment.params
    value, _err = integrate.quad(lambda x: float(rho(*h, x)), u, v,
                                 epsabs=0.0, epsrel=1e-13, limit=400)
    return float(value)


def _rho_squared_between(segment: Segment, u: float, v: float) -> float:
    """int_u^v rho_1^2 d alpha in closed form (the antiderivative of eq. 7)."""
    K, P, Q, R, S = loop_coefficients(*segment.params, loop=1)
    return float(K * (v - u) + P * (math.sin(v) - math.sin(u)) - Q * (math.cos(v) - math.cos(u))
            + 0.5 * R * (math.sin(2 * v) - math.sin(2 * u))
            - 0.5 * S * (math.cos(2 * v) - math.cos(2 * u)))


def _pieces(segment: Segment, l0: float, u: float, v: float, loop: int
            ) -> list[tuple[float, float, bool]]:
    """[u, v] cut at the poses where rho_loop = l0: (start, end, taut) per piece.

    The cuts come from the direct kinematics (certified); a piece is taut
    where rho_loop > l0 at its midpoint; neighbours alike (a tangency) merge.
    """
    cuts = sorted({s.alpha for s in segment.direct(l0, loop) if u < s.alpha < v})
    ends = [u, *cuts, v]
    out: list[tuple[float, float, bool]] = []
    for a, b in itertools.pairwise(ends):
        taut = float(rho(*segment.params, 0.5 * (a + b), loop)) > l0
        if out and out[-1][2] == taut:
            out[-1] = (out[-1][0], b, taut)
        else:
            out.append((a, b, taut))
    return out


def taut_pieces(segment: Segment, l0: float, u: float, v: float, loop: int = 1
                ) -> tuple[tuple[float, float], ...]:
    """The pieces of [u, v] where rho_loop >= l0 (the spring pulls)."""
    return tuple((a, b) for a, b, taut in _pieces(segment, l0, u, v, loop) if taut and b > a)


@dataclass(frozen=True)
class Slack:
    """Where each spring is shorter than its free length, for |alpha| <= ``limit``.

    ``spring1``/``spring2`` are the intervals of alpha (radians, sorted) where
    rho_1 < l0 or rho_2 < l0: slack under the ``tension-only`` law, pushing
    (in compression) under the paper's ``linear`` one.
    """

    limit: float
    spring1: tuple[tuple[float, float], ...]
    spring2: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict[str, object]:
        return {"limit": self.limit, "spring1": [list(i) for i in self.spring1],
                "spring2": [list(i) for i in self.spring2]}


def slack(segment: Segment, springs: Springs, limit: float) -> Slack:
    """:class:`Slack` of the springs on [-limit, limit] (e.g. the usable range)."""
    l0 = springs.l0(segment)
    if limit <= 0:
        return Slack(limit, (), ())
    s1, s2 = (tuple((a, b) for a, b, taut in _pieces(segment, l0, -limit, limit, loop)
                    if not taut and b > a) for loop in (1, 2))
    return Slack(limit, s1, s2)


def total_energy(segment: Segment, springs: Springs, alpha_sing: float | None = None) -> float:
    """E_t = int_{-alpha_sing}^{alpha_sing} E d alpha (section 4), for the springs' law."""
    a = singularities(segment).alpha_sing if alpha_sing is None else alpha_sing
    l0 = springs.l0(segment)
    if springs.law == "tension-only":
        pieces = taut_pieces(segment, l0, -a, a) if a > 0 else ()
        if pieces != ((-a, a),):
            # rho2(alpha) = rho1(-alpha): spring 2's taut set is spring 1's mirrored,
            # with the same integral, so E_t = (k1 + k2)/2 int_taut1 (rho1 - l0)^2
            return 0.5 * (springs.k1 + springs.k2) * sum(
                _rho_squared_between(segment, u, v) - 2 * l0 * _quad_rho(segment, u, v)
                + (v - u) * l0 * l0 for u, v in pieces)
    irho = integral_rho(segment, a) if l0 != 0 else 0.0
    total = 0.0
    for k, loop in ((springs.k1, 1), (springs.k2, 2)):
        total += 0.5 * k * (integral_rho_squared(segment, a, loop) - 2 * l0 * irho
                            + 2 * a * l0 * l0)
    return total


def _scale(segment: Segment, springs: Springs) -> float:
    size = sum(segment.params)
    return (springs.k1 + springs.k2) * size * size


def home_stability(segment: Segment, springs: Springs) -> tuple[HomeStability, float]:
    """Classify alpha = 0 by the sign of E''(0) (second-order test).

    'neutral' means |E''(0)| is within rounding (1e-12 of k size^2) of zero:
    the second-order test cannot decide and higher orders are not examined.
    Under the ``tension-only`` law with the springs at their free length at
    home (l0 = home length) E'' jumps at alpha = 0: each spring is taut on the
    side where it lengthens, adding k_i rho_i'(0)^2 there; the smaller
    one-sided value is returned and classified. With l0 above the home length
    both springs are slack near home: E = 0 there, 'neutral'.
    """
    d2 = float(energy(segment, springs, 0.0, order=2))
    home = segment.home_length
    l0 = springs.l0(segment)
    if springs.law == "tension-only" and l0 == home:
        slopes = [float(segment.drho(0.0, loop)) for loop in (1, 2)]
        sides = [sum((k * d * d for k, d in zip((springs.k1, springs.k2), slopes, strict=True)
                      if sign * d > 0), 0.0) for sign in (1.0, -1.0)]
        d2 = min(sides)
    tol = 1e-12 * _scale(segment, springs)
    if d2 > tol:
        return "stable", d2
    if d2 < -tol:
        return "unstable", d2
    return "neutral", d2


def rises_to_singularity(segment: Segment, springs: Springs, alpha_sing: float,
                         samples: int = 512) -> bool:
    """Does E rise strictly from alpha = 0 to +alpha_sing and to -alpha_sing?

    Checks sign(alpha) E'(alpha) > 0 on a dense grid of each half-interval,
    then refines the smallest value of E'(alpha)/alpha with a bounded local
    minimisation, around the smallest sample and in the last cell up to
    alpha_sing, so a dip narrower than the grid is still found near its
    sampled neighbourhood or at the singular end. Not a proof; the tests
    compare it with brute force.
    """
    if alpha_sing <= 0:
        return False
    from scipy import optimize

    for sign in (1.0, -1.0):
        # Open interval: at the singular end one cable's term of E' vanishes
        # (its d rho^2/d alpha = 0) or is undefined (a cable of length 0), and
        # strict rise on [0, a] only needs E' > 0 inside.
        x = sign * alpha_sing * (np.arange(1, samples + 1) / (samples + 1))
        slope = sign * energy(segment, springs, x, order=1) / np.abs(x)
        if not np.all(slope > 0):
            return False
        # the smallest sample's neighbourhood, and the last cell up to alpha_sing:
        # there only one cable's rho^2 is stationary, so E' may turn negative
        # just before the end (E falls into the singular pose), after the grid
        for i in sorted({int(np.argmin(slope)), samples - 1}):
            lo = abs(x[i - 1]) if i > 0 else 0.0
            hi = abs(x[i + 1]) if i + 1 < samples else alpha_sing
            res = optimize.minimize_scalar(
                lambda u, s=sign: float(s * energy(segment, springs, s * u, order=1)) / u,
                bounds=(max(lo, 1e-300), hi), method="bounded",
                options={"xatol": 1e-12 * alpha_sing})
            if res.fun <= 0:
                return False
    return True


@dataclass(frozen=True)
class EnergyReport:
    """Stability of one segment (section 4). Angles in radians.

    ``E_sing`` is E(+alpha_sing), ``E_sing_minus`` is E(-alpha_sing) (equal
    when k1 = k2). ``home_is_equilibrium`` is False when E'(0) != 0, which
    happens only for k1 != k2: the classification of ``home`` is then that of
    the curvature alone.
    """

    alpha_sing: float
    home: HomeStability
    stable_up_to_singularity: bool
    E_home: float
    E_sing: float
    E_sing_minus: float
    total_energy: float
    free_length: float
    E_second_derivative_home: float
    home_is_equilibrium: bool

    def to_dict(self) -> dict[str, object]:
        return dict(self.__dict__)


def energy_report(segment: Segment, springs: Springs | None = None) -> EnergyReport:
    """Everything the paper asks of a segment's energy, in one call."""
    springs = Springs() if springs is None else springs
    a = singularities(segment).alpha_sing
    home, d2 = home_stability(segment, springs)
    d1 = float(energy(segment, springs, 0.0, order=1))
    ends = energy(segment, springs, np.array([0.0, a, -a]))
    return EnergyReport(
        alpha_sing=a,
        home=home,
        stable_up_to_singularity=rises_to_singularity(segment, springs, a),
        E_home=float(ends[0]),
        E_sing=float(ends[1]),
        E_sing_minus=float(ends[2]),
        total_energy=total_energy(segment, springs, a),
        free_length=springs.l0(segment),
        E_second_derivative_home=d2,
        home_is_equilibrium=abs(d1) <= 1e-12 * _scale(segment, springs),
    )


__all__ = [
    "PAPER_FREE_LENGTH_RATIO",
    "EnergyReport",
    "Slack",
    "Springs",
    "energy",
    "energy_report",
    "home_length",
    "home_stability",
    "integral_rho",
    "integral_rho_squared",
    "rises_to_singularity",
    "slack",
    "taut_pieces",
    "total_energy",
]
