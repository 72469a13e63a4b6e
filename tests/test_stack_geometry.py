"""Stack geometry: frames, shared plates, tip pose, cable lengths."""

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tenstack.io.designfile import stack_from_table
from tenstack.kinematics.chain import cable_lengths, plate_centres, tip_pose, world_points
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack

_h = st.floats(0, 1).map(lambda x: 0.0 if x < 1e-9 else x)  # Segment's range policy
seg_st = st.builds(Segment, _h, st.floats(0, 2).map(lambda x: 0.0 if x < 1e-9 else x), _h,
                   st.floats(0.1, 4.5), st.floats(0.1, 4.5))
angles3 = st.lists(st.floats(-1.2, 1.2), min_size=3, max_size=3)


@given(seg_st, angles3)
def test_each_base_plate_is_the_moving_plate_below(seg, alphas):
    stack = Stack.regular(seg, 3)
    pts = world_points(stack, alphas)
    for below, above in itertools.pairwise(pts):
        for u, v in (("d1", "a1"), ("d2", "a2"), ("d0", "a0")):
            np.testing.assert_allclose(above[v], below[u], atol=1e-12)


@given(seg_st, angles3)
def test_tip_pose_and_cable_lengths(seg, alphas):
    stack = Stack.regular(seg, 3)
    x, y, theta = tip_pose(stack, alphas)
    assert theta == pytest.approx(2 * sum(alphas))
    pts = world_points(stack, alphas)
    assert [x, y] == pytest.approx(list(pts[-1]["d0"]), abs=1e-12)
    # the plate of the tip is turned by theta_tip
    d = pts[-1]["d2"] - pts[-1]["d1"]
    assert np.arctan2(d[1], d[0]) == pytest.approx(np.arctan2(np.sin(theta), np.cos(theta)),
                                                   abs=1e-9)
    # cable pieces measured between world points sum to the cable lengths
    left = sum(np.linalg.norm(p["d1"] - p["a1"]) for p in pts)
    right = sum(np.linalg.norm(p["d2"] - p["a2"]) for p in pts)
    assert cable_lengths(stack, alphas) == pytest.approx([left, right], abs=1e-11)


def test_regular_stack_tapers_and_batches():
    seg = Segment(0.2, 1.0, 0.2, 1.0, 0.5)
    stack = Stack.regular(seg, 3)
    assert [s.l1 for s in stack.segments] == pytest.approx([1.0, 0.5, 0.25])
    assert [s.h2 for s in stack.segments] == pytest.approx([1.0, 0.5, 0.25])
    assert stack.free_lengths() == pytest.approx([0.4 * s.home_length for s in stack.segments])
    a = np.zeros((5, 4, 3))
    assert tip_pose(stack, a).shape == (5, 4, 3)
    assert plate_centres(stack, a).shape == (5, 4, 4, 2)


def test_stack_validation():
    seg = Segment(0.2, 1.0, 0.2, 1.0, 0.5)
    with pytest.raises(ValueError, match="l1"):
        Stack((seg, seg), (Springs(),))
    with pytest.raises(ValueError, match="segments"):
        Stack.regular(seg, 0)
    with pytest.raises(ValueError, match="3 joint angles"):
        tip_pose(Stack.regular(seg, 3), [0.0, 0.0])
    with pytest.raises(ValueError, match=r"stack\.bogus"):
        stack_from_table(seg, Springs(), {"bogus": 1})
    assert stack_from_table(seg, Springs(), {"segments": 2}).n == 2
