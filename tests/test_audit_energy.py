"""Energy verdicts (section 4) at their edges, against exact routes written here.

The springs' free length l0 enters E''(0) linearly, so for a design there is
one l0* where the second-order test at home cannot decide. sympy finds it
exactly from the points (eqs. 2-6), not from the library's closed forms:
just above and below it the verdict must flip, and exactly at it it must be
'neutral'. Just on the unstable side of l0* the energy falls from home only
within a sliver narrower than the sampling grid of ``rises_to_singularity``,
which only its refinement step can see.
"""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
import pytest
import sympy as sp

from tenstack.analysis.energy import energy, energy_report, home_stability, rises_to_singularity
from tenstack.analysis.singularity import singularities
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

ALPHA, L0 = sp.symbols("alpha l0", real=True)


def sympy_rho(d, sign):
    """|a_j d_j| from the points of eqs. (2)-(6); loop 2 is loop 1 at -alpha."""
    h1, h2, h3, l1, l2 = d
    a = sign * ALPHA
    xd = -h2 * sp.sin(a) - h3 * sp.sin(2 * a)
    yd = h1 + h2 * sp.cos(a) + h3 * sp.cos(2 * a)
    return sp.sqrt((xd - l2 * sp.cos(2 * a) + l1) ** 2 + (yd - l2 * sp.sin(2 * a)) ** 2)


@functools.cache
def neutral_free_length(d, k1, k2):
    """(l0*, dE''(0)/dl0): the free length where E''(0) = 0, exactly, and the slope there."""
    E = (k1 * (sympy_rho(d, 1) - L0) ** 2 + k2 * (sympy_rho(d, -1) - L0) ** 2) / 2
    d2 = sp.diff(E, ALPHA, 2).subs(ALPHA, 0)
    (root,) = [r for r in sp.solve(sp.Eq(d2, 0), L0) if r >= 0]
    return root, sp.diff(d2, L0)


R = sp.Rational
# (design, k1, k2): E''(0) grows with l0 for the first two, falls for the last
CASES = [((1, 1, 1, 1, R(1, 2)), 1, 1), ((1, 2, 1, 1, R(1, 2)), 1, 2),
         ((0, 1, 0, 2, 1), 2, 1)]


@pytest.mark.parametrize("d, k1, k2", CASES)
def test_home_stability_has_a_neutral_band_of_rounding_width(d, k1, k2):
    root, slope = neutral_free_length(d, k1, k2)
    seg = Segment(*map(float, d))
    scale = (k1 + k2) * sum(map(float, d)) ** 2
    assert home_stability(seg, Springs(k1, k2, free_length=float(root)))[0] == "neutral"
    # E''(0) = slope x (l0 - l0*): from 1e-6 of scale (far outside rounding, and far
    # inside a careless tolerance) down to 10x the documented 1e-12 of scale
    for size in (1e-6 * scale, 1e-8 * scale, 1e-11 * scale):
        for side in (1.0, -1.0):
            l0 = root + R(side * size) / slope
            verdict, d2 = home_stability(seg, Springs(k1, k2, free_length=float(l0)))
            assert verdict == ("stable" if side > 0 else "unstable"), (size, side, d2)
            assert d2 == pytest.approx(side * size, rel=1e-2)
    # inside the band: 1/10 of the tolerance either way is 'neutral'
    for side in (1.0, -1.0):
        l0 = root + R(side * 1e-13 * scale) / slope
        assert home_stability(seg, Springs(k1, k2, free_length=float(l0)))[0] == "neutral"


def _mp_energy(d, k1, k2, l0, x):
    """E(x) of eq. (11) at 50 digits, from the sympy points (independent of the library)."""
    e = (k1 * (sympy_rho(d, 1) - L0) ** 2 + k2 * (sympy_rho(d, -1) - L0) ** 2) / 2
    return sp.N(e.subs({L0: l0, ALPHA: x}), 50)


