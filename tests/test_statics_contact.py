"""Only physically possible poses: contact in the stack statics.

The reference for "no bodies pass through each other" is an independent
brute force written here from the paper's points (eqs. 2-5,
:func:`tenstack.kinematics.chain.world_points`): every pair of line segments of
bodies that are not joined, distance and proper crossing, no production code.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tenstack import statics
from tenstack.kinematics.chain import tip_pose, world_points
from tenstack.model.segment import Segment, rho
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack

UNIT = Segment(1, 1, 1, 1, 1)
SNAPPY = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3, Springs(free_length_ratio=0.65))


def _segments(stack, a):
    """Bodies as lists of (p, q): base, then per segment its spine and plate."""
    pts = world_points(stack, np.asarray(a, float))
    segs = stack.segments
    out = [[(pts[0]["a1"], pts[0]["a2"])] + ([(pts[0]["a0"], pts[0]["b0"])]
                                              if segs[0].h1 > 0 else [])]
    for s, seg in enumerate(segs):
        P = pts[s]
        out.append([(P["b0"], P["c0"])] if seg.h2 > 0 else [])
        plate = ([(P["c0"], P["d0"])] if seg.h3 > 0 else []) + [(P["d1"], P["d2"])]
        if s + 1 < stack.n and segs[s + 1].h1 > 0:
            plate.append((pts[s + 1]["a0"], pts[s + 1]["b0"]))
        out.append(plate)
    return out


def _orient(p, q, r):
    return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])


def _pt_seg(x, a, b):
    ab = b - a
    L2 = float(ab @ ab)
    t = 0.0 if L2 == 0 else min(max(float((x - a) @ ab) / L2, 0.0), 1.0)
    return float(np.linalg.norm(x - (a + t * ab)))


def _worst(stack, a):
    """Smallest distance minus c between bodies that are not joined (< 0 where two
    edges cross properly), by brute force over every pair of edges."""
    bodies = _segments(stack, a)
    joined = {(0, 1)} | {(k, k + 1) for k in range(1, 2 * stack.n)}
    joined |= {(2 * s, 2 * s + 2) for s, seg in enumerate(stack.segments) if seg.h2 == 0}
    worst = math.inf
    for i in range(len(bodies)):
        for j in range(i + 1, len(bodies)):
            if (i, j) in joined:
                continue
            for a1, b1 in bodies[i]:
                for a2, b2 in bodies[j]:
                    o = (_orient(a1, b1, a2), _orient(a1, b1, b2), _orient(a2, b2, a1),
                         _orient(a2, b2, b1))
                    if o[0] * o[1] < 0 and o[2] * o[3] < 0:  # a proper crossing: how deep
                        L1, L2 = np.linalg.norm(b1 - a1), np.linalg.norm(b2 - a2)
                        depth = min(abs(o[0]) / L1, abs(o[1]) / L1, abs(o[2]) / L2,
                                    abs(o[3]) / L2)
                        worst = min(worst, -depth - stack.clearance)
                        continue
                    d = min(_pt_seg(a1, a2, b2), _pt_seg(b1, a2, b2), _pt_seg(a2, a1, b1),
                            _pt_seg(b2, a1, b1))
                    worst = min(worst, d - stack.clearance)
    return worst


def test_unit_design_ends_in_contact_not_through_its_base():
    stack = Stack.regular(UNIT, 3)
    eq = statics.equilibrium(stack, tensions=(0.5, 0.0))
    assert eq.success and eq.stable and eq.feasible
    assert np.abs(eq.alphas).max() <= statics.model(stack).stops.max() + 1e-12
    assert np.abs(eq.alphas).max() < 2.0  # not the pose through the base plate (2.239)
    assert eq.contacts and all(c.force > 0 for c in eq.contacts)
    assert statics.kkt_residual(stack, eq) <= 1e-9
    assert _worst(stack, eq.alphas) >= -1e-9
    d = eq.to_dict()
    assert {"feasible", "contacts", "min_clearance"} <= set(d)
    assert set(d["contacts"][0]) >= {"bodies", "point", "force"}


@pytest.mark.slow
def test_readme_trajectory_released_stays_above_the_base_plate():
    up = np.linspace(0, 1.2, 200)
    cmds = np.column_stack([np.concatenate([up, up[-2::-1]]), np.zeros(399)])
    tr = statics.trajectory(SNAPPY, cmds)
    assert tr.success and tr.feasible.all()
    assert tr.tips[-1, 1] > 0  # the tip ends above the base plate
    for i in range(0, 399, 7):
        assert _worst(SNAPPY, tr.alphas[i]) >= -1e-9
    assert any(e.kind == "onset" for e in tr.events)


@pytest.mark.slow
@settings(max_examples=20, derandomize=True, deadline=None)
@given(st.floats(0.05, 1.0), st.floats(0.3, 1.5), st.floats(0.05, 1.0), st.floats(0.5, 1.0),
       st.floats(0.0, 0.05), st.floats(0, 1.5), st.floats(0, 1.5), st.integers(2, 3),
       st.sampled_from(["linear", "tension-only"]))
def test_no_reported_feasible_pose_passes_through_a_body(h1, h2, h3, lam, c, t1, t2, n, law):
    seg = Segment(h1, h2, h3, 1.0, lam)
    stack = Stack.regular(seg, n, Springs(law=law), clearance=c)
    eq = statics.equilibrium(stack, tensions=(t1, t2))
    if not eq.success:
        return
    assert eq.feasible
    assert _worst(stack, eq.alphas) >= -1e-9
    assert statics.kkt_residual(stack, eq) <= 1e-9
    assert all(f >= 0 for f in eq.multipliers)


def test_nothing_touches_nothing_changes():
    """Far from contact the results are those of the smooth model: the README's example."""
    stack = Stack.regular(Segment(0.2, 1, 0.2, 1, 0.8), 3)
    eq = statics.equilibrium(stack, tensions=(0.6, 0.2), tip_force=(0, -0.1))
    assert not eq.contacts and eq.feasible and eq.min_clearance > 0
    np.testing.assert_array_equal(eq.alphas, [0.19486581229189176, 0.2401652238609368,
                                              0.25640364862627335])


