"""Control modes: what the cable values of a command mean and how equilibria are solved.

A :class:`ControlMode` answers every question the continuation asks (solve,
tangent, descent, where a path starts, what a result reports), with one
interface for all modes -- the model is robotics-toolbox-python's IK solvers:
one base class, one subclass per method, no dispatch on names.
:class:`TensionControl` and :class:`LengthControl` are the paper's two
(package docstring). Another law is another subclass: one cable by tension
and one by length; eyelet friction (per-piece tensions and stick/slip states,
:mod:`tenstack.statics.friction`) wraps these two. The public
functions take ``mode="tension" | "length"`` and convert once, with
:func:`control_mode`; results carry the mode's :attr:`~ControlMode.name`.
"""

from __future__ import annotations

import abc
from typing import ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike

from tenstack.statics.command import Command, cable_pair, load_rate
from tenstack.statics.contact_newton import feasible_here, solve_contact
from tenstack.statics.contacts import Constraint
from tenstack.statics.descent import descend
from tenstack.statics.eyelets import EyeletReport
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import Eval, FloatArray, StackModel, load_vector
from tenstack.statics.solvers import (
    NEWTON_MAXIT,
    Solved,
    State,
    kkt_matrix,
    length_starts,
    minimise_length,
    newton_kkt,
    newton_tension,
    solve_active_set,
)
from tenstack.statics.stability import is_stable, softest_mode

#: A control mode as the JSON contract and the public functions name it.
Mode = Literal["tension", "length"]

#: Escapes from a saddle point a relaxation tries before it gives up.
SADDLE_ESCAPES = 3
#: How far [rad] a relaxation steps off a saddle along its softest mode.
SADDLE_KICK = 1e-3