def test_the_refinement_finds_a_fall_narrower_than_the_grid():
    d, k1, k2 = CASES[0]
    root, slope = neutral_free_length(d, k1, k2)
    seg = Segment(*map(float, d))
    a = singularities(seg).alpha_sing
    scale = (k1 + k2) * sum(map(float, d)) ** 2
    # E''(0) = -1e-7 scale / 60: home is unstable, E falls from home ...
    l0 = root - R(1e-8 * scale) / slope
    springs = Springs(k1, k2, free_length=float(l0))
    assert home_stability(seg, springs)[0] == "unstable"
    assert _mp_energy(d, k1, k2, l0, R(1, 10**5)) < _mp_energy(d, k1, k2, l0, 0)
    # ... but only for |alpha| < ~1e-4, inside the first cell of the 512-point grid
    x = a * np.arange(1, 513) / 513
    for sign in (1.0, -1.0):
        assert np.all(sign * energy(seg, springs, sign * x, order=1) / x > 0)
    assert _mp_energy(d, k1, k2, l0, R(a) / 513) > _mp_energy(d, k1, k2, l0, 0)
    assert not rises_to_singularity(seg, springs, a)
    assert not energy_report(seg, springs).stable_up_to_singularity
    # on the stable side of l0* the same design does rise all the way
    up = Springs(k1, k2, free_length=float(root + R(1e-8 * scale) / slope))
    assert rises_to_singularity(seg, up, a)
    assert home_stability(seg, up)[0] == "stable"


def test_a_coarse_grid_is_rescued_by_the_refinement():
    # samples = 3: the grid has a/4, a/2, 3a/4 only, all with E' alpha > 0; the
    # fall from home (|alpha| < ~7e-3) is found by minimising E'/alpha on [0, a/2]
    d, k1, k2 = CASES[0]
    root, slope = neutral_free_length(d, k1, k2)
    seg = Segment(*map(float, d))
    a = singularities(seg).alpha_sing
    assert math.isfinite(a)
    for l0 in (root + R(1, 10**4) / slope, root - R(1, 10**4) / slope):
        springs = Springs(k1, k2, free_length=float(l0))
        want = home_stability(seg, springs)[0] == "stable"
        x = a * np.arange(1, 4) / 4
        assert np.all(energy(seg, springs, x, order=1) > 0)
        assert rises_to_singularity(seg, springs, a, samples=3) == want


def test_a_fall_into_the_singular_pose_after_the_last_sample_is_found():
    # At +alpha_sing only cable 1's rho^2 is stationary: E' there is spring 2's
    # term, negative for this free length, so E falls over the last ~2e-4 of
    # the travel -- after the last of the 512 samples (at 1 - 1/513 = 0.998).
    d = (R(65, 100), R(192, 100), R(96, 100), R(127, 100), R(129, 100))
    ratio = R(18706, 100000)
    seg = Segment(*map(float, d))
    springs = Springs(1, 1, float(ratio))
    a = singularities(seg).alpha_sing
    home = sp.sqrt((d[3] - d[4]) ** 2 + (d[0] + d[1] + d[2]) ** 2)
    l0 = ratio * home
    near_end = R(a) * (1 - R(1, 10**4))
    assert _mp_energy(d, 1, 1, l0, R(a)) < _mp_energy(d, 1, 1, l0, near_end)
    assert _mp_energy(d, 1, 1, l0, R(a) * 512 / 513) < _mp_energy(d, 1, 1, l0, near_end)
    x = a * np.arange(1, 513) / 513
    assert np.all(energy(seg, springs, x, order=1) > 0)  # the grid sees a rise only
    assert not rises_to_singularity(seg, springs, a)
    # a little more free length and E'(alpha_sing) > 0: it rises all the way
    # (and falls just past alpha_sing, where the travel has ended); silently
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert rises_to_singularity(seg, Springs(1, 1, 0.18743), a)
    assert _mp_energy(d, 1, 1, R(18743, 100000) * home, R(a)) > _mp_energy(
        d, 1, 1, R(18743, 100000) * home, near_end)
