"""Physics of the stack driven by two cables (issue 4, item 7).

Finite differences appear here only, to check the analytic derivatives.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize

from tenstack import statics
from tenstack.analysis.energy import energy
from tenstack.kinematics.chain import cable_lengths, plate_centres, tip_pose
from tenstack.model.segment import Segment, drho, rho, rho_squared
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.continuation import Tracker
from tenstack.statics.model import evaluate
from tenstack.statics.solvers import State
from tenstack.statics.stability import tolerance

#: a stable-home design (k1 = k2): home is a strict minimum of E
GOOD = Segment(0.2, 1.0, 0.2, 1.0, 0.8)
#: a design whose segments snap past their singular angle one after another
SNAPPY = Segment(0.6, 0.25, 0.7, 1.0, 0.5)
SNAPPY_SPRINGS = Springs(free_length_ratio=0.65)

#: a link length in [0, 1]; a draw below 1e-9 is 0 (the range policy refuses a
#: nonzero length below 1e-13 of the largest, and such a link is 0 physically)
link = st.floats(0, 1).map(lambda x: 0.0 if x < 1e-9 else x)
seg_st = st.builds(Segment, link, st.floats(0.2, 2), link, st.floats(0.3, 2), st.floats(0.3, 2))
springs_st = st.builds(Springs, st.floats(0.2, 3), st.floats(0.2, 3), st.floats(0, 0.9))
angles = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)
tension = st.floats(0, 2)
force = st.floats(-1, 1)


def fd_grad(f, x, h=1e-6):
    x = np.asarray(x, float)
    return np.array([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))])


@given(seg_st, springs_st, angles, tension, tension, force, force, force)
def test_gradient_and_hessian_match_finite_differences(seg, springs, alphas, t1, t2, fx, fy, mo):
    stack = Stack.regular(seg, 3, springs)
    args = ((t1, t2), (fx, fy), mo)
    L = cable_lengths(stack, alphas)
    if np.min([rho(*s.params, a, j) for s in stack.segments for a in alphas for j in (1, 2)]) \
            < 0.05:
        return  # rho' is singular at a zero-length piece
    pi, grad, hess = statics.potential(stack, alphas, *args)
    # Pi from the public geometry, independently of the kernel
    E = sum(float(energy(s, sp, a)) for s, sp, a in zip(stack.segments, stack.springs, alphas,
                                                        strict=True))
    tip = tip_pose(stack, alphas)
    assert pi == pytest.approx(E + t1 * L[0] + t2 * L[1] - fx * tip[0] - fy * tip[1]
                               - mo * tip[2], rel=1e-12, abs=1e-12)
    g_fd = fd_grad(lambda a: statics.potential(stack, a, *args)[0], alphas)
    np.testing.assert_allclose(grad, g_fd, rtol=1e-6, atol=1e-6)
    h_fd = np.array([fd_grad(lambda a, i=i: statics.potential(stack, a, *args)[1][i], alphas)
                     for i in range(3)])
    np.testing.assert_allclose(hess, h_fd, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(hess, hess.T, atol=1e-12)


@given(seg_st, angles)
def test_tip_jacobian_and_hessian(seg, alphas):
    stack = Stack.regular(seg, 3)
    tip, jac, hess = statics.tip_derivatives(stack, alphas)
    np.testing.assert_allclose(tip, tip_pose(stack, alphas), atol=1e-12)
    j_fd = fd_grad(lambda a: tip_pose(stack, a), alphas).T
    np.testing.assert_allclose(jac, j_fd, atol=1e-7)
    for c in range(3):
        h_fd = fd_grad(lambda a, c=c: statics.tip_derivatives(stack, a)[1][c], alphas)
        np.testing.assert_allclose(hess[c], h_fd, atol=1e-6)


@given(seg_st, springs_st, st.floats(-1.2, 1.2))
def test_one_segment_stack_is_the_segment_model(seg, springs, a):
    """Pi' of a one-segment stack = E' of eq. (11) (energy(order=1)) plus tau rho'."""
    stack = Stack((seg,), (springs,))
    if min(float(rho(*seg.params, a, 1)), float(rho(*seg.params, a, 2))) < 0.05:
        return
    t1, t2 = 0.3, 0.7
    _pi, grad, hess = statics.potential(stack, [a], (t1, t2))
    d1 = [float(drho(*seg.params, a, j)) for j in (1, 2)]
    assert grad[0] == pytest.approx(float(energy(seg, springs, a, order=1)) + t1 * d1[0]
                                    + t2 * d1[1], rel=1e-10, abs=1e-10)
    # Hess: E'' plus tau rho'', with rho'' = (g'' - 2 rho'^2) / (2 rho)
    d2 = [(float(rho_squared(*seg.params, a, j, 2)) - 2 * d1[j - 1] ** 2)
          / (2 * float(rho(*seg.params, a, j))) for j in (1, 2)]
    assert hess[0, 0] == pytest.approx(float(energy(seg, springs, a, order=2)) + t1 * d2[0]
                                       + t2 * d2[1], rel=1e-9, abs=1e-9)


