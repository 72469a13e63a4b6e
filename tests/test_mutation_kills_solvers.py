"""Tests that kill mutants of statics/solvers.py (``tools/mutation.sh statics``).

Length control runs solve_active_set first where no contact is held and falls back
to solve_contact (statics/contact_newton.py) where it fails or its pose is
infeasible, so a mutant that only makes it fail passes every test of what length
control finds: these call it directly. A spy records the taut sets Newton is
started with (the real newton_kkt runs); the equilibrium of the same command from
rest is the independent answer. The Newton solves' own contracts follow (what
they start from, what they return, where they refuse).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tenstack import statics
from tenstack.statics import solvers
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import model
from tenstack.statics.solvers import State, newton_kkt, newton_tension, solve_active_set
from test_mutation_kills_contact import _loaded, left_alone_holds

CYCLES = "active set cycles (degenerate command)"


class Sets:
    """newton_kkt as solve_active_set calls it, the taut set of every call recorded;
    ``answer`` (if given) replaces the result of call k with answer(k, result)."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, answer=None):
        self.cables: list[tuple[int, ...]] = []
        real = solvers.newton_kkt

        def spy(m, a, lam, act, *rest, **kw):
            self.cables.append(tuple(act))
            res = real(m, a, lam, act, *rest, **kw)
            return res if answer is None else answer(len(self.cables), res)

        monkeypatch.setattr(solvers, "newton_kkt", spy)


def test_of_two_pushing_cables_the_one_that_pushes_hardest_goes_slack(monkeypatch):
    """Both taut at lengths (-0.01, +0.01) off the loaded pose's: Newton gives tensions
    -3.78 and -3.89; the right one goes slack, and the left one alone holds the pose
    equilibrium(lengths=...) finds from rest."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths + np.array([-0.01, 0.01])
    sets = Sets(monkeypatch)
    res = solve_active_set(m, alphas + 0.01, np.array([0.3, 0.3]), (1, 0), cmd, load)
    assert sets.cables == [(0, 1), (0,)]
    left_alone_holds(stack, res, cmd)


def test_of_two_stretched_cables_the_one_stretched_most_goes_taut_first(monkeypatch):
    """Both slack, commanded 0.05 and 0.02 shorter than at the loaded pose: the left
    one (stretched most) goes taut first, then the right one; the pose is the
    equilibrium's."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.05, 0.02])
    sets = Sets(monkeypatch)
    res = solve_active_set(m, alphas + 0.01, np.zeros(2), (), cmd, load)
    assert sets.cables == [(), (0,), (0, 1)]
    eq = statics.equilibrium(stack, lengths=cmd, tip_moment=0.1)
    assert isinstance(res, State) and res.active == (0, 1)
    assert eq.success and np.abs(res.a - eq.alphas).max() <= 1e-12


def test_the_right_cable_stretched_most_goes_taut_first(monkeypatch):
    """The mirror of the above (0.02 and 0.05): the right one first, so the pick is by
    how far a cable is stretched, not by its index or its length."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    sets = Sets(monkeypatch)
    solve_active_set(m, alphas + 0.01, np.zeros(2), (), lengths - np.array([0.02, 0.05]),
                     load)
    assert sets.cables[:2] == [(), (1,)]


@pytest.mark.parametrize(("start", "tried"), [((), [(), (0,), (0, 1)]),
                                              ((1,), [(1,), (0, 1)])])
def test_a_failed_newton_is_tried_again_with_the_next_cable_taut(monkeypatch, start, tried):
    """Newton out of iterations (maxit 1): with no cable taut it is tried with the left
    one, then both, and then its failure is returned; from the right one alone, with
    both."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    sets = Sets(monkeypatch)
    res = solve_active_set(m, alphas + 0.01, np.zeros(2), start, lengths - 0.05, load,
                           maxit=1)
    assert isinstance(res, Failure) and res.reason is Reason.NOT_CONVERGED
    assert res.message == "Newton did not converge"
    assert sets.cables == tried