class ControlMode(abc.ABC):
    """How the cables are driven. Stateless: one instance per mode serves every stack.

    The methods take the model ``m``, a :class:`State` and a :class:`Command`
    (whose ``cables`` this mode interprets) and return states, failures or
    plain arrays; none writes to its arguments.
    """

    #: the mode's name in results and JSON
    name: ClassVar[Mode]

    @property
    def can_stall(self) -> bool:
        """Whether reeling in taut cables can stall (inextensible cables: the
        continuation looks for a certified stall ahead)."""
        return True

    @abc.abstractmethod
    def validate(self, values: ArrayLike) -> FloatArray:
        """The two cable values of a command, checked (``ValueError`` if invalid)."""

    @abc.abstractmethod
    def solve(self, m: StackModel, st: State, a: FloatArray, u: Command,
              maxit: int = NEWTON_MAXIT) -> Solved:
        """The equilibrium for ``u`` near pose ``a`` (Newton warm-started from ``st``)."""

    @abc.abstractmethod
    def tangent(self, m: StackModel, st: State, du: Command,
                u: Command | None = None) -> FloatArray:
        """d alpha / d s along u(s) = u0 + s du at ``st`` = u(s) (implicit function theorem)."""

    @abc.abstractmethod
    def descend(self, m: StackModel, a0: FloatArray, u: Command, lam0: FloatArray | None,
                far: bool, cons: tuple[Constraint, ...] = ()) -> Solved:
        """A local minimum near a0 (a stationary point if no start gives a minimum),
        never passing through a body (:mod:`tenstack.statics.descent`); ``cons``: the
        contacts active at a0."""

    @abc.abstractmethod
    def stationary_points(self, m: StackModel, a0: FloatArray, u: Command) -> list[State]:
        """The equilibria (stable or not) pure Newton reaches from a0."""

    @abc.abstractmethod
    def pull(self, ev: Eval, cables: FloatArray) -> FloatArray:
        """The cable tensions the command values ``cables`` ask for at ``ev``, to first order."""

    def relax(self, m: StackModel, a0: FloatArray, u: Command, hint: FloatArray | None = None,
              lam0: FloatArray | None = None, far: bool = False,
              cons: tuple[Constraint, ...] = ()) -> Solved:
        """The local minimum the mechanism falls into from a0 (descent, then Newton).

        Where a0 is a stationary point that is not a minimum (a symmetric
        saddle), it leaves along the most negative curvature direction, on the
        side ``hint`` (a direction in alpha) points to, else the lower one.
        """
        st = self.descend(m, a0, u, lam0, far, cons)
        for _ in range(SADDLE_ESCAPES):
            if isinstance(st, Failure) or is_stable(m, st):
                return st
            vec = softest_mode(st)
            side = 0.0 if hint is None else float(hint @ vec)
            cands = []
            for sgn in (1.0,) if side > 0 else (-1.0,) if side < 0 else (1.0, -1.0):
                trial = self.descend(m, st.a + sgn * SADDLE_KICK * vec, u, st.lam, False,
                                     st.contacts)
                if isinstance(trial, State):
                    cands.append(trial)
            if not cands:
                return st
            st = min(cands, key=lambda s: (s.ev.pi, tuple(s.a)))
        return st

    def fall(self, m: StackModel, st: State, a0: FloatArray, u: Command,
             hint: FloatArray | None) -> Solved:
        """Where the mechanism falls to from a0, having left the equilibrium ``st``
        (a snap-through): :meth:`relax` from there. A mode whose state carries more
        than its multipliers (eyelet friction) falls its own way."""
        return self.relax(m, a0, u, hint=hint, lam0=st.lam, cons=st.contacts)

    def report(self, m: StackModel, st: State) -> EyeletReport | None:
        """What a result reports of the mode's own state (eyelet friction), else None."""
        return None

    def resume(self, m: StackModel, st: State, report: EyeletReport | None,
               u: Command) -> State:
        """The state to continue from a reported equilibrium (``st``, rebuilt from its
        pose and multipliers, and the mode's ``report`` of it) under command ``u``."""
        return st

    def start_command(self, rest: State) -> Command:
        """The command that holds the rest pose, without load."""
        return Command.zero()

    def initial_state(self, rest: State) -> State:
        """The rest pose (found under tension control) as a state of this mode."""
        return rest

    def waypoints(self, u0: Command, u: Command) -> list[Command]:
        """Waypoints of the default path from u0 (at rest, unloaded) to u, u0 excluded.

        The cables are driven first, the tip load is applied last (the tool is
        placed, then it meets the tissue).
        """
        legs = [*self.pay_out(u0, u), u0.with_cables(u.cables)]
        if u.loaded:
            legs.append(u)
        return legs

    def pay_out(self, u0: Command, u: Command) -> list[Command]:
        """Waypoints that move the cables before they reach ``u.cables`` (none)."""
        return []

    def residual(self, st: State, u: Command) -> float:
        """max |grad Pi - sum mu_k grad g_k| (KKT stationarity with the contact forces)
        and, where the mode holds constraints, their residual."""
        grad = st.ev.grad
        if st.contacts and st.cev is not None:
            grad = grad - st.cev.grad.T @ st.mu
            return max(float(np.abs(grad).max()), float(np.abs(st.cev.g).max()))
        return float(np.abs(grad).max())

    def commanded(self, cables: FloatArray) -> FloatArray | None:
        """The commanded lengths a result reports for these cable values (None: no lengths)."""
        return None

    def known_tensions(self, u: Command) -> FloatArray:
        """The cable tensions known without a solve (the commanded ones), else NaN."""
        return np.full(2, np.nan)

    def taut(self, tensions: FloatArray) -> tuple[int, ...]:
        """The active constraints of a state with these tensions."""
        return ()

    def stall(self, st: State, failure: Failure) -> Failure:
        """Why no equilibrium follows ``st`` on the path, given the descent's ``failure``."""
        return failure

    def constraint_residual(self, lengths: FloatArray, tensions: FloatArray,
                            commanded: FloatArray) -> float:
        """Feasibility and complementarity of the mode's constraints (0: it has none)."""
        return 0.0


