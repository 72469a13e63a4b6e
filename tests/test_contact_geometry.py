"""Contact geometry: the bodies, alpha_contact (certified) and the gaps of a stack.

The reference here is an independent brute force: the bodies rebuilt from the
paper's points (eqs. 2-5, :func:`tenstack.model.segment.points`), distances by
a dense scan of alpha, written apart from the production code.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tenstack.analysis.contact import alpha_contact, pose_gap
from tenstack.analysis.singularity import singularities
from tenstack.kinematics.bodies import stack_bodies
from tenstack.kinematics.chain import world_points
from tenstack.kinematics.clearance import gaps, inter_segment_checks
from tenstack.model.segment import Segment, points, rho
from tenstack.model.stack import Stack

# ------------------------------------------------------------ brute force

def _bodies(seg, alpha):
    """Base, spine, plate of a segment alone as lists of (p, q) arrays (..., 2), and joints."""
    p = {k: np.asarray(v, float) for k, v in points(*seg.params, alpha).items()}
    base = [(p["a1"], p["a2"])] + ([(p["a0"], p["b0"])] if seg.h1 > 0 else [])
    spine = [(p["b0"], p["c0"])] if seg.h2 > 0 else []
    plate = ([(p["c0"], p["d0"])] if seg.h3 > 0 else []) + [(p["d1"], p["d2"])]
    return [base, spine, plate], {(0, 1): p["b0"], (1, 2): p["c0"],
                                  **({(0, 2): p["b0"]} if seg.h2 == 0 else {})}


def _pt_seg(x, a, b):
    """Distance from x to segment ab and the closest point, for arrays (..., 2)."""
    ab = b - a
    L2 = np.einsum("...i,...i", ab, ab)
    s = np.clip(np.einsum("...i,...i", x - a, ab) / np.where(L2 == 0, 1, L2), 0, 1)
    foot = a + s[..., None] * ab
    return np.linalg.norm(x - foot, axis=-1), foot


def _crosses(a, b, c, d):
    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) \
            - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])
    return (orient(a, b, c) * orient(a, b, d) < 0) & (orient(c, d, a) * orient(c, d, b) < 0)


def _min_distance(seg, alpha, c=0.0):
    """Smallest distance minus the clearance c between bodies that may not touch:
    joined bodies (joint points excluded) keep 0, the others c; 0 - c where two
    bodies that are not joined cross. ``alpha`` may be an array."""
    alpha = np.asarray(alpha, float)
    bodies, joints = _bodies(seg, alpha)
    best = np.full(alpha.shape, np.inf)
    for i in range(3):
        for j in range(i + 1, 3):
            J = joints.get((i, j))
            for x, y in ((i, j), (j, i)):
                for v in (v for s in bodies[x] for v in s):
                    at_joint = J is not None and np.all(np.linalg.norm(v - J, axis=-1) < 1e-12)
                    if at_joint:
                        continue
                    for a, b in bodies[y]:
                        d, foot = _pt_seg(v, a, b)
                        if J is not None:  # the distance to the joint itself never changes
                            d = np.where(np.linalg.norm(foot - J, axis=-1) < 1e-12, np.inf, d)
                        best = np.minimum(best, d - (0.0 if J is not None else c))
            if J is None:
                for a, b in bodies[i]:
                    for p, q in bodies[j]:
                        best = np.where(_crosses(a, b, p, q), -c, best)
    return best


_h = st.one_of(st.just(0.0), st.floats(1e-3, 1))
designs = st.tuples(_h, st.floats(0.05, 2), _h, st.floats(0.2, 2),
                    st.floats(0.05, 1)).map(lambda t: Segment(t[0], t[1], t[2], t[3],
                                                              t[4] * t[3]))


# ------------------------------------------------------------ the paper's facts

def test_unit_design_touches_where_the_cable_piece_has_zero_length():
    seg = Segment(1, 1, 1, 1, 1)
    c = alpha_contact(seg)
    root = 2 * math.atan(math.sqrt(7) - 2)          # eq. (10): -2 atan(2 - sqrt 7)
    assert c.alpha == pytest.approx(root, abs=1e-15)
    assert c.interval[0] <= root <= c.interval[1]
    assert set(c.bodies) == {"base", "plate"} and set(c.feature.split(" on ")) == {"a1", "d1"}
    assert float(rho(*seg.params, c.alpha, 1)) < 1e-7       # d1 on a1
    assert min(abs(r) for r in singularities(seg).loop1 if r > 0) == pytest.approx(c.alpha)


def test_h1_zero_optimum_lies_flat_on_the_base_plate():
    c = alpha_contact(Segment(0, 2, 0, 1, 1))
    assert c.alpha == pytest.approx(math.pi / 2, abs=1e-15)
    assert "base" in c.bodies
    assert c.point[1] == pytest.approx(0, abs=1e-12)
    # thicker bodies stop earlier
    assert alpha_contact(Segment(0, 2, 0, 1, 1), clearance=0.05).alpha < math.pi / 2


@settings(max_examples=80)
@given(designs, st.sampled_from([0.0, 0.01, 0.05]))
def test_alpha_contact_is_the_first_touch_of_a_brute_force_scan(seg, c):
    if _min_distance(seg, 0.0, c) <= 1e-9:
        assert alpha_contact(seg, clearance=c).alpha == 0.0
        return
    ac = alpha_contact(seg, clearance=c)
    scan = np.linspace(0, ac.alpha, 4000, endpoint=False)[1:]
    assert _min_distance(seg, scan, c).min() > -1e-9, (seg, c, ac)
    assert _min_distance(seg, -scan, c).min() > -1e-9, (seg, c, ac)
    if ac.alpha < math.pi:
        assert _min_distance(seg, ac.alpha, c) == pytest.approx(0, abs=1e-8)


@settings(max_examples=15)
@given(designs)
def test_more_clearance_stops_sooner(seg):
    a = [alpha_contact(seg, clearance=c).alpha for c in (0.0, 0.02, 0.1)]
    assert a[0] >= a[1] >= a[2]


@settings(max_examples=40)
@given(designs, st.sampled_from([0.0, 0.05]), st.floats(-2.5, 2.5))
def test_pose_gap_is_the_brute_force_distance(seg, c, alpha):
    g = pose_gap(seg, alpha, c)
    ref = float(_min_distance(seg, alpha, c))
    if ref > -c:                       # no crossing: the same distance
        assert g.gap == pytest.approx(ref, abs=1e-12)
    else:                              # bodies that are not joined cross
        assert g.gap < -c and "crosses" in g.feature


def test_pose_gap_is_zero_at_first_contact_and_positive_before():
    for seg, c in ((Segment(1, 1, 1, 1, 1), 0.0), (Segment(0, 2, 0, 2.5, 0.5), 0.05),
                   (Segment(0.3, 1, 0.2, 1, 0.8), 0.02)):
        ac = alpha_contact(seg, c).alpha
        assert pose_gap(seg, ac, c).gap == pytest.approx(0, abs=1e-9)
        assert min(pose_gap(seg, x, c).gap for x in np.linspace(-ac, ac, 41)[1:-1]) > 0


def test_invalid_clearance_is_refused():
    with pytest.raises(ValueError, match="clearance"):
        alpha_contact(Segment(1, 1, 1, 1, 1), clearance=-1)
    with pytest.raises(ValueError, match="clearance"):
        alpha_contact(Segment(1, 1, 1, 1, 1), clearance=float("nan"))


# ------------------------------------------------------------ the stack

STACKS = [Stack.regular(Segment(0.3, 1, 0.2, 1, 0.8), 3), Stack.regular(Segment(1, 1, 1, 1, 1), 2),
          Stack.regular(Segment(0, 2, 0, 1, 0.5), 4)]


@pytest.mark.parametrize("stack", STACKS)
def test_body_vertices_are_the_papers_points(stack):
    sb = stack_bodies(stack)
    a = np.random.default_rng(1).uniform(-2, 2, (7, stack.n))
    pos, pts = sb.positions(a), world_points(stack, a)
    names = "ABCD"
    for s in range(stack.n):
        for v in ("c0", "d0", "d1", "d2"):
            assert np.abs(pos[:, sb.index(f"{names[s]}.{v}")] - pts[s][v]).max() < 1e-14
        assert np.abs(pos[:, sb.index(f"{names[s]}.b0")] - pts[s]["b0"]).max() < 1e-14


@pytest.mark.parametrize("stack", STACKS)
def test_vertex_derivatives_match_finite_differences(stack):
    sb = stack_bodies(stack)
    a = np.random.default_rng(2).uniform(-1, 1, stack.n)
    _p, J, H = sb.derivatives(a)
    h = 1e-6
    for k in range(stack.n):
        e = np.zeros(stack.n)
        e[k] = h
        fd = (sb.positions(a + e) - sb.positions(a - e)) / (2 * h)
        assert np.abs(fd - J[..., k]).max() < 1e-8
        Jp, Jm = sb.derivatives(a + e)[1], sb.derivatives(a - e)[1]
        assert np.abs((Jp - Jm) / (2 * h) - H[..., k]).max() < 1e-7


def _stack_segments(stack, a):
    """Every body of the stack as (p, q) segments, from the paper's points."""
    pts = world_points(stack, a)
    out = [[(pts[0]["a1"], pts[0]["a2"])] + ([(pts[0]["a0"], pts[0]["b0"])]
                                             if stack.segments[0].h1 > 0 else [])]
    for s, seg in enumerate(stack.segments):
        P = pts[s]
        out.append([(P["b0"], P["c0"])] if seg.h2 > 0 else [])
        plate = ([(P["c0"], P["d0"])] if seg.h3 > 0 else []) + [(P["d1"], P["d2"])]
        if s + 1 < stack.n and stack.segments[s + 1].h1 > 0:
            plate.append((pts[s + 1]["a0"], pts[s + 1]["b0"]))
        out.append(plate)
    return out