def test_a_failed_newton_with_the_next_set_tried_already_is_returned(monkeypatch):
    """Both taut push the right one slack; if Newton then fails with the left one alone,
    both taut was tried already: that failure is returned."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths + np.array([-0.01, 0.01])
    failed = Failure(Reason.NOT_CONVERGED, "Newton did not converge")
    sets = Sets(monkeypatch, lambda k, res: failed if k == 2 else res)
    res = solve_active_set(m, alphas + 0.01, np.array([0.3, 0.3]), (0, 1), cmd, load)
    assert res is failed and sets.cables == [(0, 1), (0,)]


@pytest.mark.parametrize("short", [1e-10, 2e-9])
def test_a_cable_stretched_within_the_length_tolerance_stays_slack(monkeypatch, short):
    """Both slack, each commanded ``short`` shorter than at the loaded pose: within the
    tolerance (1e-10 x the size, 7.8e-10 here) a cable stays slack (one Newton, the
    loaded pose); beyond it, both go taut."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    sets = Sets(monkeypatch)
    res = solve_active_set(m, alphas + 0.01, np.zeros(2), (), lengths - short, load)
    assert isinstance(res, State)
    if short < 1e-10 * m.size:
        assert sets.cables == [()] and res.active == () and np.all(res.lam == 0.0)
        assert np.abs(res.a - alphas).max() <= 1e-12
    else:
        assert res.active == (0, 1) and sets.cables[-1] == (0, 1)


def test_cables_at_their_lengths_with_no_tension_stay_taut():
    """Commanded the lengths of the loaded pose both are slack in, both taut: zero
    tension to round-off is no push, reported as 0 or more; the pose that pose."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    res = solve_active_set(m, alphas + 0.01, np.array([0.3, 0.3]), (0, 1), lengths, load)
    assert isinstance(res, State) and res.active == (0, 1)
    assert np.all(res.lam >= 0) and res.lam.max() <= 1e-11
    assert np.abs(res.a - alphas).max() <= 1e-12


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_a_taut_tension_within_its_tolerance_below_zero_is_reported_at_zero(
        monkeypatch, scale):
    """Both taut: a tension below zero by 0.99 of 1e-12 x (stiffness x size + |tensions|)
    is round-off, not a push: the cable stays taut, its tension reported as 0 (Newton's
    answer is moved there by hand; x1000 the tolerance grows with the tensions)."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.02, 0.01])
    both = newton_kkt(m, alphas, np.array([0.3, 0.3]), (0, 1), cmd, load)
    assert isinstance(both, State) and np.all(both.lam > 0.05)
    big = scale * float(both.lam[0])
    pushed = np.array([big, -0.99e-12 * (m.stiffness * m.size + big)])
    sets = Sets(monkeypatch, lambda k, res: replace(res, lam=pushed.copy()))
    res = solve_active_set(m, both.a, both.lam, (0, 1), cmd, load)
    assert isinstance(res, State) and sets.cables == [(0, 1)] and res.active == (0, 1)
    assert res.lam[0] == big and res.lam[1] == 0.0


def test_a_set_that_comes_back_is_a_cycle(monkeypatch):
    """Both taut, the right one pushing: it goes slack; alone, the left one leaves the
    right one stretched, so it goes taut again -- the set tried first: a cycle."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.02, 0.01])

    def contradict(k, res):
        if k == 1:
            return replace(res, lam=np.array([1.0, -1.0]))
        stretched = res.ev.lengths.copy()
        stretched[1] = cmd[1] + 1.0
        return replace(res, ev=replace(res.ev, lengths=stretched))

    sets = Sets(monkeypatch, contradict)
    res = solve_active_set(m, alphas, np.array([0.3, 0.3]), (0, 1), cmd, load)
    assert isinstance(res, Failure) and res.reason is Reason.DEGENERATE
    assert res.message == CYCLES and sets.cables == [(0, 1), (0,)]


def test_the_loop_gives_up_after_its_rounds(monkeypatch):
    """Every round asks for another set (never one tried): with ACTIVE_SET_ROUNDS = 2
    the loop stops after two Newton solves and says that no set was consistent."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.02, 0.01])

    def stretched(k, res):
        longer = res.ev.lengths.copy()
        longer[:] = cmd + 1.0
        return replace(res, ev=replace(res.ev, lengths=longer))

    sets = Sets(monkeypatch, stretched)
    monkeypatch.setattr(solvers, "ACTIVE_SET_ROUNDS", 2)
    res = solve_active_set(m, alphas, np.zeros(2), (), cmd, load)
    assert isinstance(res, Failure) and res.reason is Reason.DEGENERATE
    assert res.message == "no consistent set of taut cables"
    assert len(sets.cables) == 2 and sets.cables[0] == ()


