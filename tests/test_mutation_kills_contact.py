"""Tests that kill statics/contact_newton.py mutants (``tools/mutation.sh statics``): the
contact Newton on its own, from starts off its solution, where the solvers before it
(SLSQP, the KKT guess) hand it an answer it needs not move (issue 14, "tests that catch
what they claim")."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from tenstack import statics
from tenstack.kinematics.clearance import Feature, feature_valid, smallest_gap
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import contact_newton
from tenstack.statics.contact_newton import feasible_here, newton_contact, solve_contact
from tenstack.statics.contacts import Stop, Touch, feasibility
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import evaluate, load_vector, model
from tenstack.statics.solvers import State

GOOD = (0.2, 1.0, 0.2, 1.0, 0.8)
LATCH = (0.6, 0.25, 0.7, 1.0, 0.5)
NONE = np.zeros(0)


def _stack(dims: tuple[float, ...], scale: float = 1.0) -> Stack:
    return Stack.regular(Segment(*(scale * d for d in dims)), 3)


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_length_newton_from_off_its_solution_finds_the_pose_and_the_taut_tension(scale):
    """Length control, the left cable taut and the right slack: started 0.02 rad off
    the pose with both tensions wrong (the slack one 0.9), Newton lands on the pose,
    the taut cable's tension and exactly zero in the slack one. Lengths, tensions and
    energies scale with the design (x1000: the lengths' tolerance must scale too)."""
    stack = _stack(GOOD, scale)
    lengths = (3.0 * scale, 5.0 * scale)
    eq = statics.equilibrium(stack, lengths=lengths)
    assert eq.success and eq.tensions[1] == 0.0 and eq.tensions[0] > 0
    res = newton_contact(model(stack), eq.alphas + 0.02, np.array([0.7, 0.9]) * scale, (0,),
                         np.array(lengths), np.zeros(3), (), NONE, True)
    assert isinstance(res, State)
    assert np.abs(res.a - eq.alphas).max() <= 1e-12
    assert res.lam[0] == pytest.approx(eq.tensions[0], rel=1e-12) and res.lam[1] == 0.0
    assert res.active == (0,) and res.contacts == ()


def test_newton_out_of_iterations_says_so():
    stack = _stack(GOOD)
    eq = statics.equilibrium(stack, lengths=(3.0, 5.0))
    res = newton_contact(model(stack), eq.alphas + 0.02, np.array([0.7, 0.0]), (0,),
                         np.array([3.0, 5.0]), np.zeros(3), (), NONE, True, maxit=1)
    assert isinstance(res, Failure)
    assert res.reason is Reason.NOT_CONVERGED and res.message == "Newton did not converge"


def test_a_start_past_a_stop_is_put_on_it_and_the_stop_held():
    """Segment C started 0.06 rad past its stop (a cable piece of zero length there:
    rho is not differentiable beyond it): Newton starts on the stop, holds it as a
    contact and solves for its force (negative here: the free equilibrium, 0.948 rad,
    lies inside; solve_contact drops such a contact)."""
    stack = _stack(LATCH)
    m = model(stack)
    past = np.array([0.18, 0.43, m.stops[2] + 0.06])
    res = newton_contact(m, past, np.array([0.18, 0.0]), (), np.array([0.18, 0.0]),
                         np.zeros(3), (), NONE, False)
    assert isinstance(res, State)
    assert res.contacts == (Stop(2, 1),) and res.a[2] == m.stops[2] and res.mu[0] < 0
    free = statics.equilibrium(stack, tensions=(0.18, 0.0))
    assert free.contacts == () and free.alphas[2] < m.stops[2] - 0.04
    # the two free angles balance with C held there
    assert np.abs(res.ev.grad[:2]).max() <= 1e-12


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_a_contact_equilibrium_is_scale_free(scale):
    """The latching head pulled to (1, 0) rests with its C plate on the base: scaled
    x1000 (tensions x1000) the pose is the same and the contact force x1000, so the
    tolerances that take the contact forces into account scale with the design."""
    ref = statics.equilibrium(_stack(LATCH), tensions=(1.0, 0.0))
    assert ref.success and len(ref.contacts) == 1
    stack = _stack(LATCH, scale)
    m = model(stack)
    eq = statics.equilibrium(stack, tensions=(scale, 0.0))
    assert eq.success and np.abs(eq.alphas - ref.alphas).max() <= 1e-9
    assert eq.contacts[0].force == pytest.approx(scale * ref.contacts[0].force, rel=1e-9)
    # solve_contact from 0.01 rad off, the contact given, finds it again
    cmd = np.array([scale, 0.0])
    first = solve_contact(m, eq.alphas, eq.alphas, cmd, (), cmd, np.zeros(3), (), NONE,
                          False)
    assert isinstance(first, State) and len(first.contacts) == 1
    res = solve_contact(m, eq.alphas + 0.01, eq.alphas, cmd, (), cmd, np.zeros(3),
                        first.contacts, first.mu * 0.5, False)
    assert isinstance(res, State) and np.abs(res.a - eq.alphas).max() <= 1e-12


# -- solve_contact's active-set loop: which set Newton is started with, round by round


class Rounds:
    """newton_contact as solve_contact calls it, each call's cables and contacts
    recorded (the real Newton runs; ``start`` replaces the pose it is started from;
    call number ``fail_at``, counted from 1, fails without running)."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, start: np.ndarray | None = None,
                 fail_at: int | None = None):
        self.calls: list[tuple[tuple[int, ...], tuple[tuple[object, ...], ...]]] = []
        real = contact_newton.newton_contact

        def spy(m, a, lam, act, *rest, **kw):
            self.calls.append((tuple(act), tuple(c.key for c in rest[2])))
            if len(self.calls) == fail_at:
                return Failure(Reason.NOT_CONVERGED, "Newton did not converge")
            return real(m, a if start is None else start, lam, act, *rest, **kw)

        monkeypatch.setattr(contact_newton, "newton_contact", spy)

    @property
    def cables(self) -> list[tuple[int, ...]]:
        return [act for act, _ in self.calls]


def _loaded() -> tuple[Stack, np.ndarray, np.ndarray, np.ndarray]:
    """The GOOD stack bent by a tip moment 0.1 with both cables slack: its pose, the
    load and the cable lengths there."""
    stack = _stack(GOOD)
    load = load_vector((0.0, 0.0), 0.1)
    free = statics.equilibrium(stack, tensions=(0.0, 0.0), tip_moment=0.1)
    assert free.success and free.contacts == ()
    return stack, free.alphas, load, evaluate(model(stack), free.alphas, np.zeros(2), load).lengths


def left_alone_holds(stack: Stack, res: object, cmd: np.ndarray) -> None:
    """``res`` is the left cable alone taut, the right slack, at the pose and tension
    equilibrium(lengths=cmd) reaches from rest under the tip moment 0.1 of _loaded."""
    eq = statics.equilibrium(stack, lengths=cmd, tip_moment=0.1)
    assert isinstance(res, State) and res.active == (0,) and res.lam[1] == 0.0
    assert eq.success and np.abs(res.a - eq.alphas).max() <= 1e-12
    assert res.lam[0] == pytest.approx(eq.tensions[0], rel=1e-9)


def test_a_start_past_a_stop_whose_force_pulls_is_released_and_solved_free():
    """Started past C's stop, Newton lands on the stop and holds it with a pulling
    force; the stop released, Newton from the pose on it finds the free equilibrium
    (0.948 rad, inside). The same cables and contacts were started again, but from
    another pose: not a cycle."""
    stack = _stack(LATCH)
    m = model(stack)
    past = np.array([0.18, 0.43, m.stops[2] + 0.06])
    tau = np.array([0.18, 0.0])
    res = solve_contact(m, past, past, tau, (), tau, np.zeros(3), (), NONE, False)
    free = statics.equilibrium(stack, tensions=tau)
    assert isinstance(res, State) and res.contacts == ()
    assert np.abs(res.a - free.alphas).max() <= 1e-12


def test_a_newton_that_comes_back_with_the_same_sets_is_a_cycle(monkeypatch):
    """A Newton that crosses the stop again every time it is started (here: always
    started past it) comes back with the same pulling stop from the same sets: the loop
    says it cycles, after two Newton solves."""
    stack = _stack(LATCH)
    m = model(stack)
    past = np.array([0.18, 0.43, m.stops[2] + 0.06])
    rounds = Rounds(monkeypatch, start=past)
    tau = np.array([0.18, 0.0])
    res = solve_contact(m, past, past, tau, (), tau, np.zeros(3), (), NONE, False)
    assert isinstance(res, Failure) and res.reason is Reason.DEGENERATE
    assert res.message == "active set cycles (degenerate command)"
    assert rounds.calls == [((), ()), ((), ())]


def test_the_loop_gives_up_after_four_rounds_per_active_set_round(monkeypatch):
    """Newton keeps coming back with a new pulling stop (six stops, none twice in four
    rounds): with ACTIVE_SET_ROUNDS = 1 the loop stops after 4 Newton solves and says
    that no set was consistent."""
    stack = _stack(LATCH)
    m = model(stack)
    tau = np.array([0.18, 0.0])
    free = statics.equilibrium(stack, tensions=tau)
    base = newton_contact(m, free.alphas, tau, (), tau, np.zeros(3), (), NONE, False)
    assert isinstance(base, State)
    stops = [Stop(i, s) for s in (1, -1) for i in range(3)]
    calls: list[int] = []

    def pulling(*args, **kw):
        calls.append(len(calls))
        return replace(base, contacts=(stops[len(calls) - 1],), mu=np.array([-1.0]))

    monkeypatch.setattr(contact_newton, "newton_contact", pulling)
    monkeypatch.setattr(contact_newton, "ACTIVE_SET_ROUNDS", 1)
    res = solve_contact(m, free.alphas, free.alphas, tau, (), tau, np.zeros(3), (), NONE,
                        False)
    assert isinstance(res, Failure) and res.reason is Reason.DEGENERATE
    assert res.message == "no consistent set of taut cables and contacts"
    assert len(calls) == 4


def test_of_two_pulling_stops_the_one_that_pulls_hardest_is_released_first(monkeypatch):
    """Started past B's and C's stops with tensions (0.5, 0): Newton holds B, C and A's
    stop, with forces -0.106, -0.110 and +0.245; C's (the most negative) goes first.
    (The loop goes on to touches between bodies and a singular KKT matrix there, from
    this start; equilibrium() drives the stack from rest instead.)"""
    stack = _stack(LATCH)
    m = model(stack)
    past = np.array([0.18, m.stops[1] + 0.06, m.stops[2] + 0.06])
    tau = np.array([0.5, 0.0])
    rounds = Rounds(monkeypatch)
    solve_contact(m, past, past, tau, (), tau, np.zeros(3), (), NONE, False)
    assert rounds.calls[:2] == [((), ()), ((), (Stop(1, 1).key, Stop(0, 1).key))]


def test_cables_exactly_at_their_lengths_with_no_tension_stay_taut():
    """Lengths commanded equal to the lengths of the loaded pose both cables are slack
    in: both taut with (round-off) zero tension, the pose that pose: a tension within
    1e-12 of the scale of zero is not negative, and is reported as 0 or more."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    res = solve_contact(m, alphas + 0.01, alphas, np.array([0.3, 0.3]), (0, 1), lengths,
                        load, (), NONE, True)
    assert isinstance(res, State) and res.active == (0, 1)
    assert np.all(res.lam >= 0) and res.lam.max() <= 1e-11
    assert np.abs(res.a - alphas).max() <= 1e-12