class TensionControl(ControlMode):
    """Cable tensions tau >= 0 given: equilibria are the stationary points of Pi."""

    name = "tension"

    def validate(self, values: ArrayLike) -> FloatArray:
        return cable_pair(values, "tensions", positive=False)

    def solve(self, m: StackModel, st: State, a: FloatArray, u: Command,
              maxit: int = NEWTON_MAXIT) -> Solved:
        if not st.contacts:
            res = newton_tension(m, a, u.cables, u.load, maxit=maxit)
            if isinstance(res, State) and feasible_here(m, res.a):
                return res
        return solve_contact(m, a, st.a, u.cables, (), u.cables, u.load, st.contacts, st.mu,
                             False, maxit=maxit)

    def tangent(self, m: StackModel, st: State, du: Command,
                u: Command | None = None) -> FloatArray:
        ev = st.ev
        try:
            if not st.contacts:
                return np.asarray(-np.linalg.solve(ev.hess, self.grad_rate(ev, du)))
            rows = st.rows()
            rhs = np.concatenate([-self.grad_rate(ev, du), np.zeros(len(rows))])
            return np.asarray(np.linalg.solve(kkt_matrix(st.hessian(), rows), rhs)[:m.n])
        except np.linalg.LinAlgError:
            return np.zeros(m.n)

    def descend(self, m: StackModel, a0: FloatArray, u: Command, lam0: FloatArray | None,
                far: bool, cons: tuple[Constraint, ...] = ()) -> Solved:
        return descend(m, a0, u.cables, u.load, False, cons)

    def stationary_points(self, m: StackModel, a0: FloatArray, u: Command) -> list[State]:
        st = newton_tension(m, a0, u.cables, u.load, maxit=40)
        return [st] if isinstance(st, State) else []

    def pull(self, ev: Eval, cables: FloatArray) -> FloatArray:
        return cables

    @staticmethod
    def grad_rate(ev: Eval, du: Command) -> FloatArray:
        """d grad Pi / ds for tensions and load moving at ``du``."""
        return np.asarray(load_rate(ev, du) + du.cables[0] * ev.drho[0] + du.cables[1] * ev.drho[1])

    def known_tensions(self, u: Command) -> FloatArray:
        return u.cables.copy()