@pytest.mark.parametrize("stack", STACKS)
def test_gaps_against_brute_force(stack):
    sb = stack_bodies(stack)
    checks = inter_segment_checks(sb)
    rng = np.random.default_rng(3)
    for a in rng.uniform(-2.5, 2.5, (60, stack.n)):
        g = gaps(checks, sb.positions(a)).gap
        segs = _stack_segments(stack, a)
        for k, (i, j) in enumerate(checks.pairs):
            crossing = any(bool(_crosses(p, q, r, s)) for p, q in segs[i] for r, s in segs[j])
            if crossing:
                assert g[k] < 0
                continue
            ref = min(min(_pt_seg(v, r, s)[0] for v in (p, q) for r, s in segs[j])
                      for p, q in segs[i])
            ref = min(ref, min(_pt_seg(v, p, q)[0] for r, s in segs[j] for v in (r, s)
                               for p, q in segs[i]))
            assert g[k] == pytest.approx(ref, abs=1e-12)


def test_the_unit_stack_curls_into_its_base_plate():
    stack = Stack.regular(Segment(1, 1, 1, 1, 1), 3)
    sb = stack_bodies(stack)
    checks = inter_segment_checks(sb)
    g = gaps(checks, sb.positions(np.full(3, 2.239))).gap
    assert g.min() < 0
    assert gaps(checks, sb.positions(np.zeros(3))).gap.min() > 0


@pytest.mark.parametrize("scale", [1e-50, 1e-20, 1.0, 2.0**40, 1e40])
def test_alpha_contact_is_scale_free(scale):
    """The projection test has no absolute tolerance: angles do not depend on size."""
    for seg, c in ((Segment(1, 1, 1, 1, 1), 0.0), (Segment(0, 2, 0, 1, 1), 0.0),
                   (Segment(0.3, 1, 0.2, 1, 0.8), 0.05), (Segment(1e-12, 1, 1, 1, 1), 0.0)):
        ref = alpha_contact(seg, clearance=c)
        got = alpha_contact(seg.scaled(scale), clearance=c * scale)
        assert got.alpha == pytest.approx(ref.alpha, rel=1e-14), (seg, scale)
        assert got.feature == ref.feature