def test_tension_only_springs_go_slack_below_their_free_length():
    seg = Segment(0.2, 1, 0.2, 1, 0.8)
    lin = Stack.regular(seg, 1, Springs(free_length_ratio=0.9))
    ton = Stack.regular(seg, 1, Springs(free_length_ratio=0.9, law="tension-only"))
    a = np.array([0.6])
    r = [float(rho(*seg.params, 0.6, j)) for j in (1, 2)]
    l0 = 0.9 * seg.home_length
    assert r[0] < l0 < r[1]  # spring 1 short, spring 2 long
    _, g_lin, h_lin = statics.potential(lin, a)
    _, g_ton, h_ton = statics.potential(ton, a)
    d1 = float((rho(*seg.params, 0.6 + 1e-7, 1) - rho(*seg.params, 0.6 - 1e-7, 1)) / 2e-7)
    # the slack spring's force (rho1 - l0) rho1' is gone; the taut one is unchanged
    assert g_lin[0] - g_ton[0] == pytest.approx((r[0] - l0) * d1, rel=1e-6)
    eq = statics.equilibrium(ton, tensions=(0.3, 0.0))
    assert eq.success and statics.kkt_residual(ton, eq) <= 1e-9
    assert len(eq.short_springs) == 2 and len(eq.short_springs[0]) == 1
    assert h_ton.shape == h_lin.shape


@pytest.mark.slow
def test_all_searches_the_whole_range_in_mirror_pairs():
    stack = Stack.regular(Segment(1, 1, 1, 1, 0.7), 3)
    eqs = statics.equilibria(stack, tensions=(0.0, 0.0), starts=256)
    assert eqs.starts == 256 and eqs.reason
    keys = {tuple(np.round(e.alphas, 7)) for e in eqs}
    for e in eqs:
        assert e.feasible and statics.kkt_residual(stack, e) <= 1e-9
        assert tuple(np.round(-e.alphas, 7)) in keys  # its mirror image is listed too
    assert any(np.abs(e.alphas).max() > math.pi / 2 - 0.3 for e in eqs)
    wide = statics.equilibria(stack, tensions=(0.0, 0.0), starts=256, include_infeasible=True)
    assert len(wide) >= len(eqs) and any(not e.feasible for e in wide)


def test_all_runs_in_bounded_memory_for_ten_segments():
    stack = Stack.regular(Segment(0.2, 1, 0.2, 1, 0.95), 10)
    eqs = statics.equilibria(stack, tensions=(0.3, 0.1), starts=32)
    assert eqs.starts == 32 and len(eqs) >= 1
    assert all(statics.kkt_residual(stack, e) <= 1e-9 for e in eqs)