class LengthControl(ControlMode):
    """Commanded cable lengths c > 0: a local minimum of E - F.p - M theta with L_j <= c_j.

    Cables are inextensible but may go slack: the KKT multipliers of the taut
    cables (the active set) are their tensions, zero for a slack cable.
    """

    name = "length"

    def validate(self, values: ArrayLike) -> FloatArray:
        return cable_pair(values, "lengths", positive=True)

    def solve(self, m: StackModel, st: State, a: FloatArray, u: Command,
              maxit: int = NEWTON_MAXIT) -> Solved:
        if not st.contacts:
            res = solve_active_set(m, a, st.lam, st.active, u.cables, u.load, maxit=maxit)
            if isinstance(res, State) and feasible_here(m, res.a):
                return res
        return solve_contact(m, a, st.a, st.lam, st.active, u.cables, u.load, st.contacts,
                             st.mu, True, maxit=maxit)

    def tangent(self, m: StackModel, st: State, du: Command,
                u: Command | None = None) -> FloatArray:
        ev = st.ev
        # a slack cable that is just taut and being shortened becomes taut
        tight = [j for j in (0, 1) if j not in st.active and du.cables[j] < 0
                 and ev.lengths[j] >= u.cables[j] - 1e-9 * m.size] if u is not None else []
        act = sorted([*st.active, *tight[:1]])
        rows = ev.drho[act]
        if st.contacts:
            assert st.cev is not None
            rows = np.vstack([rows, st.cev.grad])
        kkt = kkt_matrix(st.hessian(), rows)
        rhs = np.concatenate([-load_rate(ev, du), du.cables[act], np.zeros(len(st.contacts))])
        try:
            return np.asarray(np.linalg.solve(kkt, rhs)[:m.n])
        except np.linalg.LinAlgError:
            return np.zeros(m.n)

    def descend(self, m: StackModel, a0: FloatArray, u: Command, lam0: FloatArray | None,
                far: bool, cons: tuple[Constraint, ...] = ()) -> Solved:
        best: Solved | None = None
        for x0 in length_starts(m, a0, u.load, far):
            res = descend(m, x0, u.cables, u.load, True, cons if x0 is a0 else ())
            if isinstance(res, Failure) and not cons:
                # the descent could not bring the cables to their lengths: SLSQP
                # (within the stops), kept only if no body passes through another
                res = minimise_length(m, x0, u.cables, u.load, bound=m.stops)
                if isinstance(res, State) and not feasible_here(m, res.a):
                    res = Failure(Reason.UNREACHABLE, "the commanded lengths cannot be "
                                  "reached without bodies passing through each other")
            if isinstance(res, State) and is_stable(m, res):
                return res
            best = best if isinstance(best, State) else res
        assert best is not None  # length_starts gives a0 at least
        return best

    def stationary_points(self, m: StackModel, a0: FloatArray, u: Command) -> list[State]:
        out = []
        ltol = 1e-10 * m.size
        for act in ((), (0,), (1,), (0, 1)):
            st = newton_kkt(m, a0, np.zeros(2), act, u.cables, u.load, maxit=40)
            if isinstance(st, Failure):
                continue
            if all(st.lam[j] >= -1e-12 for j in act) and all(
                    st.ev.lengths[j] <= u.cables[j] + ltol for j in range(2) if j not in act):
                out.append(State(st.a, np.where(st.lam < 0, 0.0, st.lam), act, st.ev))
        return out

    def pull(self, ev: Eval, cables: FloatArray) -> FloatArray:
        return np.asarray(-(cables - ev.lengths))  # a cable reeled in pulls

    def start_command(self, rest: State) -> Command:
        return Command(rest.ev.lengths.copy(), np.zeros(2), 0.0)

    def initial_state(self, rest: State) -> State:
        return State(rest.a, np.zeros(2), (), rest.ev)

    def pay_out(self, u0: Command, u: Command) -> list[Command]:
        """First pay out the cables that get longer (they go slack: nothing moves).

        Then the ones that get shorter are reeled in, as an operator would:
        the straight line in length space can leave the set of reachable
        lengths, i.e. ask the cables to stretch.
        """
        pay = u0.with_cables(np.maximum(u0.cables, u.cables))
        return [pay] if np.any(pay.cables != u0.cables) else []

    def residual(self, st: State, u: Command) -> float:
        resid = super().residual(st, u)
        if st.active:
            act = list(st.active)
            resid = max(resid, float(np.abs(st.ev.lengths[act] - u.cables[act]).max()))
        return resid

    def commanded(self, cables: FloatArray) -> FloatArray | None:
        return cables.copy()

    def taut(self, tensions: FloatArray) -> tuple[int, ...]:
        return tuple(j for j in (0, 1) if tensions[j] > 0)

    def stall(self, st: State, failure: Failure) -> Failure:
        if len(st.active) < 2:
            return failure
        L = st.ev.lengths
        return failure.caused(
            Reason.UNREACHABLE,
            f"the commanded lengths cannot be reached: with both cables taut "
            f"(L = {L[0]:.9g}, {L[1]:.9g}) no nearby pose shortens them further "
            "(they would have to stretch)")

    def constraint_residual(self, lengths: FloatArray, tensions: FloatArray,
                            commanded: FloatArray) -> float:
        r = max(0.0, float((lengths - commanded).max()))  # feasibility
        for j in range(2):
            if tensions[j] > 0:
                r = max(r, abs(float(lengths[j] - commanded[j])))  # complementarity
        return r


TENSION = TensionControl()
_MODES: dict[str, ControlMode] = {"tension": TENSION, "length": LengthControl()}


def control_mode(mode: str | ControlMode) -> ControlMode:
    """The control mode named ``mode`` ("tension" or "length"): the boundary's one
    conversion; a :class:`ControlMode` (e.g. one with eyelet friction) is itself."""
    if isinstance(mode, ControlMode):
        return mode
    if mode not in _MODES:
        raise ValueError(f"mode must be 'tension' or 'length', got {mode!r}")
    return _MODES[mode]


def command_from(tensions: ArrayLike | None, lengths: ArrayLike | None, tip_force: ArrayLike,
                 tip_moment: float) -> tuple[ControlMode, Command]:
    """The mode and command of exactly one of ``tensions`` or ``lengths``, validated."""
    if (tensions is None) == (lengths is None):
        raise ValueError("give cable tensions or cable lengths (exactly one)")
    load = load_vector(tip_force, tip_moment)
    if tensions is not None:
        mode = control_mode("tension")
        return mode, Command.of(mode.validate(tensions), load)
    assert lengths is not None
    mode = control_mode("length")
    return mode, Command.of(mode.validate(lengths), load)
