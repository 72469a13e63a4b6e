"""Commands from tip poses: Newton on the forward map of the statics (the inverse problems).

The statics go forward: a command u (two cable tensions or two commanded
cable lengths, with a tip load) gives an equilibrium and its tip pose p(u)
(paper, sec. 6). Reach and follow (:mod:`~tenstack.statics.reach`,
:mod:`~tenstack.statics.follow`) go the other way, p(u) = target. This module
solves that on the forward map itself:

* a *forward map* is the equilibrium a command leads to: from rest, exactly as
  :func:`~tenstack.statics.equilibrium` reaches it (:class:`FromRest`), or from
  the equilibrium of the previous command by continuation, a jump refused
  (:class:`FromState`: the next row of a trajectory);
* its Jacobian dp/du is exact, from the implicit function theorem at that
  equilibrium: d alpha/du_j is the control mode's tangent for a unit change
  of cable j (taut cables and active contacts included), dp = J_tip d alpha;
* a damped Gauss-Newton (Levenberg-Marquardt) inside the commands' bounds
  (tensions >= 0, lengths > 0) drives r(u) = p(u) - target to zero: Newton's
  quadratic convergence where the target is reached, a nearest point of the
  reachable set (a local minimum of |r|) where it is not.

Every residual is measured on the forward map's own equilibrium, so a command
said to reach its target does so when given to the forward map, whatever the
statics model (contacts, slack cables, the spring law) holds. With a target
orientation theta the residual has a third row ell (theta - theta_target),
ell a length that makes an angle comparable with a distance.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import cached_property
from typing import Protocol

import numpy as np

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.command import Command
from tenstack.statics.continuation import Tracker
from tenstack.statics.control import ControlMode, Mode, control_mode
from tenstack.statics.equilibria import equilibrium, finish, state_of
from tenstack.statics.friction import friction_mode
from tenstack.statics.friction_band import across_band, event_order
from tenstack.statics.friction_jacobian import Start, friction_jacobian
from tenstack.statics.model import FloatArray, StackModel, model
from tenstack.statics.results import ContactEvent, Equilibrium

#: Iterations of one :func:`solve_commands` (a reached target takes a handful).
MAX_ITERATIONS = 40
#: The fit stops once |r| is at most this fraction of the stack's size.
GOAL_RTOL = 1e-13
#: A step below this fraction of the command scale ends the fit (converged or stalled).
STEP_RTOL = 1e-15
#: Forward evaluations of one fit at most (a command beyond reach is costly to refuse).
MAX_EVALUATIONS = 40
#: Forward evaluations of the fit in another branch of a friction drive
#: (:func:`solve_commands`) at most.
EXPLORE_EVALUATIONS = 8
#: Descending trial steps out of a friction drive's branch in one iteration (each
#: shorter) after which no step in the branch is taken to descend (:func:`solve_commands`).
BRANCH_TRIALS = 2
#: Trial steps of one iteration (each halves the trust region) before the fit stops.
MAX_TRIALS = 12


@dataclass(frozen=True)
class Outcome:
    """What a forward map gave for a command: the equilibrium (None: no equilibrium
    reached, or only by a jump the map refuses) and the contact events on the way."""

    equilibrium: Equilibrium | None
    events: tuple[ContactEvent, ...] = ()
    why: str = ""


@dataclass(frozen=True)
class Problem:
    """The stack, how its cables are driven and its tip load: what every forward map shares.

    ``cables`` with eyelet friction: :class:`FromRest` then gives the equilibrium
    of the loading path from rest (:func:`~tenstack.statics.equilibrium` with
    ``cables``), a map that kinks where an eyelet sticks or slips, and
    :class:`FromState` continues the friction state (the eyelets' stick and slip
    carried from the last equilibrium); :func:`tip_jacobian` is then the tangent
    with the final eyelet states held (:func:`friction_jacobian`).
    """

    stack: Stack
    mode: Mode
    tip_force: tuple[float, float] = (0.0, 0.0)
    tip_moment: float = 0.0
    cables: Cables | None = None

    @property
    def control(self) -> ControlMode:
        return control_mode(self.mode)

    @property
    def m(self) -> StackModel:
        return model(self.stack)

    @property
    def friction(self) -> bool:
        """Whether the eyelets have friction (``cables`` with some mu > 0)."""
        return self.cables is not None and not self.cables.frictionless

    @cached_property
    def driven(self) -> ControlMode:
        """The control mode with the eyelet friction of ``cables`` (``control`` itself
        without friction); made once per problem (it compiles the eyelets)."""
        return friction_mode(self.control, self.stack, self.cables)

    def command(self, u: FloatArray) -> Command:
        return Command(np.array(u, dtype=float), np.array(self.tip_force, dtype=float),
                       float(self.tip_moment))


class FromRest:
    """u -> the equilibrium reached from rest, as :func:`~tenstack.statics.equilibrium`."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem

    def __call__(self, u: FloatArray) -> Outcome:
        p = self.problem
        v = tuple(float(x) for x in u)
        tensions, lengths = (v, None) if p.mode == "tension" else (None, v)
        eq = equilibrium(p.stack, tensions, lengths, p.tip_force, p.tip_moment,
                         cables=p.cables)
        if not eq.success:
            return Outcome(None, (), eq.reason)
        return Outcome(eq)

    def anchored(self, eq: Equilibrium, u: FloatArray) -> FromRest:
        """The same map (every command starts from rest)."""
        return self


