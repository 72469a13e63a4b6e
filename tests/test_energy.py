"""Energy and stability (section 4): closed forms vs finite differences and quadrature."""

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from strategies import designs
from tenstack.analysis.energy import (
    energy,
    energy_report,
    home_stability,
    rises_to_singularity,
    slack,
    total_energy,
)
from tenstack.analysis.singularity import singularities
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

springs_st = st.builds(Springs, st.floats(0.1, 5), st.floats(0.1, 5), st.floats(0.0, 1.0))


def test_paper_stable_example():
    r = energy_report(Segment(0, 1, 0, 1, 1), Springs(1, 1))
    assert r.home == "stable" and r.stable_up_to_singularity
    assert r.alpha_sing == pytest.approx(math.pi / 6, abs=1e-15)
    assert r.free_length == pytest.approx(0.4)
    # at alpha_sing rho1 = 0 and rho2 = 2: E = (0.4^2 + 1.6^2) / 2
    assert r.E_sing == pytest.approx(1.36, abs=1e-14)
    assert r.E_home == pytest.approx(0.36, abs=1e-15)


def test_paper_unstable_example():
    r = energy_report(Segment(1, 1, 1, 1, 0.5), Springs(1, 1))
    assert r.home == "unstable"
    assert not r.stable_up_to_singularity
    assert r.E_second_derivative_home < 0


@given(designs(), springs_st, st.floats(-1.5, 1.5))
def test_energy_derivatives_match_finite_differences(d, springs, alpha):
    seg = Segment(*d)
    if min(float(seg.rho(x, loop)) for x in (alpha - 1e-3, alpha, alpha + 1e-3)
           for loop in (1, 2)) < 1e-2:
        return  # E has a kink where a cable length is zero
    h = 1e-5
    for order in (1, 2):
        fd = (energy(seg, springs, alpha + h, order - 1)
              - energy(seg, springs, alpha - h, order - 1)) / (2 * h)
        scale = (springs.k1 + springs.k2) * sum(d) ** 2
        assert float(energy(seg, springs, alpha, order)) == pytest.approx(float(fd),
                                                                          abs=1e-6 * scale)


def _reference_total(seg, springs, a):
    f = lambda x: mpmath.mpf(float(energy(seg, springs, float(x))))  # noqa: E731
    with mpmath.workdps(30):
        return float(mpmath.quad(f, [-a, 0, a], method="tanh-sinh"))


@given(designs(), springs_st)
def test_total_energy_matches_direct_quadrature(d, springs):
    seg = Segment(*d)
    a = singularities(seg).alpha_sing
    et = total_energy(seg, springs, a)
    ref = _reference_total(seg, springs, a)
    assert et == pytest.approx(ref, rel=1e-10, abs=1e-300)


def test_total_energy_with_a_kink_at_the_end():
    # the paper's stable example: rho1 = 0 exactly at alpha_sing
    seg, springs = Segment(0, 1, 0, 1, 1), Springs()
    a = singularities(seg).alpha_sing
    assert total_energy(seg, springs, a) == pytest.approx(_reference_total(seg, springs, a),
                                                          rel=1e-10)
    # nearly so: rho1 has a sharp, nonzero minimum at the end of the interval
    seg = Segment(0, 1, 1e-7, 1, 1)
    a = singularities(seg).alpha_sing
    assert total_energy(seg, springs, a) == pytest.approx(_reference_total(seg, springs, a),
                                                          rel=1e-10)


def _brute_rises(seg, springs, a, n=20001):
    x = np.linspace(0, a, n)
    e_pos = energy(seg, springs, x)
    e_neg = energy(seg, springs, -x)
    return bool(np.all(np.diff(e_pos) > 0) and np.all(np.diff(e_neg) > 0))


def test_rises_to_singularity_agrees_with_brute_force():
    rng = np.random.default_rng(5)
    agree = 0
    for _ in range(150):
        lam = rng.uniform(0.05, 1)
        l1 = rng.uniform(0.05, 4.5)
        hh = rng.uniform(0, 1)
        seg = Segment(hh, rng.uniform(0, 2), hh, l1, lam * l1)
        springs = Springs(1, 1, rng.uniform(0, 1))
        a = singularities(seg).alpha_sing
        if a < 1e-3:
            continue
        assert rises_to_singularity(seg, springs, a) == _brute_rises(seg, springs, a)
        agree += 1
    assert agree > 100