def test_one_segment_equilibrium_solves_the_segment_equation():
    seg, springs = GOOD, Springs(1.0, 1.7)  # k1 != k2: home is not an equilibrium
    stack = Stack((seg,), (springs,))
    rest = statics.equilibrium(stack, tensions=(0.0, 0.0))
    root = optimize.brentq(lambda a: float(energy(seg, springs, a, order=1)), -0.7, 0.7,
                           xtol=1e-15)
    assert rest.success and rest.stable
    assert rest.alphas[0] == pytest.approx(root, abs=1e-12)
    eq = statics.equilibrium(stack, tensions=(0.4, 0.0))
    r = float(energy(seg, springs, eq.alphas[0], order=1)) + 0.4 * float(
        drho(*seg.params, eq.alphas[0], 1))
    assert abs(r) <= 1e-9


@pytest.mark.parametrize("seg", [GOOD, Segment(0, 1, 0, 1, 1), Segment(0.3, 0.5, 0.3, 1, 1)])
def test_zero_tension_leaves_a_stable_home_where_it_stands(seg):
    stack = Stack.regular(seg, 3)
    eq = statics.equilibrium(stack, tensions=(0.0, 0.0))
    assert eq.success and eq.stable and not eq.snaps
    assert np.abs(eq.alphas).max() <= 1e-12
    assert eq.tip[:2] == pytest.approx(tip_pose(stack, [0, 0, 0])[:2], abs=1e-12)
    # and in length control, at the home cable lengths
    eq = statics.equilibrium(stack, lengths=cable_lengths(stack, [0, 0, 0]))
    assert eq.success and eq.stable and np.abs(eq.alphas).max() <= 1e-9
    assert eq.tensions == pytest.approx([0, 0], abs=1e-9)


@pytest.mark.parametrize("tensions", [(0.5, 0.0), (0.6, 0.2), (0.1, 0.9), (1.0, 0.7)])
@pytest.mark.parametrize("load", [((0.0, 0.0), 0.0), ((0.2, -0.3), 0.1)])
def test_length_control_tensions_equal_tension_control(tensions, load):
    """Hold the cables at the lengths a tension command gives: the same tensions."""
    stack = Stack.regular(GOOD, 3)
    et = statics.equilibrium(stack, tensions=tensions, tip_force=load[0], tip_moment=load[1])
    assert et.success and et.stable
    assert statics.kkt_residual(stack, et) <= 1e-9
    el = statics.equilibrium(stack, lengths=et.lengths, tip_force=load[0], tip_moment=load[1])
    assert el.success and el.stable, el.reason
    assert statics.kkt_residual(stack, el) <= 1e-9
    np.testing.assert_allclose(el.alphas, et.alphas, atol=1e-8)
    np.testing.assert_allclose(el.tensions, et.tensions, atol=1e-7)


