"""Eyelet friction as control modes: the return mapping of stick and slip on a path.

:class:`FrictionTension` and :class:`FrictionLength` are the paper's two
control modes (:mod:`tenstack.statics.control`) with eyelet friction
(:mod:`tenstack.statics.eyelets`, :mod:`tenstack.statics.capstan`). The
continuation (:mod:`tenstack.statics.continuation`) follows them like any
mode: each step is solved warm from the last equilibrium with that
equilibrium's eyelet states as the trial (a return-mapping loop, :func:`settle`):

* a slipping eyelet whose cable would slide against its slip direction over
  the step (the length beyond it grows while it slips in, or shrinks while it
  slips out) sticks: it holds the length beyond it at the step's start;
* a sticking eyelet whose tension ratio leaves the friction cone slips, in the
  direction of the higher tension;
* in length control taut and slack cables, and in both modes the contacts, are
  the active set they are without friction;

one change at a time, base first (a tension change travels from the actuator
towards the tip), until the states are consistent. A change of state changes
the state's ``touching`` set, so the continuation halves its step to locate it
(an *eyelet event*, in the state's ``history``). A snap-through is a fast
motion: the mechanism falls with the piece tensions it had (a descent that
stops at bodies, :mod:`tenstack.statics.descent`), every eyelet slipping the
way its cable moves over the jump, and the landing equilibrium is solved with
those states. With every mu = 0 none of this runs: :func:`friction_mode`
returns the frictionless mode itself, whose results are the paper's model
bit for bit.
"""

from __future__ import annotations

from dataclasses import replace
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from tenstack.kinematics.clearance import feature_valid, smallest_gap, touching
from tenstack.model.cables import Cables
from tenstack.model.stack import Stack, segment_names
from tenstack.statics.capstan import Eyelets, beyond, chain, wrap_angles
from tenstack.statics.command import Command
from tenstack.statics.contacts import ACTIVATE_RTOL, Constraint, Touch
from tenstack.statics.control import ControlMode, LengthControl, Mode, TensionControl
from tenstack.statics.descent import descend
from tenstack.statics.eyelets import (
    SLIP_IN,
    SLIP_OUT,
    EyeletEvent,
    EyeletReport,
    FrictionState,
    Setting,
    eyelet_states,
    friction_tangent,
    newton_friction,
)
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.friction_fall import fall_path
from tenstack.statics.model import Eval, FloatArray, StackModel, evaluate, model
from tenstack.statics.solvers import ACTIVE_SET_ROUNDS, NEWTON_MAXIT, Solved, State

#: A slipping eyelet sticks once the length beyond it moves against its slip by this x size.
SLIDE_RTOL = 1e-12
#: A sticking eyelet slips once its tension ratio leaves the cone by this (relative).
CONE_RTOL = 1e-11
#: A rate of sliding below this fraction of the rates of the pieces' lengths is none.
RATE_RTOL = 1e-9


