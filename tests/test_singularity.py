"""Singularities (section 3): fast kernel vs certified isolation vs closed forms."""

import math

import mpmath
import numpy as np
import pytest
import sympy as sp
from hypothesis import given

from strategies import designs
from tenstack.analysis.singularity import (
    closed_form_alpha,
    exact_singularities,
    singularities,
    singularity_coefficients,
)
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.model.segment import Segment, rho_squared_coefficients
from tenstack.roots import certified

h1, h2, h3, l1, l2, a = sp.symbols("h1 h2 h3 l1 l2 alpha", real=True)
C, S = sp.cos(a), sp.sin(a)
# Eq. (9) as printed in the paper.
PAPER_EQ9 = (-8 * h3**2 * C**3 * S + 8 * h3**2 * C * S - 8 * l2**2 * C**3 * S
              + 8 * l2**2 * C * S - 4 * h3 * S * C**2 * h2 - 4 * h3 * S**3 * h2
              - 4 * h3 * C**2 * l1 + 4 * h3 * S**2 * l1 - 4 * l2 * C**2 * h1 + 4 * l2 * S**2 * h1
              - 8 * h3**2 * S**3 * C - 2 * h2 * C * l2 - 2 * h2 * C * l1 + 8 * l2 * C * l1 * S
              - 8 * l2**2 * S**3 * C - 8 * h3 * C * h1 * S - 2 * h2 * S * h1 + 2 * h2 * S * h3)


def test_eq9_is_exactly_the_derivative_of_rho1_squared():
    K, P, Q, R, S_ = rho_squared_coefficients(h1, h2, h3, l1, l2)
    rho1_sq = K + P * C + Q * S + R * sp.cos(2 * a) + S_ * sp.sin(2 * a)
    d_rho2 = sp.diff(rho1_sq, a)
    assert sp.simplify(sp.expand_trig(PAPER_EQ9 - d_rho2)) == 0
    k0, a1, b1, a2, b2 = singularity_coefficients(h1, h2, h3, l1, l2)
    ours = k0 + a1 * C + b1 * S + a2 * sp.cos(2 * a) + b2 * sp.sin(2 * a)
    assert sp.simplify(sp.expand_trig(PAPER_EQ9 - ours)) == 0


def test_half_angle_quartic_leading_coefficient_is_value_at_pi():
    k0, a1, b1, a2, b2 = sp.symbols("k0 a1 b1 a2 b2")
    t = sp.Symbol("t")
    c = certified.half_angle_quartic(k0, a1, b1, a2, b2)
    g = lambda x: k0 + a1 * sp.cos(x) + b1 * sp.sin(x) + a2 * sp.cos(2 * x) + b2 * sp.sin(2 * x)  # noqa: E731
    assert sp.simplify(c[4] - g(sp.pi)) == 0
    quartic = sum(ci * t**i for i, ci in enumerate(c))
    assert sp.simplify(quartic - sp.expand((1 + t**2) ** 2 * g(2 * sp.atan(t)).rewrite(sp.tan)
                                           .subs(sp.tan(sp.atan(t)), t))) == 0


def test_paper_example_h_l_equal_one():
    seg = Segment(1, 1, 1, 1, 1)
    s = singularities(seg)
    paper = [-sp.pi / 4, 3 * sp.pi / 4,
             sp.atan((sp.Rational(1, 4) + sp.sqrt(7) / 4) / (-sp.Rational(1, 4) + sp.sqrt(7) / 4)),
             sp.atan((sp.Rational(1, 4) - sp.sqrt(7) / 4) / (-sp.Rational(1, 4) - sp.sqrt(7) / 4))
             - sp.pi]
    paper_sorted = sorted(paper, key=float)
    assert len(s.loop1) == 4
    for got, want, (lo, hi) in zip(s.loop1, paper_sorted, s.loop1_intervals, strict=True):
        assert lo <= float(want) <= hi
        assert got == pytest.approx(float(want), abs=1e-15)
    exact = exact_singularities(seg)
    for e, want in zip(exact, paper_sorted, strict=True):
        assert sp.N(e.expr - want, 50) == 0 or abs(sp.N(e.expr - want, 50)) < 1e-45
    assert s.alpha_sing == pytest.approx(math.pi / 4, abs=1e-15)
    assert float(alpha_sing(1, 1, 1, 1, 1)) == pytest.approx(math.pi / 4, abs=1e-15)


def test_triple_root_is_exactly_half_pi():
    s = singularities(Segment(0, 2, 0, 1, 1))
    assert s.alpha_sing == math.pi / 2
    assert 3 in s.loop1_multiplicity
    assert float(alpha_sing(0, 2, 0, 1, 1)) == math.pi / 2
    [e] = [e for e in exact_singularities(Segment(0, 2, 0, 1, 1)) if e.multiplicity == 3]
    assert e.expr == sp.pi / 2