@settings(max_examples=25)
@given(springs_st, tension, tension, force, force)
def test_every_reported_equilibrium_is_stationary(springs, t1, t2, fx, fy):
    stack = Stack.regular(GOOD, 3, springs)
    eq = statics.equilibrium(stack, tensions=(t1, t2), tip_force=(0.3 * fx, 0.3 * fy))
    assert eq.success, eq.reason
    assert statics.kkt_residual(stack, eq) <= 1e-9
    assert eq.stable
    el = statics.equilibrium(stack, lengths=cable_lengths(stack, [0.3 * fx, 0.2, -0.1 * fy]))
    assert el.success, el.reason
    assert statics.kkt_residual(stack, el) <= 1e-9
    assert np.all(el.tensions >= 0)
    assert np.all(cable_lengths(stack, el.alphas) <= el.commanded + 1e-12)


def test_all_equilibria_are_stationary_with_their_stability():
    stack = Stack.regular(Segment(1, 1, 1, 1, 0.5), 3)  # unstable home
    eqs = statics.equilibria(stack, tensions=(0.0, 0.0), starts=128)
    assert any(not e.stable for e in eqs) and any(e.stable for e in eqs)
    home = [e for e in eqs if np.abs(e.alphas).max() < 1e-9]
    assert len(home) == 1 and not home[0].stable
    for e in eqs:
        assert e.feasible and statics.kkt_residual(stack, e) <= 1e-9
        if not e.contacts:  # in contact, stability is on the contacts' tangent space
            w = np.linalg.eigvalsh(statics.potential(stack, e.alphas)[2])
            assert e.stable == bool(w.min() > 0)
    assert len({tuple(np.round(e.alphas, 6)) for e in eqs}) == len(eqs)  # deduplicated
    eql = statics.equilibria(Stack.regular(GOOD, 3), lengths=(2.6, 4.2), starts=32)
    assert eql and all(statics.kkt_residual(Stack.regular(GOOD, 3), e) <= 1e-9 for e in eql)


def test_start_independence_where_unique():
    stack = Stack.regular(GOOD, 3)
    cmd = {"tensions": (0.4, 0.1), "tip_force": (0.1, -0.2)}
    eqs = statics.equilibria(stack, **cmd, bound=1.0, starts=64)
    assert len(eqs) == 1  # unique in the box
    ref = statics.equilibrium(stack, **cmd)
    rng = np.random.default_rng(1)
    for start in rng.uniform(-0.8, 0.8, (8, 3)):
        e = statics.equilibrium(stack, **cmd, start=start)
        np.testing.assert_allclose(e.alphas, ref.alphas, atol=1e-10)


def test_critical_load_agrees_with_a_direct_eigenvalue_scan():
    stack = Stack.regular(GOOD, 3)
    tau = (0.3, 0.0)
    direction = (0.0, -1.0, 0.0)
    crit = statics.critical_load(stack, tensions=tau, direction=direction)
    assert crit.success and crit.load > 0
    # scan: follow the equilibrium by hand, smallest Hessian eigenvalue at each load
    loads = np.linspace(0, 1.05 * crit.load, 106)
    prev = statics.equilibrium(stack, tensions=tau).alphas
    lam_min = []
    for lam in loads:
        e = statics.equilibrium(stack, tensions=tau, tip_force=(0.0, -lam), start=prev)
        w = np.linalg.eigvalsh(statics.potential(stack, e.alphas, tau, (0.0, -lam))[2])[0]
        if not e.success or np.abs(e.alphas - prev).max() > 0.1:
            lam_min.append(-1.0)  # the branch is gone (fold)
        else:
            lam_min.append(w)
            prev = e.alphas
    lam_min = np.array(lam_min)
    first_bad = loads[np.argmax(lam_min <= 0)]
    assert abs(first_bad - crit.load) <= loads[1] - loads[0] + 1e-12
    # at a fold the eigenvalue goes like sqrt(load* - load): 1e-12 in load is 1e-6 here
    assert crit.equilibrium.min_eigenvalue < 1e-2 * lam_min[0]
    assert statics.kkt_residual(stack, crit.equilibrium) <= 1e-9