class FrictionControl(ControlMode):
    """A control mode with eyelet friction over the frictionless ``base`` mode.

    One instance per stack and cable model (it holds the compiled
    :class:`~tenstack.statics.capstan.Eyelets`); it changes no state.
    """

    base: ClassVar[ControlMode]
    length: ClassVar[bool]

    def __init__(self, m: StackModel, ey: Eyelets) -> None:
        self.m = m
        self.ey = ey

    # -- what the frictionless mode answers
    def validate(self, values: ArrayLike) -> FloatArray:
        return self.base.validate(values)

    def pull(self, ev: Eval, cables: FloatArray) -> FloatArray:
        return self.base.pull(ev, cables)

    def start_command(self, rest: State) -> Command:
        return self.base.start_command(rest)

    def pay_out(self, u0: Command, u: Command) -> list[Command]:
        return self.base.pay_out(u0, u)

    def commanded(self, cables: FloatArray) -> FloatArray | None:
        return self.base.commanded(cables)

    def known_tensions(self, u: Command) -> FloatArray:
        return self.base.known_tensions(u)

    def taut(self, tensions: FloatArray) -> tuple[int, ...]:
        return self.base.taut(tensions)

    def stall(self, st: State, failure: Failure) -> Failure:
        return self.base.stall(st, failure)

    def constraint_residual(self, lengths: FloatArray, tensions: FloatArray,
                            commanded: FloatArray) -> float:
        return self.base.constraint_residual(lengths, tensions, commanded)

    # -- what friction changes
    def initial_state(self, rest: State) -> State:
        st = self.base.initial_state(rest)
        return self.friction_state(self.m, st, self.start_command(rest))

    def solve(self, m: StackModel, st: State, a: FloatArray, u: Command,
              maxit: int = NEWTON_MAXIT) -> Solved:
        return settle(m, self.ey, self.friction_state(m, st, u), a, u, self.length, maxit)

    def tangent(self, m: StackModel, st: State, du: Command,
                u: Command | None = None) -> FloatArray:
        try:
            fs = self.friction_state(m, st, u)
        except ValueError:
            # a plain state the continuation made up (a predictor with another cable
            # taut) that no friction state holds: no tangent, the corrector solves
            return np.zeros(m.n)
        return friction_tangent(fs, du)

    def descend(self, m: StackModel, a0: FloatArray, u: Command, lam0: FloatArray | None,
                far: bool, cons: tuple[Constraint, ...] = ()) -> Solved:
        """Released at a0 under ``u``: the fall with the loading piece tensions there."""
        ev = evaluate(m, a0, np.zeros(2), u.load)
        taut = tuple(j for j in (0, 1) if self.length and ev.lengths[j] >= u.cables[j])
        plain = State(a0, np.zeros(2) if self.length else u.cables.copy(), taut, ev, cons,
                      np.zeros(len(cons)))
        return self.fall(m, self.friction_state(m, plain, u), a0, u, None)

    def fall(self, m: StackModel, st: State, a0: FloatArray, u: Command,
             hint: FloatArray | None) -> Solved:
        """The snap-through: a descent with ``st``'s piece tensions frozen, then the
        equilibrium with every eyelet slipping the way its cable moved (module docstring)."""
        fs = self.friction_state(m, st, u)
        if not self.length:
            # not a descent of Pi: the forces are no gradient (tenstack.statics.friction_fall)
            a1, sign, stops, landed_ = fall_path(m, self.ey, fs, a0, u.cables, u.load)
            cons: tuple[Constraint, ...] = stops
            mus = np.zeros(len(stops))
            if not landed_:
                # the piece tensions where the motion stopped, frozen for the descent
                pieces = chain(self.ey, a1, np.zeros_like(fs.held), sign, u.cables,
                               np.zeros_like(fs.pieces), u.cables <= 0).tensions
                near = descend(m, a1, pieces, u.load, False, stops)
                if isinstance(near, Failure):
                    return near
                a1, cons, mus = near.a, near.contacts, near.mu
            return settle(m, self.ey, replace(fs, held=np.zeros_like(fs.held), sign=sign), a1,
                          u, False, NEWTON_MAXIT, cons=cons, mu=mus)
        landed = self.base.descend(m, a0, u, fs.lam, False, fs.contacts)
        if isinstance(landed, Failure):
            return landed
        before = beyond(fs.ev.rho)
        after = beyond(evaluate(m, landed.a, np.zeros(2), u.load).rho)
        sign = np.where(after <= before, SLIP_IN, SLIP_OUT)
        held = np.zeros_like(fs.held)
        return settle(m, self.ey, replace(fs, held=held, sign=sign), landed.a, u, self.length,
                      NEWTON_MAXIT, cons=landed.contacts, mu=landed.mu)

    def stationary_points(self, m: StackModel, a0: FloatArray, u: Command) -> list[State]:
        return []  # with friction the equilibria depend on the path: no set to enumerate

    def residual(self, st: State, u: Command) -> float:
        resid = super().residual(st, u)
        if self.length and st.active:
            act = list(st.active)
            resid = max(resid, float(np.abs(st.ev.lengths[act] - u.cables[act]).max()))
        return resid

    def report(self, m: StackModel, st: State) -> EyeletReport | None:
        fs = self.friction_state(m, st)
        assert fs.chain is not None
        before = np.hstack([fs.lam[:, None], fs.pieces[:, :-1]])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(fs.slack[:, None], np.nan, fs.pieces / before)
        return EyeletReport(fs.lam.copy(), fs.pieces.copy(), fs.chain.phi.copy(),
                            fs.chain.sigma.copy(), eyelet_states(fs), ratio, fs.history)

    def resume(self, m: StackModel, st: State, report: EyeletReport | None,
               u: Command) -> State:
        """The friction state of a reported equilibrium, its eyelet states read back."""
        if report is None:
            return self.friction_state(m, st, u)
        names = np.array(report.states)
        sign = np.where(names == "slip-out", SLIP_OUT, SLIP_IN)
        return at_pose(m, self.ey, st, names == "stick", sign, sign[:, 0].copy(), u,
                       self.length, report.pieces, report.events)

    def friction_state(self, m: StackModel, st: State, u: Command | None = None) -> FrictionState:
        """``st`` itself, or a plain state (a rest pose, a reported equilibrium) taken as
        loading: every eyelet of a taut cable slipping in."""
        if isinstance(st, FrictionState):
            return st
        if u is None:
            raise ValueError("a plain state needs its command to become a friction state")
        n = m.n
        return at_pose(m, self.ey, st, np.zeros((2, n), bool), np.full((2, n), SLIP_IN),
                       np.full(2, SLIP_IN), u, self.length)