def test_all_links_zero_is_singular_at_home():
    # eq. (9) is then 4 l1 l2 sin 2a: not identically zero, singular at alpha = 0.
    s = singularities(Segment(0, 0, 0, 1, 2))
    assert s.alpha_sing == 0.0
    assert list(s.loop1) == pytest.approx([-math.pi / 2, 0, math.pi / 2, math.pi])
    assert float(alpha_sing(0, 0, 0, 1, 2)) == 0.0


def test_identically_zero_polynomial_is_an_error():
    with pytest.raises(certified.DegenerateError, match="identically"):
        certified.circle_roots((0, 0, 0, 0, 0))


def test_root_at_pi_when_leading_coefficient_vanishes():
    # c4 = D - B = 0  <=>  h2 = 2 (h3 l1 + h1 l2) / (l1 + l2)
    seg = Segment(0.5, 2 * (0.5 * 1 + 0.5 * 0.5) / 1.5, 0.5, 1.0, 0.5)
    s = singularities(seg)
    assert s.loop1[-1] == math.pi and s.loop2[-1] == math.pi
    assert float(alpha_sing(*seg.params)) == pytest.approx(s.alpha_sing, abs=1e-12)


@given(designs())
def test_loop2_is_minus_loop1_and_alpha_sing_at_most_half_pi(d):
    s = singularities(Segment(*d))
    minus = sorted(math.pi if x == math.pi else -x for x in s.loop1)
    assert list(s.loop2) == pytest.approx(minus, abs=0)
    assert 0 <= s.alpha_sing <= math.pi / 2
    assert s.alpha_sing == min(abs(x) for x in s.loop1 + s.loop2)


@given(designs())
def test_eq9_vanishes_at_singular_angles(d):
    s = singularities(Segment(*d))
    with mpmath.workdps(40):
        k0, a1, b1, a2, b2 = (mpmath.mpf(v)
                              for v in singularity_coefficients(*map(mpmath.mpf, d)))

        def g(x):
            x = mpmath.mpf(x)
            return (k0 + a1 * mpmath.cos(x) + b1 * mpmath.sin(x) + a2 * mpmath.cos(2 * x)
                    + b2 * mpmath.sin(2 * x))

        for x, (lo, hi), m in zip(s.loop1, s.loop1_intervals, s.loop1_multiplicity,
                                  strict=True):
            assert abs(g(x)) <= 1e-12 * sum(d) ** 2
            if m % 2 == 1 and lo < hi and hi < math.pi:  # odd root: a sign change across it
                assert g(lo) * g(hi) <= 0


def _check_fast(designs_array: np.ndarray) -> float:
    fast = alpha_sing(*designs_array.T)
    worst = 0.0
    for d, f in zip(designs_array, fast, strict=True):
        s = singularities(Segment(*d))
        lo, hi = s.alpha_sing_interval
        err = max(lo - f, f - hi, 0.0)
        worst = max(worst, err)
    return worst


def test_fast_matches_certified_on_random_paper_designs():
    rng = np.random.default_rng(20261214)
    n = 3000
    lam = rng.uniform(1 / 20, 1, n)
    l1v = rng.uniform(1e-3, 4.5, n)
    hh = rng.uniform(0, 1, n)
    d = np.column_stack([hh, rng.uniform(0, 2, n), hh, l1v, lam * l1v])
    assert _check_fast(d) <= 1e-9
    # unlinked h3, wider ranges
    d2 = rng.uniform([0, 0, 0, 1e-3, 1e-3], [3, 3, 3, 5, 5], size=(n, 5))
    assert _check_fast(d2) <= 1e-9


def _trig(c, x, order=0):
    """A degree-2 trig polynomial (k0, a1, b1, a2, b2) or its derivative, at x."""
    k0, a1, b1, a2, b2 = c
    if order == 0:
        return k0 + a1 * np.cos(x) + b1 * np.sin(x) + a2 * np.cos(2 * x) + b2 * np.sin(2 * x)
    return -a1 * np.sin(x) + b1 * np.cos(x) - 2 * a2 * np.sin(2 * x) + 2 * b2 * np.cos(2 * x)


