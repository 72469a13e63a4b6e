"""Length control: stalls, and the workspace driven from the slack end.

The reference for "no nearby pose holds the lengths" is an independent local
search (scipy SLSQP on the public geometry, cable_lengths): the smallest L2
with L1 <= c1 within a box around the pose.
"""

import numpy as np
import pytest
from scipy import optimize

from tenstack import statics
from tenstack.kinematics.chain import cable_lengths
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.continuation import Tracker
from tenstack.statics.model import evaluate
from tenstack.statics.solvers import State

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
HOME = float(np.sum(statics.model(GOOD).home_lengths))


def _shortest_l2(stack, a0, c1, box=0.25, starts=12, seed=0):
    """min L2 subject to L1 <= c1 over poses within ``box`` rad of a0 (multi-start SLSQP)."""
    rng = np.random.default_rng(seed)
    best = np.inf
    for x0 in [a0, *(a0 + rng.uniform(-box, box, (starts, len(a0))))]:
        r = optimize.minimize(lambda a: cable_lengths(stack, a)[1], x0, method="SLSQP",
                              constraints=[{"type": "ineq",
                                            "fun": lambda a: c1 - cable_lengths(stack, a)[0]}],
                              bounds=[(v - box, v + box) for v in a0],
                              options={"ftol": 1e-13, "maxiter": 300})
        if cable_lengths(stack, r.x)[0] <= c1 + 1e-9:
            best = min(best, float(r.fun))
    return best


def test_a_stall_ends_the_path_where_the_cables_are_shortest():
    """Reeling both cables in from home: the tracked branch runs into lengths no nearby
    pose can hold. The path ends there (unreachable), it does not jump on."""
    m = statics.model(GOOD)
    home = State(np.zeros(3), np.zeros(2), (), evaluate(m, np.zeros(3), np.zeros(2), np.zeros(3)))
    u0 = statics.Command(home.ev.lengths.copy(), np.zeros(2), 0.0)
    u1 = u0.with_cables(np.array([2.9, 3.3]))
    tracker = Tracker(m, statics.control_mode("length"))
    res = tracker.follow(home, u0, u1)
    assert res.failure is not None and statics.Reason.UNREACHABLE in res.failure.reasons
    assert not tracker.snaps  # a stall is not a snap-through
    end, s = res.state, res.s_stop
    assert end.active == (0, 1) and end.lam.min() > 1e3  # the tensions grow without bound
    c = (u0 + s * (u1 - u0)).cables
    np.testing.assert_allclose(end.ev.lengths, c, atol=1e-12)
    # just beyond, no pose near the last one holds the lengths (independent search) ...
    beyond = (u0 + (s + 1e-6) * (u1 - u0)).cables
    assert _shortest_l2(GOOD, end.a, beyond[0]) > beyond[1]
    # ... and the equilibrium of that command reports it unreachable, without snaps
    eq = statics.equilibrium(GOOD, lengths=(2.9, 3.3))
    assert not eq.success and statics.Reason.UNREACHABLE in eq.failure.reasons and not eq.snaps
    np.testing.assert_allclose(eq.alphas, end.a, atol=1e-12)


def test_length_workspace_is_driven_from_the_long_end_of_each_row():
    span = (0.6 * HOME, 1.4 * HOME)
    ws = statics.workspace(GOOD, "length", span, span, (12, 12))
    g1, g2 = ws.grid
    assert ws.ok.any() and not ws.ok.all() and ws.snaps == 0
    assert np.array_equal(ws.ok, ws.stable) and ws.feasible[ws.ok].all()
    for i in range(12):
        ok = ws.ok[i]
        # a row reels cable 2 in from its longest value and stops at its first failure
        first = int(np.argmax(ok)) if ok.any() else 12
        assert not ok[:first].any() and ok[first:].all()
        for j in np.flatnonzero(ok):
            eq = statics.Equilibrium(
                alphas=ws.alphas[i, j], tensions=ws.tensions[i, j], lengths=ws.lengths[i, j],
                tip=ws.tips[i, j], energy=0.0, potential=0.0, stable=True, success=True,
                reason="", mode="length", tip_force=(0.0, 0.0), tip_moment=0.0,
                commanded=np.array([g1[i], g2[j]]))
            assert statics.kkt_residual(GOOD, eq) <= 1e-9
        if 0 < first < 12:
            # the row stalled between its samples first - 1 and first: no pose near the
            # last one it reached holds the lengths of the first sample it could not reach
            assert _shortest_l2(GOOD, ws.alphas[i, first], g1[i]) > g2[first - 1]
    # where the tracked equilibrium is the one reached from rest, both agree
    for i, j in ((11, 0), (11, 11), (6, 9), (3, 11), (9, 5)):
        eq = statics.equilibrium(GOOD, lengths=(g1[i], g2[j]))
        assert eq.success == ws.ok[i, j]
        if eq.success:
            np.testing.assert_allclose(ws.alphas[i, j], eq.alphas, atol=1e-9)


def test_drive_order_starts_at_the_slack_end():
    from tenstack.statics.workspace import drive_order

    m = statics.model(GOOD)
    v = np.array([0.3, 0.1, 0.2, 0.1])
    assert list(drive_order(statics.control_mode("tension"), m, v)) == [1, 3, 2, 0]
    assert list(drive_order(statics.control_mode("length"), m, v)) == [0, 2, 1, 3]


@pytest.mark.parametrize("mode", ["tension", "length"])
def test_a_reversed_range_gives_the_same_workspace(mode):
    lo, hi = ((0.0, 1.0) if mode == "tension" else (0.8 * HOME, 1.2 * HOME))
    a = statics.workspace(GOOD, mode, (lo, hi), (lo, hi), (4, 3))
    b = statics.workspace(GOOD, mode, (hi, lo), (hi, lo), (4, 3))
    np.testing.assert_array_equal(a.ok, b.ok[::-1, ::-1])
    np.testing.assert_allclose(a.alphas, b.alphas[::-1, ::-1], atol=1e-12)