def test_snap_through_is_found_and_located():
    stack = Stack.regular(SNAPPY, 3, SNAPPY_SPRINGS)
    T = np.linspace(0, 1.2, 121)
    up = statics.trajectory(stack, np.stack([T, 0 * T], axis=1))
    assert up.success and up.stable.all()
    assert len(up.snaps) >= 1
    m = statics.model(stack)
    for s in up.snaps:
        assert s.kind == "snap-through"
        tau = np.array(s.command[:2])
        # the branch before is free of contact: its smooth Hessian is the reduced one
        assert statics.feasibility(m, np.array(s.alphas_before)).min_clearance > 0
        w_before = np.linalg.eigvalsh(statics.potential(stack, s.alphas_before, tau)[2])[0]
        # the snap lands in contact (a segment at its stop or a plate on another), on a
        # strict minimum of the contacts' tangent space: released there under the fold
        # command the mechanism stays (its smooth Hessian need not be positive there)
        landed = statics.equilibrium(stack, tensions=tau, start=s.alphas_after)
        assert landed.stable and landed.contacts and landed.feasible
        np.testing.assert_allclose(landed.alphas, s.alphas_after, atol=1e-9)
        assert w_before < 1e-3 < landed.min_eigenvalue  # the tracked branch ends at a fold
        assert up.stable[s.step] and up.feasible[s.step]
        assert np.abs(np.array(s.alphas_after) - s.alphas_before).max() > 0.05
    # each snap carries one segment past its singular angle
    assert {c.name for c in up.crossings} == {"A", "B", "C"}
    assert all(c.direction == "out" and c.alpha_sing == pytest.approx(m.alpha_sing[c.segment])
               for c in up.crossings)
    for i in range(len(T)):
        eq = statics.Equilibrium(
            alphas=up.alphas[i], tensions=up.tensions[i], lengths=up.lengths[i],
            tip=up.tips[i], energy=0.0, potential=0.0, stable=True, success=True, reason="",
            mode="tension", tip_force=(0.0, 0.0), tip_moment=0.0,
            constraints=up.constraints[i], multipliers=up.multipliers[i])
        assert statics.kkt_residual(stack, eq) <= 1e-9


def test_zero_length_cable_piece_at_contact():
    """rho1 = 0 at alpha = pi/6 is where d1 lands on a1 (alpha_contact): pulled
    beyond, the segments stay pressed against that contact, the KKT conditions
    hold with the one-sided rho' and a contact force >= 0."""
    stack = Stack.regular(Segment(0, 1, 0, 1, 1), 3)
    m = statics.model(stack)
    assert m.stops == pytest.approx(math.pi / 6, abs=1e-15)
    T = np.linspace(0, 3, 31)
    tr = statics.trajectory(stack, np.stack([T, 0 * T], axis=1))
    assert tr.success and tr.ok.all() and tr.feasible.all() and tr.stable.all()
    assert tr.in_contact[-1] and any(e.kind == "onset" for e in tr.events)
    eq = statics.equilibrium(stack, tensions=(3.0, 0.0))
    assert eq.success and eq.stable and eq.feasible and eq.contacts
    assert statics.kkt_residual(stack, eq) <= 1e-9
    assert all(c.force > 0 for c in eq.contacts)
    at_stop = np.isclose(np.abs(eq.alphas), m.stops, atol=1e-12)
    assert at_stop.any()
    assert min(float(rho(*s.params, a, 1)) for s, a in zip(stack.segments, eq.alphas[at_stop],
                                                             strict=False)) <= 1e-12