def test_length_newton_started_on_its_solution_returns_it_with_its_taut_set():
    """Started on the solution (pose and tensions), newton_kkt takes no step: one
    iteration is enough (a start that lost the taut cables' tensions needs more), and
    the state it returns holds the taut set it was given."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.02, 0.01])
    both = newton_kkt(m, alphas, np.array([0.3, 0.3]), (0, 1), cmd, load)
    assert isinstance(both, State) and both.active == (0, 1)
    again = newton_kkt(m, both.a, both.lam, (0, 1), cmd, load, maxit=1)
    assert isinstance(again, State) and again.active == (0, 1)
    assert np.array_equal(again.a, both.a) and np.array_equal(again.lam, both.lam)
    left = newton_kkt(m, both.a, np.array([5.0, 7.0]), (0,), cmd + np.array([0.0, 1.0]),
                      load, maxit=40)
    assert isinstance(left, State) and left.active == (0,) and left.lam[1] == 0.0


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_length_newton_meets_its_length_tolerance_at_every_scale(scale):
    """The lengths' tolerance is 1e-13 x the size: at x1000 the lengths' round-off
    (~1e-13) is far above 1e-13 / size, and Newton still converges, to the pose of
    x1 with the tensions x1000 (stiffness 1 at every size: energies scale as l^2)."""
    from tenstack.model.segment import Segment
    from tenstack.model.stack import Stack

    stack = Stack.regular(Segment(*(scale * d for d in (0.2, 1.0, 0.2, 1.0, 0.8))), 3)
    m = model(stack)
    zero = np.zeros(3)
    home = newton_kkt(m, zero, np.zeros(2), (), np.full(2, 1e9), zero)
    assert isinstance(home, State)
    cmd = home.ev.lengths - scale * np.array([0.05, 0.0])
    res = newton_kkt(m, np.array([0.1, 0.1, 0.1]), np.array([0.3, 0.0]) * scale, (0,), cmd,
                     zero, maxit=40)
    assert isinstance(res, State)
    assert abs(res.ev.lengths[0] - cmd[0]) <= 1e-13 * m.size
    ref = newton_kkt(model(Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)),
                     np.array([0.1, 0.1, 0.1]), np.array([0.3, 0.0]), (0,),
                     cmd / scale, zero, maxit=40)
    assert isinstance(ref, State)
    np.testing.assert_allclose(res.a, ref.a, atol=1e-10)
    assert res.lam[0] == pytest.approx(scale * ref.lam[0], rel=1e-9)


def test_the_newton_solves_refuse_a_pose_with_a_zero_length_piece():
    """The unit design's stop, 1.1468, is where d1 lies on a1 (the paper's root): a
    cable piece has zero length and rho' is singular. Both Newton solves refuse it and
    say where."""
    from tenstack.model.segment import Segment
    from tenstack.model.stack import Stack

    m = model(Stack.regular(Segment(1.0, 1.0, 1.0, 1.0, 1.0), 3))
    on = np.array([0.0, 0.0, m.stops[2]])
    want = "zero-length cable piece (loop 1 of segment C): rho' is singular there"
    for res in (newton_tension(m, on, np.array([0.2, 0.0]), np.zeros(3)),
                newton_kkt(m, on, np.zeros(2), (), np.full(2, 1e9), np.zeros(3))):
        assert isinstance(res, Failure) and res.reason is Reason.ZERO_LENGTH
        assert res.message == want


def test_slsqps_answer_is_finished_from_the_taut_set_and_tensions_it_implies(monkeypatch):
    """minimise_length finishes SLSQP's answer by the active-set Newton started from the
    cables taut there and the least-squares multipliers of stationarity (kkt_guess):
    SLSQP meets its optimum to ~1e-7, so that start is the answer's set and within 1e-5
    of its tension, and the finish is the equilibrium from rest."""
    from tenstack.model.segment import Segment
    from tenstack.model.springs import Springs
    from tenstack.model.stack import Stack
    from tenstack.statics.solvers import minimise_length

    stack = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3,
                          springs=Springs(free_length_ratio=0.8))
    m = model(stack)
    zero = np.zeros(3)
    home = newton_kkt(m, zero, np.zeros(2), (), np.full(2, 1e9), zero)
    assert isinstance(home, State)
    cmd = home.ev.lengths + np.array([-0.3, 1.0])
    starts = []
    real = solvers.solve_active_set

    def spy(mm, x, lam, act, *rest, **kw):
        starts.append((tuple(act), lam.copy()))
        return real(mm, x, lam, act, *rest, **kw)

    monkeypatch.setattr(solvers, "solve_active_set", spy)
    res = minimise_length(m, np.zeros(3), cmd, zero)
    assert isinstance(res, State) and res.active == (0,) and res.lam[0] > 0.01
    assert len(starts) == 1 and starts[0][0] == (0,)
    assert starts[0][1][0] == pytest.approx(res.lam[0], abs=1e-5) and starts[0][1][1] == 0.0
    eq = statics.equilibrium(stack, lengths=cmd)
    assert eq.success and np.abs(eq.alphas - res.a).max() <= 1e-9


@pytest.mark.parametrize(("tol", "accepted"), [(1e-17, True), (1e-24, False)])
def test_a_tension_newton_stalled_at_round_off_is_accepted_only_near_its_tolerance(
        monkeypatch, tol, accepted):
    """Where the gradient cannot get below the tolerance (here made smaller than its
    round-off, ~1e-16), a Newton step below 1e-15 is a stall at rounding level: the pose
    is accepted if the gradient is within 1000 x the tolerance, not otherwise."""
    stack, alphas, load, _ = _loaded()
    m = model(stack)
    tau = np.zeros(2)
    monkeypatch.setattr(solvers, "gradient_tolerance", lambda *args: tol)
    res = newton_tension(m, alphas + 1e-3, tau, load)
    if accepted:
        assert isinstance(res, State) and res.active == () and res.lam is tau
        assert np.abs(res.a - alphas).max() <= 1e-12
        assert 1e-17 < float(np.abs(res.ev.grad).max()) <= 1e-14
    else:
        assert isinstance(res, Failure) and res.reason is Reason.NOT_CONVERGED


@pytest.mark.parametrize("scale", [1.0, 1000.0, 1e6])
def test_a_tension_newton_converges_at_every_scale(scale):
    """The gradient's tolerance is 1e-13 of its natural scale, stiffness x size^2 for the
    springs: x1000 and x1e6, unloaded, Newton still meets it (the gradient's round-off
    grows like size^2 too) and lands on x1's pose. Springs k1 = 1, k2 = 3 bend the
    unloaded stack, so only the springs set the scale."""
    from tenstack.model.segment import Segment
    from tenstack.model.springs import Springs
    from tenstack.model.stack import Stack

    def solve(k: float) -> State:
        m = model(Stack.regular(Segment(*(k * d for d in (0.2, 1.0, 0.2, 1.0, 0.8))), 3,
                                springs=Springs(1.0, 3.0)))
        res = newton_tension(m, np.array([0.3, 0.3, 0.3]), np.zeros(2), np.zeros(3))
        assert isinstance(res, State) and np.abs(res.a).min() > 0.05
        return res

    np.testing.assert_allclose(solve(scale).a, solve(1.0).a, atol=1e-10)


def test_a_piece_shorter_than_1e_9_of_the_size_is_zero_length():
    """zero_length's threshold is 1e-9 x the design's size (15 for the unit stack): a
    piece of 1e-9 (1e-9 rad short of the unit design's stop, where d1 reaches a1) is
    refused; one of 1e-6 is not."""
    from tenstack.model.segment import Segment
    from tenstack.model.stack import Stack
    from tenstack.statics.model import evaluate
    from tenstack.statics.solvers import zero_length

    m = model(Stack.regular(Segment(1.0, 1.0, 1.0, 1.0, 1.0), 3))
    for short, refused in ((1e-9, True), (1e-6, False)):
        ev = evaluate(m, np.array([0.0, 0.0, m.stops[2] - short]), np.zeros(2), np.zeros(3))
        assert 1e-10 * m.size < ev.rho.min() < 1e-9 * m.size or not refused
        assert (zero_length(m, ev) is not None) is refused
