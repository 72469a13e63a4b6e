"""The batch usable range min(alpha_sing, alpha_contact) against the certified routes.

The kernel (:mod:`tenstack.batch.alpha_contact`) must agree with
:func:`tenstack.batch.alpha_contact.usable_range_certified` to 1e-9 rad on
every design: random ones, and the ones built to be hard -- exact ties of
two features, tangencies (double roots), links of length 0, lengths equal to
the clearance, contact at home, a contact exactly at alpha_sing = pi/2.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tenstack.analysis.contact import alpha_contact
from tenstack.analysis.contact_conditions import (
    condition_templates,
    norm2_coefficients,
    template_arrays,
)
from tenstack.batch.alpha_contact import fallback_fraction, usable_range, usable_range_certified
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.model.segment import Segment, rho_squared_coefficients

TOL = 1e-9


def _check(designs, clearances):
    """Batch against certified, design by design, to TOL."""
    d = np.array(designs, float).reshape(-1, 5)
    c = np.broadcast_to(np.asarray(clearances, float), (len(d),))
    got = usable_range(*d.T, c)
    for row, ci, g in zip(d, c, got, strict=True):
        ref = usable_range_certified(Segment(*row), float(ci))
        assert abs(g - ref) <= TOL, (tuple(row), float(ci), g, ref)
    return got


def test_the_forms_square_to_the_cable_length():
    """|d1 - a1|^2 from the integer forms is rho1^2 of eq. (7), coefficient by coefficient."""
    row = next(t for t in condition_templates(False) if t.feature in ("a1 on d1", "d1 on a1"))
    params = (0.3, 1.7, 0.2, 2.1, 0.9)
    d = row.diff @ np.array(params)
    assert np.allclose(norm2_coefficients(*d), rho_squared_coefficients(*params), atol=1e-14)


def test_every_template_entry_is_one_length_times_an_integer():
    t = template_arrays()
    assert set(np.unique(t.coef)) <= {-2.0, -1.0, 0.0, 1.0, 2.0}
    assert len(t.kind) == len(condition_templates(False))


RANDOM = np.random.default_rng(11)


def _random_designs(n):
    def pick(lo, hi, special):
        x = RANDOM.uniform(lo, hi, n)
        m = RANDOM.random(n) < 0.3
        x[m] = RANDOM.choice(special, m.sum())
        return x
    h1 = pick(0, 1, [0.0, 0.5, 1.0])
    h2 = pick(0, 2, [0.0, 1.0, 2.0])
    h3 = np.where(RANDOM.random(n) < 0.5, h1, pick(0, 1, [0.0, 1.0]))
    l1 = pick(0.05, 4.5, [0.5, 1.0])
    l2 = l1 * np.where(RANDOM.random(n) < 0.3, 1.0, RANDOM.uniform(0.05, 1, n))
    return np.stack([h1, h2, h3, l1, l2], -1)


@pytest.mark.parametrize("c", [0.0, 0.01, 0.05, 0.2])
def test_random_designs_agree_with_the_certified_route(c):
    _check(_random_designs(60), c)


def _link(hi):
    """A link length in [0, hi]; a draw below 1e-9 is 0 (the range policy)."""
    return st.floats(0, hi).map(lambda x: 0.0 if x < 1e-9 else x)


@settings(max_examples=40)
@given(st.tuples(_link(1), _link(2), _link(1), st.floats(0.05, 4.5),
                 st.floats(0.05, 1)), st.sampled_from([0.0, 0.02, 0.1]))
def test_hypothesis_designs_agree(t, c):
    h1, h2, h3, l1, lam = t
    _check([(h1, h2, h3, l1, lam * l1)], c)


ADVERSARIAL = [
    (1, 1, 1, 1, 1),            # d1 lands on a1: a cable piece of zero length (eq. 10's root)
    (0, 2, 0, 1, 1),            # the optimum: spine flat on the base at alpha_sing = pi/2
    (0, 1, 0, 1, 0.2),          # c0 meets a1 exactly at pi/2 (h2 = l1): a tangency at the cap
    (0, 0.8, 0, 0.75, 0.2),     # h2 - l1 = 0.05
    (0.5, 1, 0.5, 2, 2),        # lambda = 1, h1 = h3: rho1 = 0 at alpha_sing (a double root)
    (0, 0.05, 0, 1.2, 0.2),     # h2 = c: b0 to c0 at exactly the clearance, always
    (0, 0.05, 0, 1.5, 1.5),     # h2 = c and lambda = 1: a1 on d1 at distance c at home
    (0, 0, 0, 1, 0.5),          # all links 0: singular at home
    (0, 0, 1, 1, 0.5),          # h2 = 0: base and plate joined at b0
    (1, 0, 0, 1, 1),
    (0, 2, 0.3, 0.4, 0.1),
    (1, 2, 1, 4.4, 4.4),
    (0.01, 0.01, 0.01, 4.4, 0.3),  # closer than c at home for c > 0.01
]


@pytest.mark.parametrize("c", [0.0, 0.05, 0.3])
def test_adversarial_designs_agree(c):
    _check(ADVERSARIAL, c)


def test_an_optimum_keeps_pi_half_without_clearance_and_loses_it_with():
    # spine over the base plate (h2 < l1): d1 comes down to the base plate
    u0, u1 = usable_range(0, 2, 0, 2.5, 0.5, [0.0, 0.05])
    assert u0 == pytest.approx(math.pi / 2, abs=1e-12)
    assert u1 == pytest.approx(alpha_contact(Segment(0, 2, 0, 2.5, 0.5), 0.05).alpha, abs=TOL)
    assert u1 < math.pi / 2 - 0.01
    # spine overhanging the base (h2 > l1): joined to it, it may lie on it at any c
    assert usable_range(0, 2, 0, 1, 0.5, 0.05) == pytest.approx(math.pi / 2, abs=1e-12)


def test_the_papers_grid_is_decided_by_the_fast_route():
    rng = np.random.default_rng(5)
    n = 4000
    h1 = rng.integers(0, 21, n) / 20
    h2 = rng.integers(0, 21, n) / 10
    l1 = 4.5 * rng.integers(1, 21, n) / 21
    lam = 1 / 20 + rng.integers(0, 21, n) * (19 / 20) / 20
    for c in (0.0, 0.05):
        assert fallback_fraction(h1, h2, h1, l1, lam * l1, c) < 0.005


def test_broadcasting_and_given_alpha_sing():
    a = alpha_sing(1, 1, 1, 1, np.array([1.0, 0.5]))
    out = usable_range(1, 1, 1, 1, np.array([[1.0, 0.5]]), alpha_sing=a)
    assert out.shape == (1, 2)
    assert usable_range(np.empty(0), 1, 1, 1, 1).shape == (0,)


@pytest.mark.parametrize("bad, match", [
    (dict(h1=-1.0), "h1"), (dict(l2=0.0), "l2"), (dict(clearance=-0.1), "clearance"),
    (dict(clearance=math.nan), "clearance"), (dict(alpha_sing=2.0), "alpha_sing")])
def test_invalid_inputs_are_named(bad, match):
    args = dict(h1=1.0, h2=1.0, h3=1.0, l1=1.0, l2=1.0, clearance=0.0)
    args.update(bad)
    a = args.pop("alpha_sing", None)
    with pytest.raises(ValueError, match=match):
        usable_range(args["h1"], args["h2"], args["h3"], args["l1"], args["l2"],
                     args["clearance"], alpha_sing=a)


def test_alpha_sing_within_its_error_bound_of_pi_over_2_is_accepted():
    """The batch alpha_sing is within 1e-9 rad; near a double root at pi/2 it can
    exceed pi/2 by 1e-12 (seen in differential evolution at h1 = 1.1e-12)."""
    seg = (1.094402346524248e-12, 1.9475331880722475, 1.094402346524248e-12,
           0.9639814834244638, 0.6101266161850138)
    u = usable_range(*seg, 0.05, alpha_sing=1.570796326796043)
    assert 0 < float(u) <= 1.570796326796043
    with pytest.raises(ValueError, match="alpha_sing"):
        usable_range(*seg, 0.05, alpha_sing=1.6)