def test_invalid_commands_raise():
    stack = Stack.regular(GOOD, 3)
    with pytest.raises(ValueError, match="cannot push"):
        statics.equilibrium(stack, tensions=(-0.1, 0.0))
    with pytest.raises(ValueError, match="exactly one"):
        statics.equilibrium(stack, tensions=(0.1, 0.0), lengths=(3.0, 3.0))
    with pytest.raises(ValueError, match="lengths"):
        statics.equilibrium(stack, lengths=(0.0, 3.0))
    with pytest.raises(ValueError, match="mode"):
        statics.trajectory(stack, [[0, 0]], mode="bogus")  # type: ignore[arg-type]


def test_unreachable_lengths_fail_with_a_reason():
    eq = statics.equilibrium(Stack.regular(GOOD, 3), lengths=(1.5, 1.5))
    assert not eq.success and "cannot be reached" in eq.reason
    assert eq.failure.message == eq.reason and statics.Reason.UNREACHABLE in eq.failure.reasons
    import json

    json.dumps(eq.to_dict(), allow_nan=False)  # a failed result is still valid JSON


def test_compliance_matches_load_increments():
    stack = Stack.regular(GOOD, 3)
    eq = statics.equilibrium(stack, tensions=(0.4, 0.1))
    comp = statics.compliance(stack, eq)
    assert comp.success and comp.rank == 3
    np.testing.assert_allclose(comp.compliance @ comp.stiffness, np.eye(3), atol=1e-9)
    h = 1e-6
    cols = []
    for k in range(3):
        w = np.zeros(3)
        w[k] = h
        tips = [statics.equilibrium(stack, tensions=(0.4, 0.1), tip_force=sgn * w[:2],
                                    tip_moment=sgn * w[2], start=eq.alphas).tip for sgn in (1, -1)]
        cols.append((tips[0] - tips[1]) / (2 * h))
    np.testing.assert_allclose(comp.compliance, np.array(cols).T, rtol=1e-5, atol=1e-7)
    # length control with the left cable taut: one direction locked, the rest compliant
    el = statics.equilibrium(stack, lengths=eq.lengths)
    cl = statics.compliance(stack, el)
    assert cl.success and cl.rank == 3 - len(el.active)


def test_curvature_of_identical_segments_is_their_circle():
    seg = Segment(0.2, 1.0, 0.2, 1.0, 1.0)  # l1 = l2: every segment identical
    stack = Stack.regular(seg, 3)
    for a in (0.05, 0.3, -0.6):
        c = statics.curvature(stack, [a, a, a])
        chord = float(np.linalg.norm(seg.points(a)["d0"]))
        assert float(c.radius) == pytest.approx(chord / (2 * abs(math.sin(a))), rel=1e-10)
        assert float(c.rms) <= 1e-12
        assert np.sign(float(c.curvature)) == np.sign(a)  # left bend for alpha > 0
        centre = np.asarray(c.centre)
        d = np.linalg.norm(plate_centres(stack, [a, a, a]) - centre, axis=-1)
        np.testing.assert_allclose(d, float(c.radius), rtol=1e-10)
    straight = statics.curvature(stack, [0.0, 0.0, 0.0])
    assert math.isinf(float(straight.radius)) and float(straight.curvature) == 0.0
    batch = statics.curvature(stack, np.full((4, 2, 3), 0.2))
    assert batch.radius.shape == (4, 2)


def test_workspace_is_the_tracked_stable_set():
    stack = Stack.regular(GOOD, 3)
    ws = statics.workspace(stack, "tension", (0, 1), (0, 1), (5, 4))
    assert ws.tips.shape == (5, 4, 3) and ws.stable.all()
    assert ws.alphas[0, 0] == pytest.approx([0, 0, 0], abs=1e-12)
    for i in range(5):
        for j in range(4):
            e = statics.equilibrium(stack, tensions=(ws.grid[0][i], ws.grid[1][j]))
            np.testing.assert_allclose(ws.alphas[i, j], e.alphas, atol=1e-9)
    # symmetric design: swapping the cables mirrors the tip
    mirror = statics.equilibrium(stack, tensions=(0, ws.grid[0][1]))
    np.testing.assert_allclose(ws.tips[1, 0, :2], [-mirror.tip[0], mirror.tip[1]], atol=1e-9)
    home = float(cable_lengths(stack, [0, 0, 0])[0])
    # the right cable must pay out about what the left one reels in (L1 + L2 ~ const)
    wl = statics.workspace(stack, "length", (home - 0.4, home), (home + 0.45, home + 0.85),
                           (3, 3))
    assert wl.ok.all() and wl.stable.all()
    for i in range(3):
        for j in range(3):
            assert np.all(wl.lengths[i, j] <= np.array([wl.grid[0][i], wl.grid[1][j]]) + 1e-12)