def _pair_gap(stack, a, names):
    """Smallest distance minus c between the two named bodies (brute force, as _worst)."""
    order = ["base"] + [f"{x} {b}" for x in "ABCDEFGHIJ"[:stack.n] for b in ("spine", "plate")]
    bodies = _segments(stack, a)
    i, j = (order.index(nm) for nm in names)
    worst = math.inf
    for a1, b1 in bodies[i]:
        for a2, b2 in bodies[j]:
            o = (_orient(a1, b1, a2), _orient(a1, b1, b2), _orient(a2, b2, a1), _orient(a2, b2, b1))
            if o[0] * o[1] < 0 and o[2] * o[3] < 0:  # crossing: how deep
                L1, L2 = np.linalg.norm(b1 - a1), np.linalg.norm(b2 - a2)
                worst = min(worst, -min(abs(o[0]) / L1, abs(o[1]) / L1, abs(o[2]) / L2,
                                        abs(o[3]) / L2) - stack.clearance)
                continue
            d = min(_pt_seg(a1, a2, b2), _pt_seg(b1, a2, b2), _pt_seg(a2, a1, b1),
                    _pt_seg(b2, a1, b1))
            worst = min(worst, d - stack.clearance)
    return worst


def _ramp(hi, n, back=False, right=0.0):
    up = np.linspace(0, hi, n)
    left = np.concatenate([up, up[-2::-1]]) if back else up
    return np.column_stack([left, right * left / hi])


@pytest.mark.parametrize("stack, cmds", [
    (SNAPPY, _ramp(1.2, 121, back=True)),
    (Stack.regular(Segment(0.3, 1, 0.4, 1, 0.7), 3, clearance=0.03), _ramp(1.5, 61, right=0.4)),
    (Stack.regular(Segment(0, 1, 0, 1, 1), 3), _ramp(3.0, 31)),
    (Stack.regular(UNIT, 3), _ramp(1.5, 61)),
])
@pytest.mark.slow
def test_contact_events_are_located_to_the_bisection_tolerance(stack, cmds):
    """Along a branch an onset or release is located like a snap-through (bisection to
    1e-9 in s): at the event's pose, on the side without the contact, the two bodies
    are at distance c (or the segment at its stop) to 1e-9, by brute-force geometry."""
    m = statics.model(stack)
    tr = statics.trajectory(stack, cmds)
    assert tr.success and tr.events
    snapped = {(s.step, s.s) for s in tr.snaps}
    along = [e for e in tr.events if (e.step, e.s) not in snapped]
    assert along
    for e in along:
        a = np.array(e.alphas)
        if "(segment " in e.feature:  # a stop inside one segment
            i = "ABCDEFGHIJ".index(e.feature[-2])
            assert abs(abs(a[i]) - m.stops[i]) <= 1e-9, e
        else:
            assert abs(_pair_gap(stack, a, e.bodies)) <= 1e-9, e
        # the s is not that of a halved step: no short binary fraction
        assert (e.s * 2**20) % 1 != 0, e


#: SNAPPY after its first snap: segment C rests on its stop (d1 on a1a2), A and B free
AT_STOP = (0.22, 0.0)


def _held_at_stop(stack, load, a0, free=(0, 1), tol=1e-13):
    """The equilibrium with segment C held at its stop, by the test's own Newton on the
    free joints (Pi's gradient and Hessian from statics.potential): no contact code."""
    a = np.array(a0, float)
    f = list(free)
    for _ in range(50):
        _, g, h = statics.potential(stack, a, AT_STOP, load[:2], load[2])
        if np.abs(g[f]).max() <= tol:
            return a
        a[f] -= np.linalg.solve(h[np.ix_(f, f)], g[f])
    raise AssertionError("Newton on the free joints did not converge")


def test_compliance_at_a_stop_matches_load_increments_with_the_stop_held():
    m = statics.model(SNAPPY)
    eq = statics.equilibrium(SNAPPY, tensions=AT_STOP)
    assert eq.success and eq.stable and [type(c).__name__ for c in eq.constraints] == ["Stop"]
    assert eq.alphas[2] == pytest.approx(m.stops[2], abs=1e-12) and eq.contacts[0].force > 0
    comp = statics.compliance(SNAPPY, eq)
    assert comp.success and comp.rank == 2  # the stop locks alpha_C
    h = 1e-6
    cols, cols_own = [], []
    for k in range(3):
        w = np.zeros(3)
        w[k] = h
        tips, own = [], []
        for sgn in (1, -1):
            e = statics.equilibrium(SNAPPY, tensions=AT_STOP, tip_force=sgn * w[:2],
                                    tip_moment=sgn * w[2], start=eq.alphas)
            assert e.constraints == eq.constraints  # the stop holds under a small load
            tips.append(e.tip)
            own.append(tip_pose(SNAPPY, _held_at_stop(SNAPPY, sgn * w, eq.alphas)))
        cols.append((tips[0] - tips[1]) / (2 * h))
        cols_own.append((own[0] - own[1]) / (2 * h))
    np.testing.assert_allclose(comp.compliance, np.array(cols).T, rtol=1e-5, atol=1e-7)
    np.testing.assert_allclose(comp.compliance, np.array(cols_own).T, rtol=1e-5, atol=1e-7)