def test_unequal_springs_home_is_not_an_equilibrium():
    r = energy_report(Segment(0.2, 1, 0.2, 1, 0.8), Springs(1, 2))
    assert not r.home_is_equilibrium
    assert r.E_sing != pytest.approx(r.E_sing_minus)
    r = energy_report(Segment(0.2, 1, 0.2, 1, 0.8), Springs(2, 2))
    assert r.home_is_equilibrium


def test_free_length_given_directly_or_by_ratio():
    seg = Segment(1, 1, 1, 1, 0.5)
    assert Springs(free_length_ratio=0.5).l0(seg) == pytest.approx(0.5 * seg.home_length)
    assert Springs(free_length=0.3).l0(seg) == 0.3


@pytest.mark.parametrize("kwargs, word", [
    ({"k1": -1}, "k1"), ({"k2": math.nan}, "k2"), ({"free_length_ratio": 1.5}, "free_length_ratio"),
    ({"free_length_ratio": -0.1}, "free_length_ratio"), ({"free_length": -1.0}, "free_length"),
    ({"k1": "x"}, "k1"), ({"free_length_ratio": None}, "free_length"),
])
def test_springs_validation(kwargs, word):
    with pytest.raises(ValueError, match=word):
        Springs(**kwargs)


@pytest.mark.parametrize("h3", [1e-6, 1e-3, 0.05])
def test_total_energy_of_a_tiny_travel_keeps_its_digits(h3):
    # alpha_sing is tiny: the closed form 2aK + 2P sin a + R sin 2a cancels to a^3
    seg, springs = Segment(0.0, 0.0, h3, 1.0, 1.0), Springs(1, 1, 0.0)
    a = singularities(seg).alpha_sing
    assert 0 < a < 0.1
    assert total_energy(seg, springs, a) == pytest.approx(_reference_total(seg, springs, a),
                                                          rel=1e-10)
    from tenstack.batch.total_energy import total_energy as batch_total_energy

    batch = batch_total_energy(*seg.params, alpha_sing=a, free_length_ratio=0.0)
    assert float(batch) == pytest.approx(_reference_total(seg, springs, a), rel=1e-10)


def test_springs_replaced_and_the_one_list_of_names():
    from dataclasses import fields

    from tenstack.model.springs import SPRING_PARAMETERS

    assert tuple(f.name for f in fields(Springs)) == (*SPRING_PARAMETERS, "law")
    base = Springs(2.0, 3.0, free_length=0.3)
    assert base.replaced(law="tension-only") == Springs(2.0, 3.0, free_length=0.3,
                                                        law="tension-only")
    assert base.replaced(law="tension-only").replaced(k1=1.0).law == "tension-only"
    assert base.replaced() == base
    assert base.replaced(k2=1.0) == Springs(2.0, 1.0, free_length=0.3)
    assert base.replaced(free_length_ratio=0.5) == Springs(2.0, 3.0, free_length_ratio=0.5)
    assert Springs().replaced(free_length=0.2) == Springs(free_length=0.2)
    with pytest.raises(ValueError, match="not both"):
        base.replaced(free_length=0.1, free_length_ratio=0.1)


# ------------------------------------------------------------ the tension-only law

def _slack_reference(seg, springs, alpha):
    """eq. (11) with each term dropped where its spring is shorter than l0."""
    l0 = springs.l0(seg)
    r1, r2 = seg.rho(alpha, 1), seg.rho(alpha, 2)
    return 0.5 * (springs.k1 * np.maximum(r1 - l0, 0) ** 2
                  + springs.k2 * np.maximum(r2 - l0, 0) ** 2)


tension_st = st.builds(Springs, st.floats(0.1, 5), st.floats(0.1, 5), st.floats(0.3, 1.0),
                       law=st.just("tension-only"))


@given(designs(), tension_st, st.floats(-1.5, 1.5))
def test_tension_only_energy_and_its_derivatives(d, springs, alpha):
    seg = Segment(*d)
    assert float(energy(seg, springs, alpha)) == pytest.approx(
        float(_slack_reference(seg, springs, alpha)), abs=1e-12 * (1 + sum(d)) ** 2)
    l0 = springs.l0(seg)
    near = [float(seg.rho(x, loop)) for x in (alpha - 1e-3, alpha, alpha + 1e-3)
            for loop in (1, 2)]
    if min(near) < 1e-2 or min(abs(r - l0) for r in near) < 1e-2:
        return  # a kink: rho = 0 or rho = l0
    h = 1e-5
    scale = (springs.k1 + springs.k2) * sum(d) ** 2
    for order in (1, 2):
        fd = (energy(seg, springs, alpha + h, order - 1)
              - energy(seg, springs, alpha - h, order - 1)) / (2 * h)
        assert float(energy(seg, springs, alpha, order)) == pytest.approx(float(fd),
                                                                          abs=1e-6 * scale)


