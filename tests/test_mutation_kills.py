"""Tests that kill mutants the other tests let live (``tools/mutation.sh``).

Each pins one behaviour of the core modules exactly, where the broader tests
check it only loosely or not at all.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tenstack.model import segment as ms
from tenstack.model.segment import Segment


def test_range_policy_bounds_are_inclusive_and_name_the_parameter():
    Segment(0.0, ms.MAX_LENGTH, 0.0, ms.MAX_LENGTH, ms.MAX_LENGTH)
    Segment(0.0, ms.MIN_LENGTH, 0.0, ms.MIN_LENGTH, ms.MIN_LENGTH)
    Segment(ms.MIN_LENGTH_RATIO, 1.0, 0.0, 1.0, 1.0)  # exactly the ratio: accepted
    with pytest.raises(ValueError, match=r"^h2 = .* is the largest length"):
        Segment(0.0, ms.MAX_LENGTH * 2, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match=r"^l1 = .* is the largest length"):
        Segment(0.0, 0.0, 0.0, ms.MIN_LENGTH / 2, ms.MIN_LENGTH / 4)
    with pytest.raises(ValueError, match=r"^h3 = .* is too small beside l2 = 2.0"):
        Segment(0.0, 1.0, 1.9e-13, 1.0, 2.0)


def test_angle_bound_is_inclusive():
    seg = Segment(1, 1, 1, 1, 1)
    seg.rho(ms.MAX_ANGLE)
    for bad in (math.nextafter(ms.MAX_ANGLE, math.inf), math.nan, -math.inf):
        with pytest.raises(ValueError, match="alpha must be finite"):
            seg.rho(np.array([0.0, bad]))


def test_check_design_names_the_first_bad_element_exactly():
    with pytest.raises(ValueError) as e:
        ms.check_design(-1, 1, 1, 1, 1)
    assert str(e.value) == "h1 must be finite and >= 0, got -1.0"
    with pytest.raises(ValueError) as e:
        ms.check_design(1, 1, 1, np.array([1, 0, -3]), 1)  # ints: reported as floats
    assert str(e.value) == "l1 must be finite and > 0, got 0.0"
    with pytest.raises(ValueError) as e:
        ms.check_design(0, 0, 0, 1, math.nan)
    assert str(e.value) == "l2 must be finite and > 0, got nan"
    with pytest.raises(ValueError) as e:
        ms.check_design(0, np.array([[0.5, -2.0]]), 0, 1, 1)
    assert str(e.value) == "h2 must be finite and >= 0, got -2.0"


def test_range_messages_are_whole_sentences():
    with pytest.raises(ValueError) as e:
        Segment(0, 2e50, 0, 1, 1)
    assert str(e.value) == ("h2 = 2e+50 is the largest length and must lie in [1e-50, 1e+50] "
                            "(lengths are in any unit: choose one that brings it there)")
    with pytest.raises(ValueError) as e:
        Segment(0, 1, 0, 1, 5e-14)
    assert str(e.value) == ("l2 = 5e-14 is too small beside h2 = 1.0: every nonzero length "
                            "must be at least 1e-13 x the largest (give 0 or a larger value)")


def test_angle_messages_name_the_value():
    with pytest.raises(ValueError) as e:
        ms.check_angle(math.nan)
    assert str(e.value) == "alpha must be finite with |alpha| <= 1e+06 rad, got nan"
    with pytest.raises(ValueError) as e:
        ms.check_angle(np.array([0, 10**7]), "beta")
    assert str(e.value) == "beta must be finite with |beta| <= 1e+06 rad, got 10000000.0"


def test_orders_and_loops_are_checked_with_their_messages():
    with pytest.raises(ValueError) as e:
        ms.rho_squared(1, 1, 1, 1, 1, 0.3, order=3)
    assert str(e.value) == "order must be 0, 1 or 2"
    with pytest.raises(ValueError) as e:
        ms.rho(1, 1, 1, 1, 1, 0.3, loop=3)
    assert str(e.value) == "loop must be 1 or 2, got 3"


def test_loop_1_is_the_default_and_loop_2_is_passed_on():
    d, a = (0.3, 1.2, 0.5, 1.0, 0.7), 0.4
    for f in (ms.rho, ms.drho, ms.rho_squared):
        assert f(*d, a) == f(*d, a, 1) != f(*d, a, 2)
    seg = Segment(*d)
    assert seg.drho(a, 2) == ms.drho(*d, a, 2) == pytest.approx(-ms.drho(*d, -a, 1))
    assert seg.rho(a, 2) == ms.rho(*d, a, 2)


def test_drho_is_silent_where_the_cable_has_no_length():
    import warnings

    # h = 0, l1 = l2: at home d1 = a1 exactly, rho1 = 0 (and d rho1^2 = 0: 0/0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "divide by zero" / "invalid value" warning
        g = ms.drho(0.0, 0.0, 0.0, 1.0, 1.0, np.array([0.0, 0.3]))
        r = ms.rho(0.0, 0.0, 0.0, 1.0, 1.0, 0.0)
        g2 = ms.drho(0.0, 0.0, 0.0, 1.0, 1.0, 0.0, loop=2)
    assert r == 0.0 and not np.isfinite(g[0]) and np.isfinite(g[1]) and not np.isfinite(g2)


def test_points_are_floats_whatever_the_input_type():
    pts = ms.points(1, 1, 1, 1, 1, 0)
    for name, p in pts.items():
        assert p.dtype == np.float64 and p.shape == (2,), name
    assert pts["a0"].tolist() == [0.0, 0.0] and pts["d0"].tolist() == [0.0, 3.0]


def test_direct_kinematics_boundaries():
    with pytest.raises(ValueError) as e:
        Segment(1, 1, 1, 1, 1).direct("x")  # type: ignore[arg-type]
    assert str(e.value) == "cable length must be a number, got 'x'"
    big = Segment(1e10, 1e10, 1e10, 1e10, 1e10)
    with pytest.raises(ValueError) as e:
        big.direct(5e-4)  # below 1e-13 x 1e10
    assert str(e.value) == ("cable length 0.0005 is too small beside the design's largest "
                            "length 10000000000.0: give 0 or at least 1e-13 x it")
    big.direct(ms.MIN_LENGTH_RATIO * big.largest)  # exactly the ratio: accepted
    with pytest.raises(ValueError, match="too small"):
        Segment(1, 1, 1, 1, 1).direct(5e-14)
    assert Segment(1, 1, 1, 1, 1).direct(10.0 + 1e-9) == []  # beyond the sum of the lengths


# ------------------------------------------------------------------ energy (section 4)

def test_energy_order_message_and_the_free_length_argument():
    from tenstack.analysis.energy import energy
    from tenstack.model.springs import Springs

    seg = Segment(0.3, 1.2, 0.5, 1.0, 0.7)
    with pytest.raises(ValueError) as e:
        energy(seg, Springs(), 0.1, order=3)
    assert str(e.value) == "order must be 0, 1 or 2"
    x = np.array([-0.4, 0.1, 0.5])
    for order in (0, 1, 2):  # l0 given overrides the springs' own
        assert np.array_equal(energy(seg, Springs(), x, order, l0=0.3),
                              energy(seg, Springs(free_length=0.3), x, order))


def test_energy_is_silent_where_a_cable_has_no_length():
    import warnings

    from tenstack.analysis.energy import energy
    from tenstack.model.springs import Springs

    # h = 0, l1 = l2: rho1 = rho2 = 0 at home, so l0 / rho divides by 0 (and 0 x inf)
    seg, springs = Segment(0.0, 0.0, 0.0, 1.0, 1.0), Springs(free_length=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for order in (1, 2):
            assert not np.isfinite(energy(seg, springs, 0.0, order))


def test_tension_only_counts_a_spring_at_its_free_length_as_slack():
    from tenstack.analysis.energy import energy
    from tenstack.model.springs import Springs

    seg, x0 = Segment(0.3, 1.2, 0.5, 1.0, 0.7), 0.2
    l0 = float(seg.rho(x0, 1))  # spring 1 exactly at its free length at x0
    assert float(seg.rho(x0, 2)) != l0
    both = Springs(1.5, 2.0, free_length=l0, law="tension-only")
    only2 = Springs(0.0, 2.0, free_length=l0, law="tension-only")
    for order in (0, 1, 2):  # E'' jumps at the kink: the slack side's value
        assert float(energy(seg, both, x0, order)) == float(energy(seg, only2, x0, order))


def test_energy_report_defaults_and_both_ends():
    from tenstack.analysis.energy import energy_report
    from tenstack.model.springs import Springs

    seg = Segment(0.2, 1.0, 0.2, 1.0, 0.8)
    assert energy_report(seg) == energy_report(seg, Springs())
    r = energy_report(Segment(0, 1, 0, 1, 1), Springs(1, 1))
    assert r.E_sing_minus == pytest.approx(1.36, abs=1e-14) and r.E_sing_minus == r.E_sing
    r = energy_report(seg, Springs(1, 2))
    assert r.E_sing_minus == pytest.approx(
        0.5 * (1 * (float(seg.rho(-r.alpha_sing, 1)) - r.free_length) ** 2
               + 2 * (float(seg.rho(-r.alpha_sing, 2)) - r.free_length) ** 2), rel=1e-14)


def test_home_is_an_equilibrium_to_rounding_of_the_scale():
    from tenstack.analysis.energy import energy_report
    from tenstack.model.springs import Springs

    seg = Segment(1.0, 1.0, 1.0, 1.0, 0.5)  # size 4.5: rounding of E'(0) ~ 1e-12 k size^2
    assert energy_report(seg, Springs(1.0, 1.0 + 1e-13)).home_is_equilibrium
    assert not energy_report(seg, Springs(1.0, 1.0 + 1e-9)).home_is_equilibrium


def test_home_stability_of_slack_springs_with_no_slope_at_home():
    from tenstack.analysis.energy import home_stability
    from tenstack.model.springs import Springs

    ten = Springs(1.0, 2.0, free_length_ratio=1.0, law="tension-only")
    # h = 0: rho1'(0) = rho2'(0) = 0, no side where a spring lengthens
    seg = Segment(0.0, 0.0, 0.0, 1.0, 2.0)
    assert seg.drho(0.0, 1) == 0.0 == seg.drho(0.0, 2)
    assert home_stability(seg, ten) == ("neutral", 0.0)
    # E''(0+-) = sum k rho'^2 scales with the square of the size, whatever rho' is
    seg = Segment(1.0, 1.0, 1.0, 1.0, 0.5)
    home, d2 = home_stability(seg, ten)
    small_home, small_d2 = home_stability(seg.scaled(0.1), ten)
    assert home == small_home == "stable" and abs(seg.scaled(0.1).drho(0.0, 1)) < 1
    assert small_d2 == pytest.approx(0.01 * d2, rel=1e-12)


def test_no_travel_does_not_rise_and_unequal_springs_fall_on_one_side():
    import warnings

    from tenstack.analysis.energy import energy, rises_to_singularity
    from tenstack.analysis.singularity import singularities
    from tenstack.model.springs import Springs

    seg = Segment(0, 1, 0, 1, 1)  # the paper's stable example: rises for k1 = k2
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no 0/0 on an empty travel
        assert not rises_to_singularity(seg, Springs(), 0.0)
        assert not rises_to_singularity(seg, Springs(), -0.1)
    a = singularities(seg).alpha_sing
    assert rises_to_singularity(seg, Springs(1, 1), a)
    rising_sides = set()
    for k1, k2 in ((1.0, 1.3), (1.3, 1.0)):
        springs = Springs(k1, k2)
        # E'(0) != 0: E falls from home on one side, whatever the other does
        assert not rises_to_singularity(seg, springs, a)
        x = np.linspace(0, a, 4001)[1:-1]
        for sign in (1.0, -1.0):
            if np.all(sign * energy(seg, springs, sign * x, order=1) > 0):
                rising_sides.add(sign)
    assert rising_sides == {1.0, -1.0}  # each side rises for one of the two


def test_slack_of_no_travel_and_its_limit():
    from tenstack.analysis.energy import Slack, slack
    from tenstack.model.springs import Springs

    seg = Segment(0, 1, 0, 1, 1)
    assert slack(seg, Springs(), 0.0) == Slack(0.0, (), ())
    assert slack(seg, Springs(), -1.0) == Slack(-1.0, (), ())
    assert slack(seg, Springs(), 0.3).limit == 0.3


# ------------------------------------------------------------------ singularity (section 3)

def test_closed_form_alpha_needs_both_h1_and_h3_zero():
    from tenstack.analysis.singularity import closed_form_alpha

    assert closed_form_alpha(0.0, 1.0, 0.5, 1.0, 1.0) is None
    assert closed_form_alpha(0.5, 1.0, 0.0, 1.0, 1.0) is None
    assert closed_form_alpha(0.0, 1.0, 0.0, 1.0, 1.0) == pytest.approx(math.pi / 6, abs=1e-15)


def test_exact_singularities_of_loop_2_a_root_at_pi_and_a_degenerate_eq9():
    from types import SimpleNamespace

    from tenstack.analysis.singularity import exact_singularities, singularities
    from tenstack.roots import certified

    seg = Segment(0.3, 1.2, 0.5, 1.0, 0.7)
    got = [a.value for a in exact_singularities(seg, loop=2)]
    assert got == pytest.approx(list(singularities(seg).loop2), abs=1e-12)
    assert got != pytest.approx([a.value for a in exact_singularities(seg)], abs=1e-3)
    # c4 = D - B = 0: the quartic drops a degree, a simple root at pi
    seg = Segment(0.5, 2 * (0.5 * 1 + 0.5 * 0.5) / 1.5, 0.5, 1.0, 0.5)
    last = exact_singularities(seg)[-1]
    assert last.value == math.pi and last.multiplicity == 1
    with pytest.raises(certified.DegenerateError) as e:
        exact_singularities(SimpleNamespace(params=(0, 0, 0, 0, 1)))  # l1 = 0: not a Segment
    assert str(e.value) == "eq. (9) vanishes identically"


def test_slack_merges_the_pieces_either_side_of_a_tangency():
    from tenstack.analysis.energy import slack
    from tenstack.analysis.singularity import singularities
    from tenstack.model.springs import Springs

    seg = Segment(0.3, 1.2, 0.5, 1.0, 0.7)
    top = singularities(seg).loop1[0]  # rho1 is largest here (a critical point)
    springs = Springs(free_length=float(seg.rho(top, 1)))
    x = np.linspace(-1.42, 1.42, 20001)
    assert np.all(seg.rho(x, 1) <= springs.l0(seg) * (1 + 1e-15))
    # rho1 touches l0 at the top and stays below: one slack interval, not three
    assert slack(seg, springs, 1.42).spring1 == ((-1.42, 1.42),)


def test_total_energy_takes_its_travel_and_scales_with_the_square_of_the_size():
    import mpmath

    from tenstack.analysis.energy import energy, total_energy
    from tenstack.analysis.singularity import singularities
    from tenstack.model.springs import Springs

    seg, springs = Segment(0.3, 1.2, 0.5, 1.0, 0.7), Springs(1.0, 2.0)
    a = singularities(seg).alpha_sing
    assert total_energy(seg, springs) == total_energy(seg, springs, a)
    f = lambda x: mpmath.mpf(float(energy(seg, springs, float(x))))  # noqa: E731
    with mpmath.workdps(30):
        ref = float(mpmath.quad(f, [-0.3, 0, 0.3]))
    assert total_energy(seg, springs, 0.3) == pytest.approx(ref, rel=1e-12)
    for law in ("linear", "tension-only"):
        assert total_energy(seg, springs.replaced(law=law), 0.0) == 0.0
    # E scales as k size^2, alpha not at all; the paper's example has a kink
    # (rho1 = 0) at alpha_sing, where the quadrature must work to its tolerance
    for seg in (Segment(0, 1, 0, 1, 1), Segment(0.3, 1.2, 0.5, 1.0, 0.7)):
        base = total_energy(seg, Springs())
        for s in (1e-4, 1e4):
            assert total_energy(seg.scaled(s), Springs()) == pytest.approx(s * s * base,
                                                                           rel=1e-12)


def test_alpha_sing_interval_of_a_root_at_home_and_loop_2_in_full():
    from tenstack.analysis.singularity import singularities

    # h = 0: eq. (9) vanishes at alpha = 0, isolated in an interval around 0
    s = singularities(Segment(0.0, 0.0, 0.0, 1.0, 2.0))
    lo, hi = s.alpha_sing_interval
    assert s.alpha_sing == 0.0 and lo == 0.0 <= hi <= 1e-300
    s = singularities(Segment(0.3, 1.2, 0.5, 1.0, 0.7))
    lo, hi = s.alpha_sing_interval
    assert 0 < lo <= s.alpha_sing <= hi
    mirrored = sorted(((-u, -w) for w, u in s.loop1_intervals), key=lambda b: b[0])
    assert list(s.loop2_intervals) == mirrored
    assert s.loop2_multiplicity == s.loop1_multiplicity[::-1] == (1, 1, 1, 1)


def test_total_energy_with_a_free_length_of_one():
    import mpmath

    from tenstack.analysis.energy import energy, total_energy
    from tenstack.model.springs import Springs

    seg, springs = Segment(0.3, 1.2, 0.5, 1.0, 0.7), Springs(2.0, 3.0, free_length=1.0)
    f = lambda x: mpmath.mpf(float(energy(seg, springs, float(x))))  # noqa: E731
    with mpmath.workdps(30):
        ref = float(mpmath.quad(f, [-0.4, 0, 0.4]))
    assert total_energy(seg, springs, 0.4) == pytest.approx(ref, rel=1e-12)


def test_energy_results_to_dict_at_the_json_boundary():
    from dataclasses import fields

    from tenstack.analysis.energy import energy_report, slack
    from tenstack.model.springs import Springs

    seg = Segment(0, 1, 0, 1, 1)
    r = energy_report(seg)
    assert r.to_dict() == {f.name: getattr(r, f.name) for f in fields(r)}
    s = slack(seg, Springs(), r.alpha_sing)
    (lo, hi), = s.spring1
    assert s.to_dict() == {"limit": r.alpha_sing, "spring1": [[lo, hi]],
                           "spring2": [[-hi, -lo]]}


def test_a_scale_factor_must_be_a_finite_positive_number():
    seg = Segment(0.2, 1.0, 0.2, 1.0, 0.8)
    assert seg.scaled(2.0).params == (0.4, 2.0, 0.4, 2.0, 1.6)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match=r"^scale factor must be finite and > 0, got "):
            seg.scaled(bad)
    with pytest.raises(ValueError, match=r"^scale factor must be a number, got 'x'$"):
        seg.scaled("x")  # type: ignore[arg-type]


def test_an_angle_given_as_text_is_a_value_error():
    """Text where an angle goes is bad input (ValueError: the CLI's exit status 2), not a
    TypeError from the arithmetic."""
    seg = Segment(0.2, 1.0, 0.2, 1.0, 0.8)
    for f in (seg.rho, seg.drho, seg.points, seg.rho_squared):
        with pytest.raises(ValueError):
            f("x")  # type: ignore[arg-type]


@pytest.mark.parametrize("alpha", [-0.7, 0.0, 0.4, np.array([-1.2, 0.3, 2.0])])
def test_the_segments_methods_are_the_functions_of_its_lengths(alpha):
    """Segment.points and Segment.rho_squared are eqs. 2-5 and rho^2 of the segment's
    own lengths, loop 1 and the value itself by default, loop 2 and the derivatives on
    request; an angle past the bound is refused."""
    seg = Segment(0.2, 0.5, 0.1, 0.8, 0.6)
    got, want = seg.points(alpha), ms.points(*seg.params, alpha)
    assert got.keys() == want.keys()
    for k in want:
        np.testing.assert_array_equal(got[k], want[k])
    np.testing.assert_array_equal(seg.rho_squared(alpha), ms.rho_squared(*seg.params, alpha))
    np.testing.assert_allclose(seg.rho_squared(alpha), seg.rho(alpha) ** 2, rtol=1e-13)
    for loop in (1, 2):
        for order in (0, 1, 2):
            np.testing.assert_array_equal(seg.rho_squared(alpha, loop, order),
                                          ms.rho_squared(*seg.params, alpha, loop, order))
    assert not np.array_equal(seg.rho_squared(0.4, 2), seg.rho_squared(0.4))
    assert not np.array_equal(seg.rho_squared(0.4, 1, 1), seg.rho_squared(0.4))
    for f in (seg.points, seg.rho_squared):
        with pytest.raises(ValueError, match="alpha must be finite"):
            f(2 * ms.MAX_ANGLE)


def test_a_loop_other_than_1_or_2_and_text_lengths_are_value_errors():
    seg = Segment(0.2, 1.0, 0.2, 1.0, 0.8)
    with pytest.raises(ValueError, match=r"^loop must be 1 or 2, got 3$"):
        seg.rho_squared(0.1, 3)
    with pytest.raises(ValueError):
        ms.check_design("x", 1.0, 0.2, 1.0, 0.8)
    with pytest.raises(ValueError, match=r"^l2 must be finite and > 0, got 0.0$"):
        ms.check_design(np.array([0.2, 0.3]), 1.0, 0.2, 1.0, np.array([0.8, 0.0]))