def test_of_two_pushing_cables_the_one_that_pushes_hardest_goes_slack_first(monkeypatch):
    """Both cables taut at lengths (-0.01, +0.01) off the loaded pose's: Newton gives
    tensions -3.78 and -3.89; the right one (more negative) goes slack, and with it
    slack the left cable holds the pose equilibrium(lengths=...) finds."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths + np.array([-0.01, 0.01])
    rounds = Rounds(monkeypatch)
    res = solve_contact(m, alphas + 0.01, alphas, np.array([0.3, 0.3]), (0, 1), cmd, load,
                        (), NONE, True)
    assert rounds.cables == [(0, 1), (0,)]
    left_alone_holds(stack, res, cmd)


def test_of_two_stretched_cables_the_one_stretched_most_is_made_taut_first(monkeypatch):
    """Both slack at the start, lengths 0.05 and 0.02 shorter than the loaded pose's:
    the left one (stretched most; the right one is the longer, and has the larger
    index) goes taut first, then the right one."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.05, 0.02])
    rounds = Rounds(monkeypatch)
    res = solve_contact(m, alphas + 0.01, alphas, np.zeros(2), (), cmd, load, (), NONE,
                        True)
    assert rounds.cables == [(), (0,), (0, 1)]
    eq = statics.equilibrium(stack, lengths=cmd, tip_moment=0.1)
    assert isinstance(res, State) and res.active == (0, 1)
    assert eq.success and np.abs(res.a - eq.alphas).max() <= 1e-12