def test_critical_load_at_a_stop_agrees_with_a_direct_eigenvalue_scan():
    """A tip moment ramped at the stop: the critical load is where the Hessian of Pi on
    the free joints (the stop held: a linear constraint, no curvature) loses
    definiteness, by a scan of the test's own equilibria."""
    direction = (0.0, 0.0, 1.0)
    crit = statics.critical_load(SNAPPY, tensions=AT_STOP, direction=direction)
    assert crit.success and crit.load > 0
    assert [type(c).__name__ for c in crit.equilibrium.constraints] == ["Stop"]
    loads = np.linspace(0, 1.05 * crit.load, 106)
    prev = statics.equilibrium(SNAPPY, tensions=AT_STOP).alphas
    lam_min = []
    for lam in loads:
        load = np.array([0.0, 0.0, lam])
        try:
            a = _held_at_stop(SNAPPY, load, prev)
        except (AssertionError, np.linalg.LinAlgError):
            lam_min.append(-1.0)  # the branch is gone (fold)
            continue
        h = statics.potential(SNAPPY, a, AT_STOP, (0.0, 0.0), lam)[2][:2, :2]
        w = np.linalg.eigvalsh(h)[0]
        # the stop still pushes (else the scan left the contact branch)
        _, g, _ = statics.potential(SNAPPY, a, AT_STOP, (0.0, 0.0), lam)
        if np.abs(a - prev).max() > 0.1 or g[2] >= 0:
            lam_min.append(-1.0)
        else:
            lam_min.append(w)
            prev = a
    lam_min = np.array(lam_min)
    first_bad = loads[np.argmax(lam_min <= 0)]
    assert abs(first_bad - crit.load) <= loads[1] - loads[0] + 1e-12
    assert crit.equilibrium.min_eigenvalue < 1e-2 * lam_min[0]
    assert statics.kkt_residual(SNAPPY, crit.equilibrium) <= 1e-9
    # the package's reduced Hessian is the free joints' one where only a stop is active
    e0 = statics.equilibrium(SNAPPY, tensions=AT_STOP)
    assert e0.min_eigenvalue == pytest.approx(lam_min[0], rel=1e-9)


def test_compliance_with_a_plate_on_a_plate_matches_load_increments():
    """A touch between segments (A's plate on C's): the contact's curvature enters the
    Hessian of the Lagrangian; the increments keep the touch (its force stays > 0)."""
    eq = statics.equilibrium(SNAPPY, tensions=(0.5, 0.0))
    assert eq.success and eq.stable and [type(c).__name__ for c in eq.constraints] == ["Touch"]
    comp = statics.compliance(SNAPPY, eq)
    assert comp.success and comp.rank == 2
    h = 1e-6
    cols = []
    for k in range(3):
        w = np.zeros(3)
        w[k] = h
        tips = []
        for sgn in (1, -1):
            e = statics.equilibrium(SNAPPY, tensions=(0.5, 0.0), tip_force=sgn * w[:2],
                                    tip_moment=sgn * w[2], start=eq.alphas)
            assert e.constraints == eq.constraints and e.multipliers[0] > 0
            assert abs(_pair_gap(SNAPPY, e.alphas, e.contacts[0].bodies)) <= 1e-9
            tips.append(e.tip)
        cols.append((tips[0] - tips[1]) / (2 * h))
    np.testing.assert_allclose(comp.compliance, np.array(cols).T, rtol=1e-5, atol=1e-7)
    # without the contact's curvature the formula would be off
    m = statics.model(SNAPPY)
    from tenstack.statics.equilibria import state_of
    from tenstack.statics.stability import null_space

    st = state_of(m, eq)
    Z = null_space(st.rows())
    JZ = st.ev.jac @ Z
    flat = JZ @ np.linalg.inv(Z.T @ st.ev.hess @ Z) @ JZ.T
    assert np.abs(flat - comp.compliance).max() > 1e-3 * np.abs(comp.compliance).max()
