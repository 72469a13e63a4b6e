"""Eyelet friction as control modes: the return mapping of stick and slip on a path.

:class:`FrictionTension` and :class:`FrictionLength` are the paper's two
control modes (:mod:`tenstack.statics.control`) with eyelet friction
(:mod:`tenstack.statics.eyelets`, :mod:`tenstack.statics.capstan`). The
continuation (:mod:`tenstack.statics.continuation`) follows them like any
mode: each step is solved warm from the last equilibrium with that
equilibrium's eyelet states as the trial (a return-mapping loop,
:func:`tenstack.statics.return_mapping.settle`):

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
way its cable moves over the jump (with compliant cables the fall has a stick
state of its own: :mod:`tenstack.statics.friction_fall`), and the landing
equilibrium is solved with those states. With every mu = 0 none of this runs: :func:`friction_mode`
returns the frictionless mode itself, whose results are the paper's model
bit for bit.
"""

from __future__ import annotations

from dataclasses import replace
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.capstan import Eyelets, beyond, chain, material, wrap_angles
from tenstack.statics.command import Command
from tenstack.statics.contacts import Constraint
from tenstack.statics.control import ControlMode, LengthControl, Mode, TensionControl
from tenstack.statics.descent import descend
from tenstack.statics.eyelets import (
    SLIP_IN,
    SLIP_OUT,
    EyeletEvent,
    EyeletReport,
    FrictionState,
    Setting,
    eyelet_events,
    eyelet_states,
    newton_friction,
)
from tenstack.statics.failures import Failure
from tenstack.statics.friction_fall import fall_path
from tenstack.statics.friction_rates import friction_tangent, rate_states
from tenstack.statics.model import Eval, FloatArray, StackModel, evaluate, model
from tenstack.statics.return_mapping import finished, settle
from tenstack.statics.solvers import NEWTON_MAXIT, Solved, State
from tenstack.statics.stability import smallest_real_part, stability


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

    @property
    def can_stall(self) -> bool:
        return not self.ey.compliance  # a compliant cable stretches instead

    def stall(self, st: State, failure: Failure) -> Failure:
        return failure if self.ey.compliance else self.base.stall(st, failure)

    def constraint_residual(self, lengths: FloatArray, tensions: FloatArray,
                            commanded: FloatArray) -> float:
        return self.base.constraint_residual(lengths, tensions, commanded)

    # -- what friction changes
    def initial_state(self, rest: State) -> State:
        st = self.base.initial_state(rest)
        return self.friction_state(self.m, st, self.start_command(rest))

    def solve(self, m: StackModel, st: State, a: FloatArray, u: Command,
              maxit: int = NEWTON_MAXIT) -> Solved:
        """The step from ``st`` to ``u``: its return mapping starts from the states
        consistent along the step (:func:`tenstack.statics.friction_rates.rate_states`)."""
        fs = self.friction_state(m, st, u)
        du = Command(u.cables - fs.command, u.force - fs.load[:2], u.moment - float(fs.load[2]))
        trial = rate_states(m, self.ey, fs, du, self.length)
        return settle(m, self.ey, fs, a, u, self.length, maxit, trial=trial)

    def tangent(self, m: StackModel, st: State, du: Command,
                u: Command | None = None) -> FloatArray:
        try:
            fs = self.friction_state(m, st, u)
        except ValueError:
            # a plain state the continuation made up (a predictor with another cable
            # taut) that no friction state holds: no tangent, the corrector solves
            return np.zeros(m.n)
        again = fs.slack & (du.cables > 0) if not self.length else np.zeros(2, bool)
        if again.any():
            # a slack cable the path loads acts through the capstan factors it will
            # slip with (taken as slipping in; tension 0, so the Newton matrix holds):
            # the predictor leaves rest along the loading, not along nothing
            sign = np.where(again[:, None], SLIP_IN, fs.sign)
            fs = replace(fs, chain=chain(self.ey, fs.a, fs.held, sign,
                                         np.zeros(2), fs.pieces, fs.slack & ~again))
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
        equilibrium with every eyelet slipping the way its cable moved (module docstring).

        The landing is settled from trial states (every eyelet slipping, or the fall's
        own stick states), not from ``st``'s: its eyelet events are taken against the
        states before the fall, so the history stays a chain, each event's ``before``
        the state last logged (an eyelet that sticks before and after logs none; a
        log of "slip-in -> stick" for an eyelet stuck all along made
        :func:`~tenstack.statics.friction_jacobian.held_rates` give up, issue 12's
        way back)."""
        fs = self.friction_state(m, st, u)
        landed = self._fall(m, fs, a0, u)
        if isinstance(landed, FrictionState):
            return replace(landed, history=fs.history + eyelet_events(
                m, fs, landed, landed.winch, u))
        return landed

    def _fall(self, m: StackModel, fs: FrictionState, a0: FloatArray, u: Command) -> Solved:
        """:meth:`fall` from ``fs``, the landing's history as settled."""
        if not self.length or self.ey.compliance:
            # not a descent of Pi: the forces are no gradient (tenstack.statics.friction_fall);
            # a compliant cable in length control falls with the tensions its stretch gives
            act = fs.lam.copy() if self.length else u.cables
            fell = fall_path(m, self.ey, fs, a0, act, u.load,
                             u.cables if self.length else None)
            a1, sign, stops = fell.a, fell.sign, fell.stops
            cons: tuple[Constraint, ...] = stops
            mus = np.zeros(len(stops))
            if fell.landed and fell.state is not None:
                # a compliant cable's fall ends with its eyelets' stick states: the
                # landing is settled from them (tenstack.statics.fall_stick.Sticking);
                # where they settle to no consistent state, from the slip directions
                first = settle(m, self.ey, fell.state, a1, u, self.length, NEWTON_MAXIT,
                               cons=cons, mu=mus)
                if isinstance(first, State):
                    return first
            if not fell.landed:
                # the piece tensions where the motion stopped, frozen for the descent
                pieces = chain(self.ey, a1, np.zeros_like(fs.held), sign, act,
                               np.zeros_like(fs.pieces), act <= 0).tensions
                near = descend(m, a1, pieces, u.load, False, stops)
                if isinstance(near, Failure):
                    return near
                a1, cons, mus = near.a, near.contacts, near.mu
            return self._land(m, fs, a1, sign, u, cons, mus)
        landed = self.base.descend(m, a0, u, fs.lam, False, fs.contacts)
        if isinstance(landed, Failure):
            return landed
        before = beyond(fs.ev.rho)
        after = beyond(evaluate(m, landed.a, np.zeros(2), u.load).rho)
        sign = np.where(after <= before, SLIP_IN, SLIP_OUT)
        return self._land(m, fs, landed.a, sign, u, landed.contacts, landed.mu)

    def _land(self, m: StackModel, fs: FrictionState, a: FloatArray, sign: np.ndarray,
              u: Command, cons: tuple[Constraint, ...], mus: FloatArray) -> Solved:
        """The landing equilibrium of a fall that stopped at ``a`` (module docstring).

        An eyelet the landing's correction moves against its slip direction sticks;
        first it is taken to hold the length beyond it it had at the fold (its net
        sliding over the fall reversed: as if it had held through the fall), and
        where that has no equilibrium, the one it has where the fall stopped
        (:func:`_landing`).
        """
        held = np.zeros_like(fs.held)
        first = settle(m, self.ey, replace(fs, held=held, sign=sign), a, u, self.length,
                       NEWTON_MAXIT, cons=cons, mu=mus)
        if isinstance(first, State):
            return first
        return settle(m, self.ey, _landing(m, fs, a, sign, u), a, u, self.length, NEWTON_MAXIT,
                      cons=cons, mu=mus)

    def stationary_points(self, m: StackModel, a0: FloatArray, u: Command) -> list[State]:
        return []  # with friction the equilibria depend on the path: no set to enumerate

    def residual(self, st: State, u: Command) -> float:
        resid = super().residual(st, u)
        if self.length and st.active:
            act = list(st.active)
            lengths = st.ev.lengths
            if self.ey.compliance and isinstance(st, FrictionState):
                lengths = material(self.ey, st.ev.rho, st.pieces).sum(axis=1)
            resid = max(resid, float(np.abs(lengths[act] - u.cables[act]).max()))
        return resid

    def report(self, m: StackModel, st: State) -> EyeletReport | None:
        fs = self.friction_state(m, st)
        assert fs.chain is not None
        before = np.hstack([fs.lam[:, None], fs.pieces[:, :-1]])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(fs.slack[:, None], np.nan, fs.pieces / before)
        unstretched = None if not self.ey.compliance else material(
            self.ey, fs.ev.rho, fs.pieces).sum(axis=1)
        return EyeletReport(fs.lam.copy(), fs.pieces.copy(), fs.chain.phi.copy(),
                            fs.chain.sigma.copy(), eyelet_states(fs), ratio, fs.history,
                            unstretched, stability(m, fs).label, smallest_real_part(fs))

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
    and the cables are inextensible (the frictionless code path, unchanged) unless
    ``force`` (tests: the friction machinery at mu = 0)."""
    if cables is None or (cables.frictionless and cables.stiffness is None and not force):
        return mode
    if isinstance(mode, FrictionControl):
        mode = mode.base
    ey = Eyelets.build(stack, cables)
    cls = FrictionLength if isinstance(mode, LengthControl) else FrictionTension
    return cls(model(stack), ey)


def _landing(m: StackModel, fs: FrictionState, a: FloatArray, sign: np.ndarray,
             u: Command) -> FrictionState:
    """The state the landing of a fall is settled from: every eyelet slipping the way
    its cable moved, at the landing pose ``a``.

    The cable slid through every eyelet during the fall, so an eyelet that sticks
    at the landing holds the length beyond it *there* (not the one it had at the
    fold, which it could only regain by sliding back: the landing of the latching
    design at mu = 0.1 diverged on that), and the landing's Newton correction is
    judged against its slip direction from there.
    """
    ev = evaluate(m, a, np.zeros(2), u.load)
    return replace(fs, a=np.asarray(a, float).copy(), ev=ev, held=np.zeros_like(fs.held),
                   sign=np.asarray(sign, np.int64))


def at_pose(m: StackModel, ey: Eyelets, st: State, held: np.ndarray, sign: np.ndarray,
            winch: np.ndarray, u: Command, length: bool, pieces: FloatArray | None = None,
            history: tuple[EyeletEvent, ...] = ()) -> FrictionState:
    """The friction state at ``st``'s pose with these eyelet states, solved there
    (the holding eyelets keep the lengths they have; the pose moves only if the
    states do not hold it)."""
    n = m.n
    slack = ~np.isin(np.arange(2), st.active) if length else u.cables <= 0
    held = held & ~slack[:, None]
    refs = beyond(st.ev.rho if pieces is None else material(ey, st.ev.rho, pieces))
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
    return finished(res, ey, length, winch, u, history)
