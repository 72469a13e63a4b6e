"""The return mapping of stick and slip: one step of a friction path, its states consistent.

:func:`settle` solves the equilibrium of one command near a pose with the
eyelet states of the equilibrium the step starts from as the trial, and
changes one state at a time until they are consistent (the rules in
:mod:`tenstack.statics.friction`): a slipping eyelet whose cable moved
against its slip direction sticks, a sticking one whose tension ratio left
the friction cone slips, taut/slack cables (length control) and contacts are
the active set they are without friction. A cable loaded from slack has no
tension to stick with and slips the way it moves. The eyelet events of the
step (state changes) are added to the state's history.

Length control with both cables taut: where the second cable goes taut (at
zero tension) while the stack's motion draws it out through its eyelets,
there can be no consistent state at all, and that is the model's physics,
not the search's: at the failing step of the design h = 0.2, 1, 0.2,
l = 1, 0.8 (3 segments, mu = 0.1, lengths 3.1507, 3.5507) all 9 states of
its two intermediate eyelets were solved: slipping in gives a positive
tension but the cable slides out; slipping out (at either eyelet) gives a
negative tension, so the cable would be slack, and then it is longer than
its command; sticking at both over-constrains the stack (n + 2 length
conditions on n joints, Newton diverges: a statically indeterminate, locked
state that only a compliant cable would resolve). An inextensible cable on
a rigid winch has no quasi-static equilibrium there (a frictional
inconsistency, like Painleve's), which is reported as :data:`GOING_TAUT`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, material
from tenstack.statics.command import Command
from tenstack.statics.contacts import Constraint, touches_to_add
from tenstack.statics.eyelets import (
    SLIP_IN,
    SLIP_OUT,
    EyeletEvent,
    FrictionState,
    Setting,
    eyelet_events,
    newton_friction,
)
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.friction_rates import (
    IMPENDING_CONE_RTOL,
    IMPENDING_RTOL,
    sliding_rates,
)
from tenstack.statics.model import FloatArray, StackModel, evaluate
from tenstack.statics.solvers import ACTIVE_SET_ROUNDS, Solved, State

#: A slipping eyelet sticks once the length beyond it moves against its slip by this x size.
SLIDE_RTOL = 1e-12
#: A sticking eyelet slips once its tension ratio leaves the cone by this (relative).
CONE_RTOL = 1e-11
#: A step of the commanded lengths below this x size may settle a cable going taut
#: untracked (:func:`settle`).
UNTRACKED_RTOL = 1e-9


#: Length control, a cable going taut with friction (module docstring).
GOING_TAUT = ("a cable going taut under friction has no consistent eyelet state: slipping "
              "in contradicts its sliding, slipping out needs a negative tension (then it "
              "is slack and too long), sticking over-constrains the stack")


#: Inextensible cables, the loop ending in more holding constraints than joints.
LOCKED = ("no consistent eyelet state: the states tried contradict themselves and the "
          "last, {k} sticking eyelets, winches and contacts on {n} joints, over-constrains "
          "the stack (its tensions statically indeterminate; compliant cables, a cable "
          "stiffness EA, make them determinate)")


#: The loop's changes went round (:func:`settle` then changes one eyelet first).
CYCLE = "eyelet states cycle (a degenerate command)"


def finished(st: FrictionState, ey: Eyelets, length: bool, winch: np.ndarray,
              u: Command, history: tuple[EyeletEvent, ...]) -> FrictionState:
    """The solved state with its actuator tensions (length control: the winch side of
    the base eyelet), winch directions, command and history."""
    lam = st.lam
    if length:
        assert st.chain is not None
        grow = np.exp(winch * ey.mu[:, 0] * st.chain.phi[:, 0])
        lam = np.where(st.slack, 0.0, np.maximum(st.pieces[:, 0], 0.0) * grow)
    return replace(st, lam=np.asarray(lam, float), winch=np.asarray(winch, np.int64),
                   command=np.asarray(u.cables, float).copy(), load=u.load.copy(),
                   history=history)


def settle(m: StackModel, ey: Eyelets, prev: FrictionState, a0: FloatArray, u: Command,
           length: bool, maxit: int, cons: tuple[Constraint, ...] | None = None,
           mu: FloatArray | None = None, trial: FrictionState | None = None) -> Solved:
    """The equilibrium for ``u`` near a0, the eyelet states consistent (module docstring).

    ``prev`` is the equilibrium the step starts from: its states are the
    trial (or ``trial``'s, at its pose: the states of the rate problem,
    :func:`tenstack.statics.friction_rates.rate_states`), its lengths beyond
    every eyelet the references of those that stick.

    Length control, a compliant cable going taut in the step: where the states
    cannot be made consistent, they are sought again without asking that
    cable's slipping eyelets whether their sliding turned within the step
    (:func:`inconsistent`): it was slack at the step's start, its slack spread
    over the pieces only by assumption (:func:`_taut_from_slack`), so its
    "sliding over the step" has no history to have turned against. (Reeling
    both cables in from the straight rest pose: every wrap angle, so every
    cone, grows from 0 with the step, the cone and that rate contradicted each
    other at any step length, and the path could not start.) Only then, and
    only at a step below :data:`UNTRACKED_RTOL` x size, which the
    continuation's halving reaches only where every longer step failed: a
    path that settled before is unchanged.

    Where changing one eyelet at a time cycles, the loop is started again from the
    trial with one eyelet changed, base first (:func:`_one_changed`).
    """
    first = _settle(m, ey, prev, a0, u, length, maxit, cons, mu, False, trial)
    short = float(np.abs(u.cables - prev.command).max()) <= UNTRACKED_RTOL * ey.size
    if isinstance(first, Failure) and short and length and ey.compliance and bool(
            prev.slack.any()):
        again = _settle(m, ey, prev, a0, u, length, maxit, cons, mu, True, trial)
        if isinstance(again, State):
            return again
    if isinstance(first, Failure) and first.message == CYCLE:
        for other in _one_changed(ey, prev if trial is None else trial, length):
            again = _settle(m, ey, prev, a0, u, length, maxit, cons, mu, False, other)
            if isinstance(again, State):
                return again
    return first


def _one_changed(ey: Eyelets, st: FrictionState, length: bool) -> list[FrictionState]:
    """``st`` with one eyelet in another state (stick, slip in, slip out), base first.

    The loop changes the first contradicted eyelet, base first, and that can cycle
    where another change is consistent: reeling both compliant cables (EA = 1000) in
    from rest by (0.1, 0.05), the right cable's A-plate eyelet left its cone first
    and its slip drove the left cable's A-plate eyelet against its slip, round and
    round, while its B-plate eyelet slipping out is consistent.
    """
    out = []
    for e in range(st.held.shape[1]):
        for j in (0, 1):
            if st.slack[j] or ey.mu[j, e] == 0 or (length and e == 0):
                continue
            now = 0 if st.held[j, e] else int(st.sign[j, e])
            for state in (0, SLIP_IN, SLIP_OUT):
                if state != now:
                    held, sign = st.held.copy(), st.sign.copy()
                    held[j, e] = state == 0
                    sign[j, e] = sign[j, e] if state == 0 else state
                    out.append(replace(st, held=held, sign=sign))
    return out


def _settle(m: StackModel, ey: Eyelets, prev: FrictionState, a0: FloatArray, u: Command,
            length: bool, maxit: int, cons: tuple[Constraint, ...] | None,
            mu: FloatArray | None, untracked: bool, trial: FrictionState | None) -> Solved:
    """:func:`settle`; ``untracked``: a cable gone taut in the step is not asked whether
    its sliding turned within it."""
    n = m.n
    start = beyond(material(ey, prev.ev.rho, prev.pieces))
    states = prev if trial is None else trial
    held, sign, winch = states.held.copy(), states.sign.copy(), prev.winch.copy()
    lam = prev.pieces.copy()
    cons = prev.contacts if cons is None else tuple(cons)
    mus = prev.mu if mu is None else np.asarray(mu, float)
    active = set(prev.active)
    fresh = np.zeros(2, bool)
    # length control: a compliant cable gone taut in this step (where ``untracked``)
    taut_now = np.zeros(2, bool)
    if length:
        dc = u.cables - prev.command
        winch = np.where(dc < 0, SLIP_IN, np.where(dc > 0, SLIP_OUT, winch))
    else:
        again = prev.slack & (u.cables > 0)  # a slack cable pulled again is loaded
        # its trial: slipping the way the predicted pose a0 moves it (in where the
        # length beyond shortens); the loop below corrects a wrong guess, so this
        # only saves the solves that would correct the default "slip in"
        moved = beyond(evaluate(m, np.asarray(a0, float), np.zeros(2), u.load).rho) - start
        held[again] = False
        sign[again] = np.where(moved[again] > SLIDE_RTOL * ey.size, SLIP_OUT, SLIP_IN)
        fresh = again
    a = np.asarray(a0, float)
    seen: set[tuple[object, ...]] = set()
    by_rate = True
    turned = False
    toggled = False  # length control: a cable went taut or slack in this loop
    bodies = len(m.checks.pairs) > 0
    for _ in range(4 * ACTIVE_SET_ROUNDS + 4 * n):
        act = tuple(sorted(active))
        slack = ~np.isin(np.arange(2), act) if length else u.cables <= 0
        h = held & ~slack[:, None]
        refs = start.copy()
        if length:
            h[~slack, 0] = True
            refs[:, 0] = u.cables
        key = (h.tobytes(), sign.tobytes(), act, frozenset(c.key for c in cons))
        if key in seen:
            if not by_rate:
                if toggled:
                    return Failure(Reason.DEGENERATE, GOING_TAUT)
                return Failure(Reason.DEGENERATE, CYCLE)
            if turned:
                # an eyelet turned within the step (it slid its way, then against it):
                # neither state holds at the step's end; the continuation halves the
                # step to where it turned (inconsistent)
                return Failure(Reason.NOT_CONVERGED, "an eyelet's sliding turned within "
                               "the step (stick and slip both inconsistent at its end)")
            # stick and slip both contradicted only by the sliding rate: the eyelet is
            # on the cone without sliding (impending slip), which the slip state is
            by_rate = False
            seen.clear()
        seen.add(key)
        s = Setting(ey, h, sign, slack, refs, np.zeros(2) if length else u.cables, u.load)
        # a held eyelet starts from the tension it held with: in a nearly locked stack the
        # multipliers are nearly free, and Newton would keep a tried slip state's tension
        lam = np.where(h & prev.held, prev.pieces, lam)
        res = newton_friction(m, s, a, lam, cons, mus, act, maxit)
        if isinstance(res, Failure):
            if length and len(active) < 2 and res.reason is not Reason.ZERO_LENGTH:
                for j in {0, 1} - active:  # maybe both cables must be taut
                    active.add(j)
                    if ey.compliance:
                        _taut_from_slack(ey, prev, u, j, start, held, lam)
                        taut_now[j] = untracked
                continue
            k = int(h.sum()) + len(cons)
            if res.reason is Reason.SINGULAR_HESSIAN and not ey.compliance and k > n:
                # the states reached over-constrain the stack: the model's physics
                return Failure(res.reason, LOCKED.format(k=k, n=n))
            return res
        assert res.chain is not None
        a, lam, cons, mus = res.a, res.pieces.copy(), res.contacts, res.mu
        scale = m.stiffness * m.size + float(np.abs(res.pieces).sum()) + float(
            np.abs(res.mu).sum())
        neg = [k for k in range(len(cons)) if mus[k] < -1e-12 * scale]
        if neg:
            k = min(neg, key=lambda i: mus[i])
            cons, mus = cons[:k] + cons[k + 1:], np.delete(mus, k)
            continue
        if length:
            drop = [j for j in act if res.pieces[j, 0] < -1e-12 * scale]
            add = [j for j in (0, 1) if j not in active
                   and res.ev.lengths[j] > u.cables[j] + 1e-10 * m.size]
            if drop or add:
                toggled = True
                if drop:
                    active.discard(drop[0])
                else:
                    active.add(add[0])
                    lam[add[0], 0] = 0.0
                    if ey.compliance:
                        _taut_from_slack(ey, prev, u, add[0], start, held, lam)
                        taut_now[add[0]] = untracked
                continue
        du = Command(u.cables - prev.command, u.force - prev.load[:2],
                     u.moment - float(prev.load[2]))
        # an eyelet turns within a step only on a smooth stretch of the path: where the
        # contacts change the rate jumps (a kink the contact halving locates)
        smooth = {c.key for c in res.contacts} == {c.key for c in prev.contacts}
        change = inconsistent(res, s, start, length, du if by_rate else None,
                               (fresh | taut_now) if smooth else None)
        if change is not None:
            j, e, state, late = change
            turned |= late
            if state == 0 and fresh[j]:
                # a cable loaded from slack had no tension to stick with: it slips the
                # way it moves
                state = -int(sign[j, e])
            held[j, e] = state == 0
            if state != 0:
                sign[j, e] = state
            continue
        if bodies:
            grown = touches_to_add(m, prev.a, res.a, res.contacts)
            if grown is not None:
                cons, mus = grown, np.concatenate([mus, np.zeros(len(grown) - len(cons))])
                continue
        done = replace(res, held=h, sign=sign.copy())
        return finished(done, ey, length, winch, u,
                         prev.history + eyelet_events(m, prev, done, winch, u))
    return Failure(Reason.DEGENERATE, "no consistent eyelet states")


def _taut_from_slack(ey: Eyelets, prev: FrictionState, u: Command, j: int,
                     start: FloatArray, held: np.ndarray, lam: FloatArray) -> None:
    """A compliant cable going taut (length control): it starts sticking at every
    eyelet with friction, from zero tension (in place: ``start``, ``held``, ``lam``).

    A slack cable has no tension to hold its cable anywhere, so nothing
    distinguishes its pieces: its unstretched length L is taken spread over them
    in proportion to their lengths at the step's start (uniform slack; the
    continuation's halving puts that start at the onset, where the slack is
    nil). From there the stack's motion stretches the pieces, their tensions
    follow from the stretches (T = EA (rho/m - 1)), and the cone decides which
    eyelet slips: the state an inextensible cable lacks (module docstring).
    """
    ell = beyond(prev.ev.rho)[j]
    start[j] = ell * (u.cables[j] / ell[0])
    held[j, 1:] = ey.mu[j, 1:] > 0
    lam[j] = 0.0


def _locked(st: FrictionState) -> bool:
    """Whether the constraints that stay put as the command moves -- sticking eyelets
    and contacts, not the winches of length control -- leave the stack no free
    motion (their gradients span every joint)."""
    rows = st.rows()
    n = st.a.shape[0]
    if st.active and len(st.grows):
        hj, he = np.nonzero(st.held)
        winch = np.isin(hj, st.active) & (he == 0)
        rows = np.delete(rows, np.flatnonzero(winch), axis=0)
    return bool(len(rows) >= n and int(np.linalg.matrix_rank(rows)) == n)


def inconsistent(st: FrictionState, s: Setting, start: FloatArray, length: bool,
                  du: Command | None, fresh: np.ndarray | None = None
                  ) -> tuple[int, int, int, bool] | None:
    """The first eyelet (base first) whose state the solution contradicts, its new
    state (0: stick, or the slip direction) and whether by the rate at the step's
    end only (it turned within the step), or None.

    A slipping eyelet contradicts its state where the cable moved through it
    against its slip direction over the step; where the step is too short for
    the motion to be resolved (below ``SLIDE_RTOL`` x size: the step halving of
    the continuation locating a reversal at the step's start) the direction is
    the sign of its rate along the step with the states held (the tangent),
    unless ``du`` is None. A slipping eyelet whose cable moved its way over the
    step but, at the step's end, slides against it (the rate, again) turned
    within the step: it sticks too, and the continuation's halving locates
    where the rate is zero (without this the stick starts at the end of a step
    whose net motion still went its way, late: alpha off by ~1e-3 on a path
    with a step of 0.5 N). Not for a cable loaded from slack this step
    (``fresh``): it slips the way it moved from the step's start; not at all
    where ``fresh`` is None (the contacts changed over the step).

    Where the state is locked (the contacts and sticking eyelets leave no free
    motion, :func:`_locked`) no slipping eyelet is made to stick: the cable can
    slide nowhere, so sticking or slipping there gives the same pose and differs
    only in how the tension is shared, and sticking would leave it indeterminate
    (more conditions than joints: the Newton system is singular). It is taken as
    slipping, the determinate state of impending slip, as an eyelet on the cone
    without sliding is (:func:`settle`). (The latching design h = 0.6, 0.25, 0.7,
    l = 1, 0.5 at mu = 0.1, loaded past T = 0.668, lies on C's plate with two
    vertices of A's: the step's closing of the second gap moved the base
    eyelet's length by 3e-11, and its stick diverged.)
    """
    assert st.chain is not None
    T, phi, mu = st.pieces, st.chain.phi, s.ey.mu
    ell = beyond(material(s.ey, st.ev.rho, T))
    tol_l = SLIDE_RTOL * s.ey.size
    cone_rtol = CONE_RTOL
    if du is None:
        # stick and slip both contradicted: a sliding against the slip this small next
        # to the step's motion is none, and so is a ratio this close outside the cone:
        # the eyelet is on its cone's bound, impending slip (friction_rates)
        taut = ~s.slack
        tol_l = max(tol_l, IMPENDING_RTOL * float(np.abs(ell - start)[taut].sum()))
        cone_rtol = IMPENDING_CONE_RTOL
    rate: FloatArray | None = None
    floor = 0.0
    locked: bool | None = None  # found when first needed (an SVD)
    for e in range(T.shape[1]):
        for j in (0, 1):
            if s.slack[j] or mu[j, e] == 0 or (length and e == 0):
                continue
            t_low = s.actuator[j] if e == 0 else T[j, e - 1]
            if s.held[j, e]:
                lo, hi = t_low * np.exp(-mu[j, e] * phi[j, e]), t_low * np.exp(mu[j, e] * phi[j, e])
                tol = cone_rtol * (abs(t_low) + abs(T[j, e]))
                if T[j, e] < lo - tol:
                    return j, e, SLIP_IN, False
                if T[j, e] > hi + tol:
                    return j, e, SLIP_OUT, False
                continue
            moved = ell[j, e] - start[j, e]
            if abs(moved) <= tol_l and du is not None:
                if rate is None:
                    rate, floor = sliding_rates(st, s.ey, du, length)
                moved = float(rate[j, e])
                moved = 0.0 if abs(moved) <= floor else 2.0 * tol_l * float(np.sign(moved))
            if (s.sign[j, e] == SLIP_IN and moved > tol_l) or \
                    (s.sign[j, e] == SLIP_OUT and moved < -tol_l):
                locked = _locked(st) if locked is None else locked
                if locked:
                    continue
                return j, e, 0, False
            if du is None or fresh is None or fresh[j]:
                continue
            if rate is None:
                rate, floor = sliding_rates(st, s.ey, du, length)
            # (a rate below SLIDE_RTOL x size per unit step is none: bodies that lock
            # the stack leave only round-off)
            if float(rate[j, e]) * s.sign[j, e] > max(floor, tol_l):
                locked = _locked(st) if locked is None else locked
                if locked:
                    continue
                return j, e, 0, True
    return None