def test_symmetric_pretension_is_indeterminate_in_length_control():
    """Equal tensions keep a symmetric stack straight; at those lengths any equal
    pretension balances it (the taut cables' gradients are parallel), so length
    control reports the pose with zero multipliers."""
    stack = Stack.regular(GOOD, 3)
    et = statics.equilibrium(stack, tensions=(1.0, 1.0))
    assert np.abs(et.alphas).max() <= 1e-12
    el = statics.equilibrium(stack, lengths=et.lengths)
    assert np.abs(el.alphas).max() <= 1e-9 and statics.kkt_residual(stack, el) <= 1e-9


@pytest.mark.slow
def test_trajectory_through_three_snap_throughs_and_back():
    # a latching design: the curvature fit met a singular Gauss-Newton system on this path
    from tenstack.model.segment import Segment as _Segment

    stack = Stack.regular(_Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3, Springs(free_length_ratio=0.65))
    up = np.linspace(0, 1.2, 200)
    cmds = np.column_stack([np.concatenate([up, up[-2::-1]]), np.zeros(399)])
    tr = statics.trajectory(stack, cmds, "tension")
    # three snaps on the way up; on the way back (it latches) the curled stack's free
    # branch ends at a fold and A's plate drops 0.014 rad onto C's: a fourth snap,
    # into contact (a descent once made that jump at a halved step, unrecorded)
    assert len(tr.snaps) == 4 and tr.success
    last = tr.snaps[-1]
    assert last.step > 199 and 1e-3 < np.abs(np.subtract(last.alphas_after,
                                                         last.alphas_before)).max() < 0.02
    assert any(e.step == last.step and e.s == last.s and e.kind == "onset" for e in tr.events)
    assert np.all(np.isfinite(tr.radius) | np.isinf(tr.radius))


def _stable_alike(stack, eq, tr, tol):
    """The equilibrium, the trajectory row and the eigenvalue test give one verdict
    (in contact, on the reduced Hessian the equilibrium reports)."""
    w = np.linalg.eigvalsh(statics.potential(stack, eq.alphas, eq.tensions, eq.tip_force,
                                             eq.tip_moment)[2])[0]
    if eq.contacts:
        w = eq.min_eigenvalue
    assert eq.success and tr.ok[0]
    np.testing.assert_allclose(tr.alphas[0], eq.alphas, atol=1e-12)
    assert eq.stable == bool(tr.stable[0]) == bool(w > tol), (eq.min_eigenvalue, w, tol)