class FromState:
    """u -> the equilibrium the stack reaches from ``start`` (at command ``u0``) when the
    command moves straight to u; a snap-through or a failure on the way gives None
    (a path is followed without jumps); ``rounds`` bounds the continuation's steps
    (None: :data:`~tenstack.statics.continuation.MAX_ROUNDS`)."""

    def __init__(self, problem: Problem, start: Equilibrium, u0: FloatArray,
                 rounds: int | None = None) -> None:
        self.problem = problem
        self.start = start
        self.u0 = np.array(u0, dtype=float)
        self.rounds = rounds

    def __call__(self, u: FloatArray) -> Outcome:
        p, m = self.problem, self.problem.m
        control = p.driven
        tracker = Tracker(m, control, max_rounds=self.rounds)
        u0, u1 = p.command(self.u0), p.command(u)
        st = state_of(m, self.start)
        if p.friction:
            try:  # the eyelet states, references and history of the last equilibrium
                st = control.resume(m, st, self.start.friction, u0)
            except ValueError as exc:
                return Outcome(None, (), str(exc))
        res = tracker.follow(st, u0, u1, stop_at_snap=True)
        if res.failure is not None:
            return Outcome(None, (), res.failure.message)
        if res.s_stop is not None or tracker.snaps:
            return Outcome(None, (), "stability is lost on the way (a snap-through)")
        return Outcome(finish(control, m, res.state, u1), tuple(tracker.events))

    def anchored(self, eq: Equilibrium, u: FloatArray) -> FromState:
        """The map continued from an accepted equilibrium ``eq`` of command ``u``: each
        step of a fit is a short continuation from the last (warm, and no jump).

        With eyelet friction the map stays anchored at ``start``: the equilibrium a
        command leads to depends on the path (the eyelets' history), and the fit's
        answer must be the one the straight drive from ``u0`` gives, not that of
        the zigzag of its iterates."""
        if self.problem.friction:
            return self
        return FromState(self.problem, eq, u, self.rounds)


def tip_jacobian(problem: Problem, eq: Equilibrium, u: FloatArray,
                 from_rest: bool = False, start: Start | None = None) -> FloatArray:
    """d(x, y, theta)/du (3, 2) at equilibrium ``eq`` of command ``u`` (implicit function
    theorem: the control mode's tangent for a unit change of each cable).

    In length control the Jacobian is the one with both cables taut, a slack
    cable commanded at its present length: with one cable slack the tip moves
    on a curve (one taut length sets the pose), so a target off that curve is
    reached with both taut, and a slack cable's command (moving nothing) must
    first come down to its length (:func:`solve_commands` steps from there).
    """
    if problem.friction and eq.friction is not None:
        return friction_jacobian(problem, eq, u, from_rest, start)
    m, control = problem.m, problem.control
    st = state_of(m, eq)
    at = np.array(u, dtype=float)
    if problem.mode == "length":
        st = replace(st, active=(0, 1))
        at = np.minimum(at, st.ev.lengths)
    jac = np.zeros((3, 2))
    for j in (0, 1):
        du = np.zeros(2)
        du[j] = 1.0
        dalpha = control.tangent(m, st, Command(du, np.zeros(2), 0.0), problem.command(at))
        jac[:, j] = st.ev.jac @ dalpha
    return jac