def _tangency_designs() -> list[tuple[float, float, float, float, float]]:
    """Designs whose eq. (9) has (nearly) a double root.

    Eq. (9) is affine in h2: h2 u(a) + v(a), with u and v read off the library's
    coefficients. A double root needs h2 = -v/u and w = v'u - vu' = 0.
    """
    from scipy.optimize import brentq

    out = []
    rng = np.random.default_rng(7)
    grid = np.linspace(-1.5, 1.5, 3001)
    for _ in range(600):
        x1, y1, y2 = rng.uniform(0.05, 1.5, 3)
        x3 = rng.uniform(0.0, 0.2)
        v = np.array(singularity_coefficients(x1, 0.0, x3, y1, y2))
        u = np.array(singularity_coefficients(x1, 1.0, x3, y1, y2)) - v

        def w(x, u=u, v=v):
            return _trig(v, x, 1) * _trig(u, x) - _trig(v, x) * _trig(u, x, 1)

        sign = np.sign(w(grid))
        for i in np.flatnonzero(sign[:-1] * sign[1:] < 0):
            t0 = brentq(w, grid[i], grid[i + 1], xtol=1e-15)
            hstar = -_trig(v, t0) / _trig(u, t0)
            if 0 < hstar < 4:
                for rel in (0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3):
                    out.append((x1, hstar * (1 + rel), x3, y1, y2))
    return out


def test_fast_matches_certified_on_near_double_roots():
    d = np.array(_tangency_designs())
    assert len(d) >= 100
    assert _check_fast(d) <= 1e-9


def test_fast_matches_certified_near_the_triple_root():
    rows = []
    for lam in (0.05, 0.3, 0.5, 1.0):
        for l1v in (0.1, 1.0, 4.4):
            thr = 4 * lam * l1v / (1 + lam)
            for rel in (0, 1e-16, -1e-16, 1e-13, -1e-13, 1e-10, -1e-10, 1e-7, -1e-7, 1e-4, -1e-4):
                rows.append((0.0, thr * (1 + rel), 0.0, l1v, lam * l1v))
                rows.append((1e-9, thr * (1 + rel), 1e-9, l1v, lam * l1v))
    d = np.array(rows)
    assert _check_fast(d) <= 1e-9
    # and the closed form of the h1 = h3 = 0 family agrees
    for row in d[::2]:
        assert float(alpha_sing(*row)) == pytest.approx(closed_form_alpha(*row), abs=2e-8)


def test_fast_matches_certified_on_tiny_and_zero_leading_coefficient():
    rows = []
    rng = np.random.default_rng(3)
    for _ in range(50):
        x1, x3, y1, y2 = rng.uniform(0.05, 1.5, 4)
        hz = 2 * (x3 * y1 + x1 * y2) / (y1 + y2)
        for rel in (0, 1e-14, -1e-14, 1e-8, -1e-8):
            rows.append((x1, hz * (1 + rel), x3, y1, y2))
    assert _check_fast(np.array(rows)) <= 1e-9


@pytest.mark.parametrize("scale", [1e-8, 1e-3, 1e3, 1e8])
def test_scale_invariance_small_and_large_designs(scale):
    rng = np.random.default_rng(11)
    d = rng.uniform([0, 0, 0, 0.01, 0.01], [1, 2, 1, 4.5, 4.5], size=(300, 5))
    base = alpha_sing(*d.T)
    scaled = alpha_sing(*(d * scale).T)
    np.testing.assert_allclose(scaled, base, atol=1e-12, rtol=0)
    assert _check_fast(d[:50] * scale) <= 1e-9


def test_alpha_sing_broadcasts_and_validates():
    out = alpha_sing(0.0, np.linspace(0, 2, 5)[:, None], 0.0, 1.0, np.array([0.5, 1.0]))
    assert out.shape == (5, 2)
    with pytest.raises(ValueError, match="l2"):
        alpha_sing(0.0, 1.0, 0.0, 1.0, np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="h2"):
        alpha_sing(0.0, np.nan, 0.0, 1.0, 1.0)
    assert alpha_sing(np.array([]), 1.0, 1.0, 1.0, 1.0).shape == (0,)


def test_certified_precision_is_scoped_even_on_error(monkeypatch):
    import flint

    before = flint.ctx.prec
    coeffs = singularity_coefficients(*certified.exact((1, 1, 1, 1, 1)))
    seen = []

    def outward(x):
        seen.append(flint.ctx.prec)
        raise RuntimeError("inside the certified block")

    monkeypatch.setattr(certified, "_outward", outward)
    with pytest.raises(RuntimeError):
        certified.circle_roots(coeffs)
    assert seen == [certified.CERTIFIED_PREC]
    assert flint.ctx.prec == before


def test_certified_roots_from_many_threads_are_the_serial_ones():
    import sys
    import threading

    import flint

    rng = np.random.default_rng(5)
    segs = [Segment(*row) for row in rng.uniform(0.1, 2.0, (200, 5))]
    serial = [singularities(s) for s in segs]
    got = [None] * len(segs)

    def work(k):
        for i in range(k, len(segs), 4):
            got[i] = singularities(segs[i])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    switch = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # let the threads interleave inside the certified block
    try:
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    finally:
        sys.setswitchinterval(switch)
    assert got == serial
    assert flint.ctx.prec == 53
