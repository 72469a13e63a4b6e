"""The stick state of a fall with compliant cables, and its switching functions.

An eyelet that sticks in a fall (:mod:`tenstack.statics.friction_fall`)
holds the unstretched length of cable beyond it, like the statics' stick
state (:mod:`tenstack.statics.eyelets`); with a compliant cable that is a
spring, not a constraint on alpha, so the motion c alpha' = -r(alpha) keeps
its form, the held pieces' tensions following alpha
(:func:`tenstack.statics.compliance.stretched`). Between switches the states
are fixed, and every eyelet has a switching function (:meth:`Sticking.switching`),
positive where its state is contradicted:

* a sticking eyelet: its tension ratio's excess over its cone, T_e / T_(e-1)
  against e^(+-mu phi) (relative, less :data:`CONE_RTOL`); it then
  slips towards the higher tension;
* a slipping eyelet: the rate at which its cable slides through it against its
  slip direction along the motion alpha' = -r, the holding eyelets' tensions
  following alpha (less :data:`~tenstack.statics.friction_rates.RATE_RTOL` of
  the pieces' rates, the statics' floor); it then sticks, holding the length
  beyond it it has there with the tension it has (nothing jumps).

The fall locates the first zero of the largest of them along each step and
switches there (:meth:`Sticking.map_states`, one change at a time, base first,
a seen-set against cycles): this is the Filippov sliding motion on the
switching surface "no sliding at the eyelet", its switches where the motion
crosses them, not at the end of the step that crossed them (where they were
taken before: the landing then moved with the step tolerance, by 2.5e-4 rad
from 1e-4 to 1e-5, docs/assumptions.md). A cable slack at the fold has no
tension to stick with: it slips the way it has moved since the fold; one that
goes taut in the fall (length control) sticks at every eyelet with friction
from zero tension, its slack spread over its pieces, as in the statics
(:func:`tenstack.statics.return_mapping._taut_from_slack`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, material
from tenstack.statics.command import Command
from tenstack.statics.compliance import stretched
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, FrictionState, Setting, system
from tenstack.statics.friction_rates import RATE_RTOL, piece_rates
from tenstack.statics.model import FloatArray, StackModel, evaluate

#: Newton iterations for a compliant cable's tension at one pose of the fall.
WINCH_MAXIT = 50
#: Solves of the fall kept for reuse (:meth:`Sticking.solve`).
_SOLVED = 4
#: A sticking eyelet slips once its tension ratio leaves the cone by this (relative).
CONE_RTOL = 1e-9


class Sticking:
    """The eyelet states of a fall with compliant cables (module docstring)."""

    def __init__(self, m: StackModel, ey: Eyelets, fs: FrictionState, actuator: FloatArray,
                 load: FloatArray, winch: FloatArray | None) -> None:
        self.m, self.ey, self.fs, self.load, self.winch = m, ey, fs, load, winch
        self.actuator = np.zeros(2) if winch is not None else np.asarray(actuator, float)
        self.sign = np.asarray(fs.sign, np.int64).copy()
        held = fs.held & ~fs.slack[:, None] & (ey.mu > 0)
        if winch is not None:
            held[:, 0] = False  # the winch holds the base: added where the cable is taut
        self.held = np.asarray(held, bool)
        self.refs = beyond(material(ey, fs.ev.rho, fs.pieces))
        self.lam = np.asarray(fs.pieces, float).copy()
        # the cables slack at the fold: they slip the way they have moved since (not
        # asked) while slack, and stick from zero tension where they go taut
        self.fresh = np.asarray(fs.slack, bool).copy()
        self.fold = beyond(fs.ev.rho)
        # the last solves (a fall asks for a pose again: a step's end is the next one's
        # start, a switch is probed where the step ends)
        self._solved: dict[tuple[bytes, ...], tuple[Setting, FrictionState]] = {}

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

    def solve(self, a: FloatArray) -> tuple[Setting, FrictionState]:
        """The held pieces' tensions at ``a`` (the holding conditions solved by Newton
        for the multipliers, alpha fixed: M_e falls with its tension), and the friction
        state there (J the Schur complement with the tensions following alpha)."""
        key = (a.tobytes(), self.held.tobytes(), self.sign.tobytes(), self.refs.tobytes())
        if key in self._solved:
            return self._solved[key]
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
        if len(self._solved) >= _SOLVED:
            del self._solved[next(iter(self._solved))]
        self._solved[key] = (s, st)
        return s, st

    def forces(self, a: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(r, J) at ``a`` with the current eyelet states."""
        st = self.solve(a)[1]
        return st.ev.grad, st.jac

    def state(self, a: FloatArray) -> FrictionState:
        """The friction state at ``a`` with the fall's eyelet states."""
        st = self.solve(a)[1]
        return replace(st, command=self.fs.command.copy(), load=self.fs.load.copy(),
                       winch=self.fs.winch.copy(), history=self.fs.history)

    def switching(self, s: Setting, st: FrictionState, velocity: FloatArray) -> FloatArray:
        """(2, n): every eyelet's switching function at ``st`` (module docstring),
        the motion alpha' = ``velocity``; -inf where it has none (no friction, a slack
        or fresh cable, a winch)."""
        assert st.chain is not None
        n = self.m.n
        T, phi, mu = st.pieces, st.chain.phi, self.ey.mu
        K = st.kkt
        k = int(s.held.sum())
        dB: FloatArray = np.zeros(k)
        if k:
            try:  # the held eyelets keep their lengths: G dalpha + D dB = 0
                dB = -np.asarray(np.linalg.solve(K[n:n + k, n:n + k], K[n:n + k, :n] @ velocity),
                                 float)
            except np.linalg.LinAlgError:
                pass
        with np.errstate(over="ignore", invalid="ignore"):
            rates = piece_rates(st, self.ey, Command.zero(), self.winch is not None,
                                np.concatenate([velocity, dB]))
        slide = beyond(rates)
        floor = RATE_RTOL * float(np.abs(rates).sum())
        g = np.full((2, n), -np.inf)
        if self.winch is not None:
            # a cable slack at the fold goes taut where its length reaches the command
            going = self.fresh & s.slack
            g[going, 0] = (st.ev.lengths[going] - self.winch[going]) / self.m.size
        for e in range(n):
            for j in (0, 1):
                if s.slack[j] or self.fresh[j] or mu[j, e] == 0 or (
                        self.winch is not None and e == 0):
                    continue
                if s.held[j, e]:
                    t_low = s.actuator[j] if e == 0 else T[j, e - 1]
                    bound = np.exp(mu[j, e] * phi[j, e])
                    excess = max(t_low / bound - T[j, e], T[j, e] - t_low * bound)
                    g[j, e] = excess / (abs(t_low) + abs(T[j, e])) - CONE_RTOL
                elif np.isfinite(slide[j, e]):
                    g[j, e] = float(slide[j, e]) * int(s.sign[j, e]) - floor
        return g

    def map_states(self, a: FloatArray, velocity: Callable[[FloatArray], FloatArray],
                   crossed: bool = False) -> None:
        """Make the eyelet states consistent at ``a`` for the motion alpha' =
        ``velocity(r)`` (r the residual with the states tried): change the first
        eyelet (base first) whose switching function is positive, until none is or
        the states repeat. ``crossed``: ``a`` is a located switch, and the eyelet whose
        function is largest there switches first even where round-off (the warm start
        of the tensions' Newton) leaves it a hair below zero."""
        if self.fresh.any():
            moved = beyond(evaluate(self.m, a, np.zeros(2), self.load).rho) - self.fold
            self.sign[self.fresh] = np.where(moved[self.fresh] <= 0, SLIP_IN, SLIP_OUT)
            if self.winch is not None and self._taut(a):
                crossed = False  # the switch located was that cable's going taut
        seen: set[tuple[bytes, bytes]] = set()
        while True:
            s, st = self.solve(a)
            key = (self.held.tobytes(), self.sign.tobytes())
            if key in seen:
                return
            g = self.switching(s, st, velocity(st.ev.grad))
            over = np.argwhere(g.T > 0)  # (e, j), base first
            if crossed and not seen and not len(over) and np.isfinite(g).any():
                over = np.argwhere(g.T == g.max())
            seen.add(key)
            if not len(over):
                return
            e, j = (int(v) for v in over[0])
            if self.held[j, e]:
                t_low = s.actuator[j] if e == 0 else st.pieces[j, e - 1]
                self.held[j, e] = False
                self.sign[j, e] = SLIP_IN if st.pieces[j, e] < t_low else SLIP_OUT
            else:
                # it holds what it has there, with the tension it has: no jump
                ell = beyond(material(self.ey, st.ev.rho, st.pieces))
                self.held[j, e] = True
                self.refs[j, e] = ell[j, e]
                self.lam[j, e] = st.pieces[j, e]

    def _taut(self, a: FloatArray) -> bool:
        """A cable slack at the fold that is taut at ``a`` (length control) sticks at
        every eyelet with friction from zero tension, its slack spread over the pieces
        in proportion to their lengths (module docstring); whether one did."""
        assert self.winch is not None
        ev = evaluate(self.m, a, np.zeros(2), self.load)
        taut = np.flatnonzero(self.fresh & (ev.lengths > self.winch))
        for j in taut:
            ell = beyond(ev.rho)[j]
            self.refs[j] = ell * (self.winch[j] / ell[0])
            self.held[j, 1:] = self.ey.mu[j, 1:] > 0
            self.lam[j] = 0.0
            self.fresh[j] = False
        return len(taut) > 0