def _kinks(seg, l0, a):
    """The poses in (-a, a) where a cable length crosses l0, by sampling and bisection."""
    from scipy.optimize import brentq

    out = []
    x = np.linspace(-a, a, 2001)
    for loop in (1, 2):
        f = seg.rho(x, loop) - l0
        for i in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
            out.append(brentq(lambda t, lp=loop: float(seg.rho(t, lp)) - l0, x[i], x[i + 1],
                              xtol=1e-15))
    return sorted(out)


@given(designs(), tension_st)
def test_tension_only_total_energy_matches_quadrature_split_at_the_kinks(d, springs):
    seg = Segment(*d)
    a = singularities(seg).alpha_sing
    if a == 0:
        assert total_energy(seg, springs, a) == 0
        return
    f = lambda x: mpmath.mpf(float(_slack_reference(seg, springs, float(x))))  # noqa: E731
    points = sorted({-a, 0.0, a, *_kinks(seg, springs.l0(seg), a)})
    with mpmath.workdps(30):
        ref = float(mpmath.quad(f, points, method="tanh-sinh"))
    assert total_energy(seg, springs, a) == pytest.approx(ref, rel=1e-9, abs=1e-12)


def test_tension_only_equals_linear_where_both_springs_stay_taut():
    seg = Segment(0.3, 1.2, 0.3, 1.7, 0.9)
    lin, ten = Springs(free_length_ratio=0.2), Springs(free_length_ratio=0.2, law="tension-only")
    assert slack(seg, lin, singularities(seg).alpha_sing) == slack(seg, ten,
                                                                    singularities(seg).alpha_sing)
    assert not slack(seg, lin, singularities(seg).alpha_sing).spring1
    assert energy_report(seg, ten) == energy_report(seg, lin)


def test_a_slack_spring_pushes_no_longer():
    # the paper's stable example: rho1 falls to 0 at alpha_sing, below l0 = 0.4
    seg = Segment(0, 1, 0, 1, 1)
    lin, ten = energy_report(seg, Springs()), energy_report(seg, Springs(law="tension-only"))
    assert lin.E_sing == pytest.approx(0.5 * (0.4**2 + 1.6**2))
    assert ten.E_sing == pytest.approx(0.5 * 1.6**2)
    assert ten.total_energy < lin.total_energy
    s = slack(seg, Springs(), lin.alpha_sing)
    (lo, hi), = s.spring1
    assert hi == lin.alpha_sing and float(seg.rho(lo, 1)) == pytest.approx(0.4, abs=1e-12)
    assert s.spring2 == ((-hi, -lo),)


def test_springs_at_their_free_length_at_home_are_stable_from_both_sides():
    seg = Segment(1, 1, 1, 1, 0.5)
    springs = Springs(1.0, 2.0, free_length_ratio=1.0, law="tension-only")
    home, d2 = home_stability(seg, springs)
    assert home == "stable"
    h = 1e-4   # one-sided second derivatives: E(+-h) = E''(0+-) h^2 / 2
    right, left = (2 * float(energy(seg, springs, x)) / h**2 for x in (h, -h))
    assert d2 == pytest.approx(min(left, right), rel=1e-3)
    # l0 above the home length: both slack near home, E = 0 there: neutral
    loose = Springs(free_length=1.2 * seg.home_length, law="tension-only")
    assert home_stability(seg, loose)[0] == "neutral"
    assert float(energy(seg, loose, 0.05)) == 0.0
    assert not rises_to_singularity(seg, loose, 0.3)


def test_the_batch_entry_points_refuse_the_tension_only_law():
    from tenstack.design.space import paper_space
    from tenstack.design.sweep import SweepSpec

    ten = Springs(law="tension-only")
    with pytest.raises(ValueError, match="'tension-only' is not supported by the batch E_t"):
        SweepSpec(paper_space(3), quantities=("alpha_sing", "total_energy"), springs=ten)
    SweepSpec(paper_space(3), quantities=("alpha_sing",), springs=ten)  # no E_t: no refusal