class FrictionTension(FrictionControl):
    """Tension control with eyelet friction."""

    name: ClassVar[Mode] = "tension"
    base = TensionControl()
    length = False


class FrictionLength(FrictionControl):
    """Length control with eyelet friction."""

    name: ClassVar[Mode] = "length"
    base = LengthControl()
    length = True


def friction_mode(mode: ControlMode, stack: Stack, cables: Cables | None,
                  force: bool = False) -> ControlMode:
    """``mode`` with the eyelet friction of ``cables``; ``mode`` itself when every mu = 0
    (the frictionless code path, unchanged) unless ``force`` (tests: the friction
    machinery at mu = 0)."""
    if cables is None or (cables.frictionless and not force):
        return mode
    if isinstance(mode, FrictionControl):
        mode = mode.base
    ey = Eyelets.build(stack, cables)
    cls = FrictionLength if isinstance(mode, LengthControl) else FrictionTension
    return cls(model(stack), ey)


def at_pose(m: StackModel, ey: Eyelets, st: State, held: np.ndarray, sign: np.ndarray,
            winch: np.ndarray, u: Command, length: bool, pieces: FloatArray | None = None,
            history: tuple[EyeletEvent, ...] = ()) -> FrictionState:
    """The friction state at ``st``'s pose with these eyelet states, solved there
    (the holding eyelets keep the lengths they have; the pose moves only if the
    states do not hold it)."""
    n = m.n
    slack = ~np.isin(np.arange(2), st.active) if length else u.cables <= 0
    held = held & ~slack[:, None]
    refs = beyond(st.ev.rho)
    if length:
        held[~slack, 0] = True
        refs[:, 0] = np.where(slack, refs[:, 0], u.cables)
    lam = np.zeros((2, n)) if pieces is None else np.asarray(pieces, float).copy()
    if pieces is None and length:
        lam[:, 0] = st.lam * np.exp(-winch * ey.mu[:, 0] * wrap_angles(ey, st.a)[1][:, 0])
    act = np.zeros(2) if length else u.cables.copy()
    s = Setting(ey, held, sign, slack, refs, act, u.load)
    res = newton_friction(m, s, st.a, lam, st.contacts, st.mu, st.active, NEWTON_MAXIT)
    if isinstance(res, Failure):
        raise ValueError(f"no equilibrium with these eyelet states here: {res.message}")
    return _finished(res, ey, length, winch, u, history)


def _finished(st: FrictionState, ey: Eyelets, length: bool, winch: np.ndarray,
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
           mu: FloatArray | None = None) -> Solved:
    """The equilibrium for ``u`` near a0, the eyelet states consistent (module docstring).

    ``prev`` is the equilibrium the step starts from: its states are the
    trial, its lengths beyond every eyelet the references of those that stick.
    """
    n = m.n
    start = beyond(prev.ev.rho)
    held, sign, winch = prev.held.copy(), prev.sign.copy(), prev.winch.copy()
    lam = prev.pieces.copy()
    cons = prev.contacts if cons is None else tuple(cons)
    mus = prev.mu if mu is None else np.asarray(mu, float)
    active = set(prev.active)
    fresh = np.zeros(2, bool)
    if length:
        dc = u.cables - prev.command
        winch = np.where(dc < 0, SLIP_IN, np.where(dc > 0, SLIP_OUT, winch))
    else:
        again = prev.slack & (u.cables > 0)  # a slack cable pulled again is loaded
        held[again], sign[again] = False, SLIP_IN
        fresh = again
    a = np.asarray(a0, float)
    seen: set[tuple[object, ...]] = set()
    by_rate = True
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
                return Failure(Reason.DEGENERATE, "eyelet states cycle (a degenerate command)")
            # stick and slip both contradicted only by the sliding rate: the eyelet is
            # on the cone without sliding (impending slip), which the slip state is
            by_rate = False
            seen.clear()
        seen.add(key)
        s = Setting(ey, h, sign, slack, refs, np.zeros(2) if length else u.cables, u.load)
        res = newton_friction(m, s, a, lam, cons, mus, act, maxit)
        if isinstance(res, Failure):
            if length and len(active) < 2 and res.reason is not Reason.ZERO_LENGTH:
                active |= {0, 1}  # maybe both cables must be taut
                continue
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
                if drop:
                    active.discard(drop[0])
                else:
                    active.add(add[0])
                    lam[add[0], 0] = 0.0
                continue
        du = Command(u.cables - prev.command, u.force - prev.load[:2],
                     u.moment - float(prev.load[2]))
        change = _inconsistent(res, s, start, length, du if by_rate else None)
        if change is not None:
            j, e, state = change
            if state == 0 and fresh[j]:
                # a cable loaded from slack had no tension to stick with: it slips the
                # way it moves
                state = -int(sign[j, e])
            held[j, e] = state == 0
            if state != 0:
                sign[j, e] = state
            continue
        if bodies:
            grown = _touches(m, prev.a, res)
            if grown is not None:
                cons, mus = grown, np.concatenate([mus, np.zeros(len(grown) - len(cons))])
                continue
        done = replace(res, held=h, sign=sign.copy())
        return _finished(done, ey, length, winch, u,
                         prev.history + _events(m, prev, done, winch, u))
    return Failure(Reason.DEGENERATE, "no consistent eyelet states")