@dataclass(frozen=True)
class Target:
    """A tip target (x, y) or (x, y, theta); ``ell`` weighs theta in the residual."""

    point: tuple[float, ...]
    ell: float

    @property
    def has_theta(self) -> bool:
        return len(self.point) == 3

    def residual(self, tip: FloatArray) -> FloatArray:
        r = [float(tip[0]) - self.point[0], float(tip[1]) - self.point[1]]
        if self.has_theta:
            r.append(self.ell * (float(tip[2]) - self.point[2]))
        return np.array(r)

    def rows(self, jac: FloatArray) -> FloatArray:
        """The rows of d(residual)/du from d(x, y, theta)/du."""
        if self.has_theta:
            return np.vstack([jac[:2], self.ell * jac[2:3]])
        return np.asarray(jac[:2])


@dataclass(frozen=True)
class Fit:
    """The end of :func:`solve_commands`: command ``u`` and its equilibrium (None when
    the start itself had none), the residual ``r`` and its norm ``error``, the
    forward evaluations spent, the contact events of the accepted forward run, and
    ``why``: why the start had no equilibrium, or (a fit short of its goal) the
    last reason the forward map refused a trial step."""

    u: FloatArray
    equilibrium: Equilibrium | None
    r: FloatArray
    error: float
    evaluations: int
    events: tuple[ContactEvent, ...] = ()
    why: str = ""