def test_a_failed_length_newton_is_tried_again_with_the_next_cable_taut(monkeypatch):
    """Length control, Newton out of iterations (maxit 1) with no cable taut: tried
    again with the left taut, then both, and then its failure is returned."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    rounds = Rounds(monkeypatch)
    res = solve_contact(m, alphas + 0.01, alphas, np.zeros(2), (), lengths - 0.05, load,
                        (), NONE, True, maxit=1)
    assert isinstance(res, Failure) and res.reason is Reason.NOT_CONVERGED
    assert rounds.cables == [(), (0,), (0, 1)]


def test_a_failed_tension_newton_is_returned_at_once(monkeypatch):
    stack, alphas, load, _ = _loaded()
    m = model(stack)
    rounds = Rounds(monkeypatch)
    tau = np.array([0.3, 0.1])
    res = solve_contact(m, alphas + 0.01, alphas, tau, (), tau, load, (), NONE, False,
                        maxit=1)
    assert isinstance(res, Failure) and res.reason is Reason.NOT_CONVERGED
    assert rounds.cables == [()]


def test_a_slack_cable_stretched_within_the_length_tolerance_stays_slack(monkeypatch):
    """Both slack at the start, each commanded 1e-10 shorter than its length at the
    loaded pose: within the tolerance (1e-10 of the design's size, 7.8e-10 here) a
    cable is not made taut, so Newton is run once and both stay slack (their tensions
    0), the loaded pose itself."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    rounds = Rounds(monkeypatch)
    res = solve_contact(m, alphas + 0.01, alphas, np.zeros(2), (), lengths - 1e-10, load,
                        (), NONE, True)
    assert rounds.cables == [()]
    assert isinstance(res, State) and res.active == () and np.all(res.lam == 0.0)
    assert np.abs(res.a - alphas).max() <= 1e-12


def test_a_stop_whose_force_is_zero_to_round_off_is_held():
    """The latching head at the tension where C's stop force is -3e-12 N (1e-12 of
    the scale is 5.5e-12: stiffness x size + |tensions| + |forces|): held at the
    stop, solve_contact keeps it, its force reported as 0 (a looser or tighter
    threshold would release it, and the free pose is 1e-12 rad away)."""
    stack = _stack(LATCH)
    m = model(stack)
    tau = np.array([0.17081333681052624, 0.0])
    on = np.array([0.1688995, 0.39720116, m.stops[2]])
    held = newton_contact(m, on, tau, (), tau, np.zeros(3), (Stop(2, 1),), np.zeros(1), False)
    assert isinstance(held, State) and -5e-12 < held.mu[0] < -1e-12
    res = solve_contact(m, held.a, held.a, tau, (), tau, np.zeros(3), (Stop(2, 1),),
                        np.zeros(1), False)
    assert isinstance(res, State) and res.contacts == (Stop(2, 1),) and res.mu[0] == 0.0
    assert np.abs(res.a - held.a).max() <= 1e-12


def test_a_failed_solve_with_a_set_already_tried_is_returned(monkeypatch):
    """Both cables taut give the right one a pushing tension, so it goes slack; if
    Newton then fails with the left one alone, the next set (both taut) was tried
    already: the failure is returned, not a second solve with both taut."""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths + np.array([-0.01, 0.01])
    rounds = Rounds(monkeypatch, fail_at=2)
    res = solve_contact(m, alphas + 0.01, alphas, np.array([0.3, 0.3]), (0, 1), cmd, load,
                        (), NONE, True)
    assert isinstance(res, Failure) and res.reason is Reason.NOT_CONVERGED
    assert rounds.cables == [(0, 1), (0,)]


def test_bodies_through_each_other_with_no_feature_to_hold_them_is_a_failure(monkeypatch):
    """The latching head pulled to (1, 0) without its contacts passes its C plate
    through the base (gap -0.056). Where the geometry finds no touching feature to
    hold them apart (here: none offered), solve_contact does not return the pose but
    says why."""
    stack = _stack(LATCH)
    m = model(stack)
    tau = np.array([1.0, 0.0])
    eq = statics.equilibrium(stack, tensions=tau)
    free = newton_contact(m, eq.alphas, tau, (), tau, np.zeros(3), (), NONE, False)
    assert isinstance(free, State) and free.contacts == ()
    assert smallest_gap(m.checks, free.a) < -0.05
    monkeypatch.setattr(contact_newton, "touching", lambda *args: [])
    res = solve_contact(m, free.a, eq.alphas, tau, (), tau, np.zeros(3), (), NONE, False)
    assert isinstance(res, Failure) and res.reason is Reason.DEGENERATE
    assert res.message == "bodies pass through each other and no contact feature holds them"


@pytest.mark.parametrize("scale", [1.0, 1e3, 1e6])
def test_a_pose_past_its_stop_is_infeasible_at_every_scale(scale):
    """An angle's tolerance at its stop is in radians, not scaled with the design: 1e-4
    rad past C's stop is infeasible for the latching head in any unit (it was called
    feasible at x1e6, where a length tolerance of 1e-9 x size is 5e-3), 1e-12 rad is
    within the tolerance at every scale."""
    m = model(_stack(LATCH, scale))
    for past, ok in ((1e-4, False), (1e-12, True)):
        a = np.array([0.1, 0.1, m.stops[2] + past])
        assert feasibility(m, a).feasible is ok
        assert feasible_here(m, a) is ok


def test_a_held_stop_is_not_checked_and_the_other_stops_are():
    """feasible_here with C's stop held (a descent keeps it and restores it): C past
    its stop passes, but A past its own does not."""
    m = model(_stack(LATCH))
    held = (Stop(2, 1),)
    a = np.array([0.1, 0.1, m.stops[2] + 1e-3])
    assert feasible_here(m, a, held) and not feasible_here(m, a)
    a[0] = m.stops[0] + 1e-3
    assert not feasible_here(m, a, held)


def test_a_vertex_that_slides_past_its_edge_end_touches_that_end():
    """The unit stack with clearance 0.02 curled by T = 0.2537 until its tip plate comes
    back to the base: the base eyelet A.a1 touches the tip plate's edge C.d1-C.d2, and
    the solution slides it past C.d1. The contact becomes the vertex-vertex one with
    C.d1 (the clearance keeps their distance differentiable), and with the second touch
    it brings, the solve ends feasible, every contact's foot on its feature, its forces
    >= 0 and Newton's residual met."""
    stack = Stack.regular(Segment(1.0, 1.0, 1.0, 1.0, 1.0), 3, clearance=0.02)
    m = model(stack)
    names = m.bodies.vertices
    assert (names[0], names[16], names[17]) == ("A.a1", "C.d1", "C.d2")
    tau = np.array([0.25370041719262765, 0.0])
    a0 = np.array([1.0495332654173808, 1.0425913820930308, 1.0495327483643373])
    ref = np.array([1.0494849232260577, 1.0425574130767243, 1.0494854423280044])
    on_edge = Touch(Feature(3, 0, 16, 17, 1))
    res = solve_contact(m, a0, ref, tau, (), tau, np.zeros(3), (on_edge,),
                        np.array([0.00093884758247416]), False, maxit=12)
    assert isinstance(res, State)
    assert Touch(Feature(3, 0, 16)) in res.contacts and on_edge not in res.contacts
    P = m.bodies.positions(res.a)
    for c in res.contacts:
        assert isinstance(c, Touch) and feature_valid(c.feature, P) == c.feature
    assert np.all(res.mu >= 0) and feasible_here(m, res.a, res.contacts)
    again = newton_contact(m, res.a, tau, (), tau, np.zeros(3), res.contacts, res.mu, False)
    assert isinstance(again, State) and np.abs(again.a - res.a).max() <= 1e-12


def test_a_taut_cable_within_its_tolerance_below_zero_stays_taut_reported_at_zero(
        monkeypatch):
    """Length control, both cables taut: a tension below zero by less than 1e-12 of the
    scale (stiffness x size + |tensions| + |forces|) is round-off, not a push: the cable
    stays taut and its tension is reported as 0, never negative. (Newton's answer is
    moved there by hand: no length command reliably puts a tension in that band, it
    moves by ~3e-12 per ulp of the command.)"""
    stack, alphas, load, lengths = _loaded()
    m = model(stack)
    cmd = lengths - np.array([0.02, 0.01])
    both = newton_contact(m, alphas, np.array([0.3, 0.3]), (0, 1), cmd, load, (), NONE, True)
    assert isinstance(both, State) and both.active == (0, 1) and np.all(both.lam > 0.05)
    lt = 1e-12 * (m.stiffness * m.size + float(both.lam[0]))
    pushed = np.array([both.lam[0], -0.99 * lt])
    real = contact_newton.newton_contact
    calls = []

    def round_off(*args, **kw):
        calls.append(args[3])
        res = real(*args, **kw)
        return replace(res, lam=pushed.copy()) if len(calls) == 1 else res

    monkeypatch.setattr(contact_newton, "newton_contact", round_off)
    res = solve_contact(m, both.a, alphas, both.lam, (0, 1), cmd, load, (), NONE, True)
    assert isinstance(res, State) and res.active == (0, 1) and calls == [(0, 1)]
    assert res.lam[0] == both.lam[0] and res.lam[1] == 0.0


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_feasible_here_lets_a_gap_short_of_the_clearance_by_its_tolerance_pass(
        scale, monkeypatch):
    """The gap check of feasible_here: a gap at most ACTIVATE_RTOL x size short of the
    clearance is touching (feasible), one further short passes through; the tolerance
    scales with the design. The pairs of held touches are not checked (passed on as
    skipped, sorted, once each)."""
    from tenstack.statics.contacts import ACTIVATE_RTOL

    stack = Stack.regular(Segment(*(scale * d for d in LATCH)), 3, clearance=0.02 * scale)
    m = model(stack)
    tol = ACTIVATE_RTOL * m.size
    gap = {"value": 0.0}
    skipped = []

    def fake_gap(checks, a, skip=None):
        skipped.append(None if skip is None else skip.tolist())
        return gap["value"]

    monkeypatch.setattr(contact_newton, "smallest_gap", fake_gap)
    a = np.array([0.1, 0.2, 0.3])
    for value, ok in ((m.clearance - tol, True), (m.clearance - 0.5 * tol, True),
                      (m.clearance, True), (m.clearance - 2.0 * tol, False),
                      (m.clearance - 3e-11 * m.size, False)):
        gap["value"] = value
        assert feasible_here(m, a) is ok, (value - m.clearance) / tol
    held = (Touch(Feature(5, 0, 16, 17, 1)), Touch(Feature(2, 3, 9, 10, -1)),
            Touch(Feature(5, 1, 16, 17, 1)), Stop(0, 1))
    gap["value"] = m.clearance
    assert feasible_here(m, a, held)
    assert skipped[-1] == [2, 5] and skipped[0] == []
