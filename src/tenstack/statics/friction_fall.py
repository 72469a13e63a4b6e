"""A snap-through with eyelet friction: the fall, as the motion of a non-gradient system.

Past a fold of a friction branch the mechanism moves fast to another
equilibrium. Without friction that is a descent of Pi
(:mod:`tenstack.statics.descent`). With friction the forces are not a
gradient (the capstan factors depend on alpha), and a fold of the friction
branch need not be a fold of Pi with the piece tensions frozen (the frozen
problem can still have a minimum where the branch folds), so the fall is
followed as the motion under the model's damping -- uniform viscous damping of
the joint angles, the damping behind the stability label
:data:`~tenstack.statics.stability.DAMPED` --

    c d alpha / dt = -r(alpha),

r the equilibrium residual of virtual work with the eyelet states of the fall:
with compliant cables a return mapping per step, an eyelet whose cable would
slide against its slip sticking and one whose tension ratio reaches its cone
slipping (:class:`_Sticking`: the stick state that ends the chatter of a slip
direction flipping every step); with inextensible cables every eyelet slipping
the way its cable has moved since the fold (towards the actuator where the
length beyond it shrank). The segments' stops are held (a joint that reaches
its stop stays there while the force presses it on). It is integrated (c = 1;
the landing does not depend on c) by linearly implicit Euler, (I / h + J) delta
= r with the full, non-symmetric Jacobian J, its time step h controlled by step
doubling to a local error of :data:`FLOW_TOL` rad (and a move of
:data:`MAX_STEP`): stiff where the stack is stiff, and Newton's step once h is
long near the landing, but on the motion's own path, so it lands in the basin
the motion does. (It replaced a modified Newton step -(S + c I)^-1 r, S the
symmetric part of J and c the least shift making it positive definite: a
descent direction, but not the motion's path, and a basin of its own.) The
motion ends where a step moves less than :data:`STEP_TOL`; the landing is then
solved with its eyelet states by :func:`tenstack.statics.return_mapping.settle`
(with compliant cables from the fall's own stick states and lengths). Where two
bodies of different segments are about to meet, the motion stops and a descent
with the piece tensions of that pose frozen (which stops at bodies,
:mod:`tenstack.statics.descent`) finishes the fall, off the fold.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, chain, material
from tenstack.statics.command import Command
from tenstack.statics.compliance import stretched
from tenstack.statics.contact_newton import feasible_here
from tenstack.statics.contacts import Stop
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, FrictionState, Setting, system
from tenstack.statics.model import FloatArray, StackModel, evaluate
from tenstack.statics.return_mapping import inconsistent

#: Largest move of one step of the fall [rad].
MAX_STEP = 0.05
#: The fall ends where a step moves less than this [rad].
STEP_TOL = 1e-11
#: Steps of the fall at most (tried steps, accepted or halved).
MAX_STEPS = 400
#: Local error of the path per step at most [rad] (step doubling).
FLOW_TOL = 1e-3
#: The first time step, and the smallest, in units of the stiffness scale's time
#: (1 / (k size^2 + |T| size) with unit damping).
FIRST_TIME = 0.1
MIN_TIME = 1e-8
#: Newton iterations for a compliant cable's tension at one pose of the fall.
WINCH_MAXIT = 50


class Fall(NamedTuple):
    """The end of a fall (:func:`fall_path`)."""

    #: the pose where the motion ended
    a: FloatArray
    #: (2, n) the slip direction of every eyelet there
    sign: np.ndarray
    #: the stops it lands on
    stops: tuple[Stop, ...]
    #: whether it settled (not: bodies about to meet, or not settled in MAX_STEPS)
    landed: bool
    #: compliant cables: the friction state there with the fall's stick states
    #: (:class:`_Sticking`); None for inextensible cables
    state: FrictionState | None = None


def fall_path(m: StackModel, ey: Eyelets, fs: FrictionState, a0: FloatArray,
              actuator: FloatArray, load: FloatArray, winch: FloatArray | None = None
              ) -> Fall:
    """The fall from a0 (module docstring); not landed: the motion stopped where two
    bodies of different segments are about to meet, or had not settled after
    :data:`MAX_STEPS` (it used to be called landed there, mid-motion).

    Tension control: ``actuator`` the actuators' tensions; ``fs`` the equilibrium
    the fall leaves (its lengths beyond the eyelets give the slip directions).
    Length control with a compliant cable: ``winch`` the commanded (unstretched)
    lengths, the tensions those the cables' stretch gives at every pose of the
    fall (``actuator`` unused). Compliant cables have a stick state in the fall
    (:class:`_Sticking`); an inextensible cable's eyelets slip all the way, each
    the way its cable has moved since the fold.
    """
    n = m.n
    a = np.asarray(a0, float).copy()
    start = beyond(fs.ev.rho)
    sign = np.asarray(fs.sign, np.int64).copy()
    slack = actuator <= 0
    stops = m.stops
    scale = m.stiffness * m.size**2 + float(np.abs(actuator).sum()) * m.size
    sticky = _Sticking(m, ey, fs, actuator, load, winch) if ey.compliance else None

    def forces(at: FloatArray) -> tuple[FloatArray, FloatArray]:
        if sticky is not None:
            return sticky.forces(at)
        ch = chain(ey, at, np.zeros((2, n), bool), sign, actuator, np.zeros((2, n)), slack)
        ev = evaluate(m, at, ch.tensions, load)
        return ev.grad, ev.hess + np.einsum("ji,jim->im", ev.drho, ch.dtension)

    def end(at: FloatArray, landed: bool) -> Fall:
        if sticky is None:
            return Fall(at, sign, _on_stops(m, at), landed)
        return Fall(at, sticky.sign.copy(), _on_stops(m, at), landed, sticky.state(at))

    h = FIRST_TIME / scale  # the motion's time step (damping c = 1: time per unit c)
    for _ in range(MAX_STEPS):
        r, J = forces(a)
        at_stop = np.abs(a) >= stops - 1e-15
        # a joint on its stop stays there while the force presses it on
        free = ~(at_stop & (np.sign(a) * -r > 0))
        # one step h and two of h/2 of linearly implicit Euler: their difference is the
        # local error of the path (step doubling); the two halves are taken
        d1 = _implicit(J, r, free, h)
        mid = np.clip(a - _implicit(J, r, free, 0.5 * h), -stops, stops)
        r2, J2 = forces(mid)
        d = (a - mid) + _implicit(J2, r2, free, 0.5 * h)
        big = float(np.abs(d).max())
        if (float(np.abs(d - d1).max()) > FLOW_TOL or big > MAX_STEP) and h > MIN_TIME / scale:
            h *= 0.5
            continue
        nxt = np.clip(a - d, -stops, stops)
        on = tuple(Stop(int(i), 1 if nxt[i] > 0 else -1)
                   for i in np.flatnonzero(np.abs(nxt) >= stops - 1e-15))
        if len(m.checks.pairs) and not feasible_here(m, nxt, on):
            return end(a, False)  # bodies meet: a descent takes over
        a = nxt
        if sticky is not None:
            sticky.map_states(a)
        else:
            moved = beyond(evaluate(m, a, np.zeros(2), load).rho) - start
            sign = np.where(moved <= 0, SLIP_IN, SLIP_OUT)
        if big <= STEP_TOL:
            return end(a, True)
        if float(np.abs(d - d1).max()) <= 0.25 * FLOW_TOL:
            h *= 2.0
    # the motion has not settled (an inextensible cable's eyelet chattering: its
    # length beyond it barely moving, where it would stick): a descent finishes it
    return end(a, False)


class _Sticking:
    """The eyelet states of a fall with compliant cables: a return mapping per step.

    An eyelet that sticks holds the unstretched length of cable beyond it, like
    the statics' stick state (:mod:`tenstack.statics.eyelets`); with a
    compliant cable that is a spring, not a constraint on alpha, so the motion
    c alpha' = -r(alpha) keeps its form, the held pieces' tensions following
    alpha (:func:`tenstack.statics.compliance.stretched`). The fall starts with
    the fold's states; after every step the states are made consistent at the
    new pose by the statics' own test
    (:func:`tenstack.statics.return_mapping.inconsistent`, one change at a
    time, base first): a slipping eyelet whose cable slid against its slip over
    the step sticks (holding the length beyond it it has there: its tensions
    do not jump), a sticking one whose tension ratio left the cone slips
    towards the higher tension. This is the Filippov sliding motion on the
    switching surface "no sliding at the eyelet": without it the slip
    direction flipped every step there and the fall did not settle
    (docs/assumptions.md). A cable slack at the fold has no tension to stick
    with: it slips the way it has moved since the fold, and where one may go
    taut in the fall (length control) the fall has no stick state at all
    (``sticks``: the landing settles such a cable's going taut from the fold).
    """

    def __init__(self, m: StackModel, ey: Eyelets, fs: FrictionState, actuator: FloatArray,
                 load: FloatArray, winch: FloatArray | None) -> None:
        self.m, self.ey, self.fs, self.load, self.winch = m, ey, fs, load, winch
        self.actuator = np.zeros(2) if winch is not None else np.asarray(actuator, float)
        self.sign = np.asarray(fs.sign, np.int64).copy()
        # a cable slack at the fold has no tension to stick with, and one that goes
        # taut in a fall (length control) is settled at the landing from its slack
        # (return_mapping._taut_from_slack, which needs the fold's state): such a
        # fall has no stick state, every eyelet slips the way its cable has moved
        # since the fold, the landing is settled from the fold
        self.sticks = winch is None or not bool(fs.slack.any())
        held = fs.held & ~fs.slack[:, None] & (ey.mu > 0) & self.sticks
        if winch is not None:
            held[:, 0] = False  # the winch holds the base: added where the cable is taut
        self.held = np.asarray(held, bool)
        self.refs = beyond(material(ey, fs.ev.rho, fs.pieces))
        self.lam = np.asarray(fs.pieces, float).copy()
        self.start = self.refs.copy()  # the lengths beyond at the last accepted pose
        # the cables that slip the way they have moved since the fold (not asked)
        self.fresh = np.asarray(fs.slack | (not self.sticks), bool)
        self.fold = beyond(fs.ev.rho)

    def _setting(self, a: FloatArray) -> Setting:
        held, refs = self.held.copy(), self.refs.copy()
        if self.winch is not None:
            slack = ~(evaluate(self.m, a, np.zeros(2), self.load).lengths > self.winch)
            held[~slack, 0] = True
            refs[:, 0] = self.winch
        else:
            slack = self.actuator <= 0
        held &= ~slack[:, None]
        return Setting(self.ey, held, self.sign, slack, refs, self.actuator, self.load)

    def _solve(self, a: FloatArray) -> tuple[Setting, FrictionState]:
        """The held pieces' tensions at ``a`` (the holding conditions solved by Newton
        for the multipliers, alpha fixed: M_e falls with its tension), and the friction
        state there (J the Schur complement with the tensions following alpha)."""
        m, n = self.m, self.m.n
        s = self._setting(a)
        hj, he = np.nonzero(s.held)
        self.lam[s.slack] = 0.0
        for _ in range(WINCH_MAXIT):
            ch, ev, _r, h, jac, G, (K, _ce) = system(m, s, a, self.lam, [], np.zeros(0))
            if not len(hj) or float(np.abs(h).max()) <= 1e-13 * m.size:
                break
            try:
                step = np.linalg.solve(K[n:, n:], h)
            except np.linalg.LinAlgError:
                break  # a held piece without stiffness left: keep the last tensions
            self.lam[hj, he] = np.maximum(self.lam[hj, he] - step, 0.0)
        jac, G = stretched(self.ey, K, jac, G)
        active = tuple(j for j in (0, 1) if self.winch is not None and not s.slack[j])
        st = FrictionState(a, self.actuator.copy(), active, ev, (), np.zeros(0), None,
                           held=s.held, sign=self.sign.copy(), slack=s.slack,
                           free=self.ey.mu == 0, chain=ch, jac=jac, grows=G, kkt=K)
        return s, st

    def forces(self, a: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(r, J) at ``a`` with the current eyelet states."""
        st = self._solve(a)[1]
        return st.ev.grad, st.jac

    def state(self, a: FloatArray) -> FrictionState | None:
        """The friction state at ``a`` with the fall's eyelet states (None: the fall
        had no stick state, ``sticks``)."""
        if not self.sticks:
            return None
        st = self._solve(a)[1]
        return replace(st, command=self.fs.command.copy(), load=self.fs.load.copy(),
                       winch=self.fs.winch.copy(), history=self.fs.history)

    def map_states(self, a: FloatArray) -> None:
        """Make the eyelet states consistent at ``a``, the pose a step reached
        (class docstring); the lengths beyond there start the next step."""
        length = self.winch is not None
        still = Command(np.zeros(2), np.zeros(2), 0.0)  # no command moves in the fall
        seen: set[tuple[bytes, bytes]] = set()
        if self.fresh.any():
            moved = beyond(evaluate(self.m, a, np.zeros(2), self.load).rho) - self.fold
            self.sign[self.fresh] = np.where(moved[self.fresh] <= 0, SLIP_IN, SLIP_OUT)
        while True:
            s, st = self._solve(a)
            ell = beyond(material(self.ey, st.ev.rho, st.pieces))
            key = (self.held.tobytes(), self.sign.tobytes())
            asked = replace(s, slack=s.slack | self.fresh)  # the fresh cables: not asked
            change = None if key in seen else inconsistent(st, asked, self.start, length,
                                                           still)
            seen.add(key)
            if change is None:
                self.start = ell
                return
            j, e, new, _late = change
            self.held[j, e] = new == 0
            if new == 0:
                # it holds what it has there, with the tension it has: no jump
                self.refs[j, e] = ell[j, e]
                self.lam[j, e] = st.pieces[j, e]
            else:
                self.sign[j, e] = new


def _implicit(J: FloatArray, r: FloatArray, free: np.ndarray, h: float) -> FloatArray:
    """The move of one linearly implicit Euler step of alpha' = -r over time h, the
    joints not ``free`` held: (I / h + J) d = r on the free ones (the whole J, not
    its symmetric part: the motion's own linearisation)."""
    d = np.zeros(r.shape[0])
    if free.any():
        Jf = J[np.ix_(free, free)]
        try:
            d[free] = np.linalg.solve(Jf + np.eye(int(free.sum())) / h, r[free])
        except np.linalg.LinAlgError:
            d[free] = h * r[free]  # I/h + J singular at this h: the explicit step
    return d


def _on_stops(m: StackModel, a: FloatArray) -> tuple[Stop, ...]:
    return tuple(Stop(int(i), 1 if a[i] > 0 else -1)
                 for i in np.flatnonzero(np.abs(a) >= m.stops - 1e-15))