def _inconsistent(st: FrictionState, s: Setting, start: FloatArray, length: bool,
                  du: Command | None) -> tuple[int, int, int] | None:
    """The first eyelet (base first) whose state the solution contradicts, and its new
    state (0: stick, or the slip direction), or None.

    A slipping eyelet contradicts its state where the cable moved through it
    against its slip direction over the step; where the step is too short for
    the motion to be resolved (below ``SLIDE_RTOL`` x size: the step halving of
    the continuation locating a reversal at the step's start) the direction is
    the sign of its rate along the step with the states held (the tangent),
    unless ``du`` is None.
    """
    assert st.chain is not None
    T, phi, mu = st.pieces, st.chain.phi, s.ey.mu
    ell = beyond(st.ev.rho)
    tol_l = SLIDE_RTOL * s.ey.size
    rate: FloatArray | None = None
    floor = 0.0
    for e in range(T.shape[1]):
        for j in (0, 1):
            if s.slack[j] or mu[j, e] == 0 or (length and e == 0):
                continue
            t_low = s.actuator[j] if e == 0 else T[j, e - 1]
            if s.held[j, e]:
                lo, hi = t_low * np.exp(-mu[j, e] * phi[j, e]), t_low * np.exp(mu[j, e] * phi[j, e])
                tol = CONE_RTOL * (abs(t_low) + abs(T[j, e]))
                if T[j, e] < lo - tol:
                    return j, e, SLIP_IN
                if T[j, e] > hi + tol:
                    return j, e, SLIP_OUT
                continue
            moved = ell[j, e] - start[j, e]
            if abs(moved) <= tol_l and du is not None:
                if rate is None:
                    piece_rates = st.ev.drho * friction_tangent(st, du)
                    rate = beyond(piece_rates)
                    floor = float(np.abs(piece_rates).sum()) * RATE_RTOL
                moved = float(rate[j, e])
                moved = 0.0 if abs(moved) <= floor else 2.0 * tol_l * float(np.sign(moved))
            if (s.sign[j, e] == SLIP_IN and moved > tol_l) or \
                    (s.sign[j, e] == SLIP_OUT and moved < -tol_l):
                return j, e, 0
    return None


def _touches(m: StackModel, a_ref: FloatArray, st: FrictionState
             ) -> tuple[Constraint, ...] | None:
    """Contacts to add where bodies of different segments come closer than c (the
    touching feature found from the step's start), or None."""
    tol = ACTIVATE_RTOL * m.size
    cons = st.contacts
    P = None
    if any(isinstance(c, Touch) for c in cons):
        P = m.bodies.positions(st.a)
        cons = tuple(Touch(feature_valid(c.feature, P)) if isinstance(c, Touch) else c
                     for c in st.contacts)
        if any(x.key != y.key for x, y in zip(cons, st.contacts, strict=True)):
            return cons
    if smallest_gap(m.checks, st.a) >= m.clearance - tol:
        return None
    if P is None:
        P = m.bodies.positions(st.a)
    on = {c.key for c in cons}
    P_ref = m.bodies.positions(a_ref)
    new = [t for t in (Touch(f) for f in touching(m.checks, P_ref, P, m.clearance, tol))
           if t.key not in on]
    return (*cons, *new) if new else None


def _events(m: StackModel, prev: FrictionState, new: FrictionState, winch: np.ndarray,
            u: Command) -> tuple[EyeletEvent, ...]:
    """The eyelets whose state differs between ``prev`` and ``new``."""
    before = eyelet_states(prev)
    after = eyelet_states(replace(new, winch=np.asarray(winch, np.int64)))
    names = segment_names(m.n)
    out = []
    for j, side in enumerate(("left", "right")):
        for e in range(m.n):
            if before[j][e] != after[j][e]:
                t_low = new.lam[j] if e == 0 else new.pieces[j, e - 1]
                ratio = float(new.pieces[j, e] / t_low) if t_low != 0 else float("nan")
                out.append(EyeletEvent(side, e, "base" if e == 0 else f"{names[e - 1]} plate",
                                       before[j][e], after[j][e], u.values(),
                                       tuple(float(v) for v in new.a), ratio))
    return tuple(out)
