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