def test_one_stability_test_near_the_limit():
    """Equal tensions keep the stack straight until a compressive tip load buckles it
    (a pitchfork: the straight pose's smallest eigenvalue falls linearly through 0).
    Where it is positive but within the tolerance a Cholesky test says stable and the
    eigenvalue test unstable: the reports must not disagree there."""
    stack = Stack.regular(GOOD, 3)
    tau = (0.5, 0.5)
    tol = tolerance(statics.model(stack), np.array(tau))

    def straight(lam):
        return np.linalg.eigvalsh(statics.potential(stack, np.zeros(3), tau, (0, -lam))[2])[0]

    lc = optimize.brentq(straight, 0.0, 4.0, xtol=1e-16)
    slope = (straight(lc + 1e-6) - straight(lc - 1e-6)) / 2e-6
    for frac in (3.0, 0.5, -0.5, -3.0):  # the straight pose's eigenvalue, in tolerances
        lam = lc + frac * tol / slope
        assert straight(lam) / tol == pytest.approx(frac, abs=0.2)
        if frac == 0.5:  # positive definite, yet not stable by the tolerance
            np.linalg.cholesky(statics.potential(stack, np.zeros(3), tau, (0, -lam))[2])
        eq = statics.equilibrium(stack, tensions=tau, tip_force=(0, -lam))
        _stable_alike(stack, eq, statics.trajectory(stack, [tau], tip_force=(0, -lam)), tol)
    # just before and past a fold found by critical_load, tension and length control
    crit = statics.critical_load(stack, tensions=(0.3, 0.0))
    lengths = statics.equilibrium(stack, tensions=(0.3, 0.0)).lengths
    crit_l = statics.critical_load(stack, lengths=lengths)
    for f in (1 - 1e-9, 1 + 1e-9):
        force = (0.0, -f * crit.load)
        eq = statics.equilibrium(stack, tensions=(0.3, 0.0), tip_force=force)
        tr = statics.trajectory(stack, [(0.3, 0.0)], tip_force=force)
        _stable_alike(stack, eq, tr, tolerance(statics.model(stack), eq.tensions))
        force = (0.0, -f * crit_l.load)
        el = statics.equilibrium(stack, lengths=lengths, tip_force=force)
        tl = statics.trajectory(stack, [lengths], "length", tip_force=force)
        assert el.success and tl.ok[0] and el.stable == bool(tl.stable[0])
        assert el.stable == (el.min_eigenvalue > tolerance(statics.model(stack), el.tensions))


def test_commands_and_control_modes():
    u0 = statics.Command(np.array([1.0, 2.0]), np.array([0.5, -0.5]), 0.25)
    u1 = statics.Command(np.array([3.0, 0.0]), np.array([0.0, 1.0]), -1.0)
    s = np.float64(0.3)  # a numpy scalar on the left still makes a Command
    mid = u0 + s * (u1 - u0)
    v0, v1 = np.array(u0.values()), np.array(u1.values())
    np.testing.assert_array_equal(mid.values(), v0 + s * (v1 - v0))
    np.testing.assert_array_equal(mid.load, np.array(mid.values())[2:])
    assert statics.Command.zero().values() == (0.0,) * 5 and not statics.Command.zero().loaded
    tension, length = statics.control_mode("tension"), statics.control_mode("length")
    assert isinstance(tension, statics.TensionControl) and tension.name == "tension"
    assert isinstance(length, statics.LengthControl) and length.name == "length"
    with pytest.raises(ValueError, match="mode must be"):
        statics.control_mode("bogus")
    stack = Stack.regular(GOOD, 3)
    assert statics.equilibrium(stack, tensions=(0.2, 0.0)).mode == "tension"
    assert statics.equilibrium(stack, lengths=(3.2, 3.6)).to_dict()["mode"] == "length"


def test_follow_returns_its_failure():
    """A failure comes back in the result (no attribute to reset between calls)."""
    stack = Stack.regular(GOOD, 3)
    m = statics.model(stack)
    tracker = Tracker(m, statics.control_mode("length"))
    home = State(np.zeros(3), np.zeros(2), (), evaluate(m, np.zeros(3), np.zeros(2), np.zeros(3)))
    L = home.ev.lengths
    u0 = statics.Command(L.copy(), np.zeros(2), 0.0)
    far = tracker.follow(home, u0, u0.with_cables(np.array([1.5, 1.5])))
    assert far.failure is not None and far.s_stop is not None and 0 < far.s_stop < 1
    assert statics.Reason.UNREACHABLE in far.failure.reasons
    near = tracker.follow(home, u0, u0.with_cables(L - np.array([0.05, 0.0])))
    assert near.failure is None and near.s_stop is None
    np.testing.assert_allclose(near.state.a, statics.equilibrium(
        stack, lengths=L - np.array([0.05, 0.0])).alphas, atol=1e-10)