def to_box(u: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """``u`` moved into the box [lo, hi], coordinate by coordinate (the commands' bounds)."""
    return np.asarray(np.minimum(np.maximum(u, lo), hi))


class ForwardMap(Protocol):
    """A command -> equilibrium map a fit runs on (:class:`FromRest`, :class:`FromState`)."""

    def __call__(self, u: FloatArray) -> Outcome: ...

    def anchored(self, eq: Equilibrium, u: FloatArray) -> ForwardMap: ...


def solve_commands(problem: Problem, forward: ForwardMap, target: Target,
                   u0: FloatArray, lo: Sequence[float], hi: Sequence[float],
                   goal: float | None = None, first: Outcome | None = None,
                   iterations: int = MAX_ITERATIONS,
                   evaluations: int = MAX_EVALUATIONS,
                   max_step: float = math.inf, release: bool = True) -> Fit:
    """Levenberg-Marquardt on r(u) = p(forward(u)) - target within lo <= u <= hi.

    Starts with pure Gauss-Newton steps (Newton where the residual is square);
    a step is kept only if the forward map has an equilibrium there and |r|
    decreases, otherwise the damping grows. Ends at |r| <= ``goal`` (default
    :data:`GOAL_RTOL` x the stack's size), when steps vanish, or after
    ``iterations`` (or ``evaluations`` of the forward map). ``first`` is the
    forward outcome at u0 when known. A map that continues from its last
    equilibrium (:class:`FromState`) is re-anchored at every accepted step.
    ``max_step`` bounds every step (largest command change): the damping is raised
    until the step fits, before the forward map is asked (a trust region where the
    tip's response to the two commands is nearly one-dimensional and a pure
    Gauss-Newton step along the weak direction would be far too long).
    A friction drive (:class:`FromState` with eyelet friction) keeps to the order
    of eyelet events of its start's drive until no step there lowers |r|
    (:func:`~tenstack.statics.friction_band.event_order`; ``release`` False: the fit
    ends there); then a step that does is taken, the dead band of a sticking base
    eyelet crossed on its one-sided model
    (:func:`~tenstack.statics.friction_band.across_band`), and a step into another
    branch that does not is followed by that branch's own fit (at most
    :data:`EXPLORE_EVALUATIONS`), kept if
    it ends below |r|; the fit then keeps to the branch it went on into.
    """
    m = problem.m
    lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    goal = GOAL_RTOL * m.size if goal is None else goal
    u = to_box(np.asarray(u0, dtype=float), lo_a, hi_a)
    out = forward(u) if first is None else first
    evals = 0 if first is not None else 1
    if out.equilibrium is None:
        return Fit(u, None, np.full(len(target.point), math.nan), math.inf, evals, (), out.why)
    eq = out.equilibrium
    r = target.residual(eq.tip)
    err = float(np.linalg.norm(r))
    events = out.events
    scale = float(max(np.abs(hi_a[np.isfinite(hi_a)]).max(initial=0.0), 1.0))
    damping = 0.0
    refused = ""
    branch = _branch(forward, eq)
    released = False
    for _ in range(iterations):
        if err <= goal:
            break
        J = target.rows(tip_jacobian(problem, eq, u, isinstance(forward, FromRest),
                                     _drive_start(forward)))
        base = u.copy()
        if problem.mode == "length" and not problem.friction:
            # a slack cable is moved from just taut (its Jacobian column's point)
            slack = np.array([j not in eq.active for j in (0, 1)])
            base = np.where(slack, np.minimum(base, eq.lengths), base)
        if released and branch is None:
            # no step of the branch descended: where a base eyelet sticks, the way out
            # of its dead band (the command at the band's edge, the slipping column)
            J, base = across_band(problem, eq, u, _drive_start(forward), target, r) \
                or (J, base)
        g = J.T @ r
        JTJ = J.T @ J
        d = np.diag(JTJ).copy()
        d = np.where(d > 0, d, 1e-12 * (float(d.max(initial=0.0)) + 1e-300))
        accepted, outside = False, 0
        for _trial in range(MAX_TRIALS):
            if evals >= evaluations:
                break
            step = _damped(JTJ, d, g, damping)
            while step is not None and float(np.abs(step).max()) > max_step:
                damping = max(1e-6, 4.0 * damping)
                step = _damped(JTJ, d, g, damping)
            if step is None:
                break
            trial = to_box(base + step, lo_a, hi_a)
            if float(np.abs(trial - u).max()) <= STEP_RTOL * scale:
                break
            new = forward(trial)
            evals += 1
            refused = new.why or refused
            if new.equilibrium is not None:
                r_new = target.residual(new.equilibrium.tip)
                e_new = float(np.linalg.norm(r_new))
                there = _branch(forward, new.equilibrium)
                if e_new < err and branch is not None and there != branch:
                    outside += 1  # it descends, out of the branch: shorter ones may not
                    if outside >= BRANCH_TRIALS:
                        break  # the branch ends where the descent starts
                if e_new < err and (branch is None or there == branch):
                    u, eq, r, err, events = trial, new.equilibrium, r_new, e_new, new.events
                    if released:  # keep to the branch the descent went on into
                        branch = there
                    forward = forward.anchored(eq, u)
                    damping = 0.0 if damping <= 1e-6 else damping / 4.0
                    accepted = True
                    break
                if released and there != _branch(forward, eq) and evals < evaluations:
                    # another branch, higher at its edge: its own fit from there may
                    # still descend below |r| (its Jacobian is not this one's)
                    inner = solve_commands(problem, forward, target, trial, lo, hi, goal,
                                           new, iterations, min(EXPLORE_EVALUATIONS,
                                                                evaluations - evals),
                                           max_step, release=False)
                    evals += inner.evaluations
                    if inner.equilibrium is not None and inner.error < err:
                        u, eq, r, err, events = (inner.u, inner.equilibrium, inner.r,
                                                 inner.error, inner.events)
                        branch, damping, accepted = _branch(forward, eq), 0.0, True
                        break
            damping = 1e-6 if damping == 0.0 else damping * 4.0
        if not accepted:
            if branch is None or evals >= evaluations or not release:
                break
            # no step in the branch descends: any may
            branch, damping, released = None, 0.0, True
    return Fit(u, eq, r, err, evals, events, "" if err <= goal else refused)


def _branch(forward: ForwardMap, eq: Equilibrium) -> tuple[tuple[str, int, str, str], ...] | None:
    """The branch of a friction drive (:class:`FromState`, tension control) that ``eq``
    ends on (:func:`~tenstack.statics.friction_band.event_order`); None: any other map."""
    if not (isinstance(forward, FromState) and forward.problem.friction
            and forward.problem.mode == "tension"
            and forward.start.friction is not None and eq.friction is not None):
        return None
    return event_order(forward.start.friction, eq.friction)


def _drive_start(forward: ForwardMap) -> Start | None:
    """Where a friction continuation's straight drive starts (its command and eyelet
    report: the stick events on the way move the lengths held), else None."""
    if isinstance(forward, FromState) and forward.start.friction is not None:
        return (forward.u0, forward.start.friction)
    return None


def _damped(JTJ: FloatArray, d: FloatArray, g: FloatArray, damping: float) -> FloatArray | None:
    """The Levenberg-Marquardt step for ``damping`` (None: not finite)."""
    try:
        step = np.linalg.lstsq(JTJ + damping * np.diag(d), -g, rcond=None)[0]
    except np.linalg.LinAlgError:
        return None
    return np.asarray(step) if np.all(np.isfinite(step)) else None
