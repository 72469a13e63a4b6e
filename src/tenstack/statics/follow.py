"""Follow a tip path: the command trajectory that keeps the tip on it (inverse of sec. 6).

A tip path is a polyline of (x, y) points. Its first point is reached from
rest (:func:`~tenstack.statics.reach.reach`, the command of smallest largest
tension); every next point by continuation from the equilibrium before it:
Newton on the map "command -> the equilibrium reached from the last one when
the command moves straight to it" (:class:`~tenstack.statics.inverse.FromState`,
which refuses a snap-through), warm-started at the last command. Where a step
does not converge the target is moved along the path in halves (continuation
in the target), at most :data:`MAX_HALVINGS` times, so the commands never jump.

Where the tip cannot stay on the path the result says where and why
(:class:`PathEvent`): the path leaves the reachable set (the nearest point is
followed and its distance given, until the path comes back), a snap-through
or the loss of the equilibrium cannot be avoided, or a contact begins or ends
on the way (the located :class:`~tenstack.statics.results.ContactEvent`).

With eyelet friction (``cables``) the path is one drive through the eyelets:
the first point is reached by loading from rest
(:func:`~tenstack.statics.reach_friction.reach_with_friction`), and every step's
fit continues the full friction state of the row before (its eyelets' stick and
slip, the lengths the sticking ones hold, the history:
:class:`~tenstack.statics.inverse.FromState`), with the Jacobian of that state
(:func:`~tenstack.statics.inverse.friction_jacobian`; the lengths the eyelets
that stick on the step's way hold moving with the command,
:func:`~tenstack.statics.friction_jacobian.held_rates`). Each row reports its
eyelet states and the eyelet events (stick and slip changes) on the way to it; a
path followed back shows the friction's hysteresis in the commands. Where a cable's
base eyelet sticks, a range of its command (the dead band) gives the same tip: the
step keeps the band's centre (:func:`~tenstack.statics.follow_friction.centre_band`),
not the edge a fit may stop at, from which the next step could not go the other way;
the fit keeps to the order of eyelet events its predictor's drive has while it
descends there (:func:`~tenstack.statics.inverse.solve_commands`): the drive map is
only piecewise smooth (issue 12's unloading path). The fit starts from the last step's
command change extrapolated (the predictor) and, where that falls short, from the row's
own command: a path through the eyelets may turn the commands back (issue 12's way back).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.control import Mode, control_mode
from tenstack.statics.eyelets import EyeletEvent, EyeletReport
from tenstack.statics.follow_friction import centre_band, slip_fit
from tenstack.statics.inverse import Fit, FromState, Outcome, Problem, Target, solve_commands
from tenstack.statics.model import FloatArray, load_vector, model
from tenstack.statics.reach import REACH_RTOL, reach
from tenstack.statics.reach_friction import reach_with_friction
from tenstack.statics.reach_grid import ReachGrid, reach_grid
from tenstack.statics.results import ContactEvent, Equilibrium

#: Halvings of one path step at most before the point is called unreachable.
MAX_HALVINGS = 6
#: Newton iterations and forward evaluations per target (a warm start converges in a few).
STEP_ITERATIONS = 20
STEP_EVALUATIONS = 30
#: With friction, a step's fit changes the commands by at most this fraction of their
#: size (the trust region of :func:`~tenstack.statics.inverse.solve_commands`) beyond
#: twice the predicted change.
TRUST = 0.25

EventKind = Literal["unreachable", "reachable again", "snap-through", "no equilibrium",
                    "contact onset", "contact release", "eyelet"]


@dataclass(frozen=True)
class PathEvent:
    """Something on the way to path point ``row`` (0-based): ``kind`` and a ``detail``."""

    row: int
    kind: EventKind
    detail: str

    def to_dict(self) -> dict[str, object]:
        return {"row": self.row, "kind": self.kind, "detail": self.detail}


@dataclass(frozen=True)
class PathFollow:
    """The command trajectory of :func:`follow_path`, one row per path point.

    ``path`` (P, 2) the targets; ``commands`` (P, 2) tensions or commanded
    lengths; ``alphas`` (P, n); ``tips`` (P, 3); ``tensions`` (P, 2);
    ``distance`` (P,) from the tip to its path point; ``on_path`` (P,) within
    ``tolerance``; ``stable``/``feasible`` (P,). Rows after the stack lost its
    equilibrium are NaN. ``events`` in path order; ``success``: every point
    followed (to ``tolerance``). With eyelet friction ``friction`` holds every
    row's eyelet report (None where the row has no equilibrium; empty without
    friction) and ``eyelet_events`` (P,) the stick and slip changes on the way to
    each row (from rest for row 0).
    """

    mode: Mode
    path: FloatArray
    commands: FloatArray
    alphas: FloatArray
    tips: FloatArray
    tensions: FloatArray
    distance: FloatArray
    on_path: np.ndarray
    stable: np.ndarray
    feasible: np.ndarray
    events: tuple[PathEvent, ...]
    tolerance: float
    friction: tuple[EyeletReport | None, ...] = ()
    eyelet_events: tuple[tuple[EyeletEvent, ...], ...] = ()

    @property
    def success(self) -> bool:
        return bool(self.on_path.all())

    @property
    def max_distance(self) -> float:
        d = self.distance[np.isfinite(self.distance)]
        return float(d.max()) if len(d) else math.inf


def _path(points: ArrayLike) -> FloatArray:
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 1:
        raise ValueError(f"a tip path is (P, 2) points x, y, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("a tip path needs finite numbers")
    return p


def follow_path(stack: Stack, points: ArrayLike, mode: Mode = "tension",
                tip_force: ArrayLike = (0.0, 0.0), tip_moment: float = 0.0,
                grid: ReachGrid | None = None, cables: Cables | None = None) -> PathFollow:
    """Follow the tip path ``points`` (P, 2) by continuation (module doc).

    ``grid`` seeds the reach of the first point
    (:func:`~tenstack.statics.reach_grid.reach_grid`); ``cables`` with eyelet
    friction: the path through the eyelets, their history carried (module doc).
    """
    path = _path(points)
    control = control_mode(mode)
    load = load_vector(tip_force, tip_moment)
    m = model(stack)
    tol = REACH_RTOL * m.size
    P = len(path)
    cmds, tips = np.full((P, 2), np.nan), np.full((P, 3), np.nan)
    alphas, tens = np.full((P, m.n), np.nan), np.full((P, 2), np.nan)
    dist = np.full(P, np.nan)
    stable, feasible, on = (np.zeros(P, bool) for _ in range(3))
    events: list[PathEvent] = []
    if grid is None:
        grid = reach_grid(stack, control.name, tip_force, tip_moment)
    friction = cables is not None and not cables.frictionless
    problem = Problem(stack, control.name, (float(load[0]), float(load[1])), float(load[2]),
                      cables if friction else None)
    reports: list[EyeletReport | None] = [None] * P
    changes: list[tuple[EyeletEvent, ...]] = [()] * P
    if friction:
        assert cables is not None
        first = reach_with_friction(stack, path[0], cables, tip_force, tip_moment, grid=grid,
                                    mode=control.name)
    else:
        first = reach(stack, path[0], control.name, tip_force, tip_moment, grid=grid)

    def result() -> PathFollow:
        return PathFollow(control.name, path, cmds, alphas, tips, tens, dist, on, stable,
                          feasible, tuple(events), tol, tuple(reports) if friction else (),
                          tuple(changes) if friction else ())

    if first.best is None:
        events.append(PathEvent(0, "no equilibrium", first.reason))
        return result()
    eq: Equilibrium = first.best.equilibrium
    u = np.array(first.best.commands)
    lost = not first.reached
    if lost:
        events.append(PathEvent(0, "unreachable", first.reason))

    def record(k: int, e: Equilibrium, c: FloatArray, before: Equilibrium | None) -> None:
        cmds[k], tips[k], alphas[k], tens[k] = c, e.tip, e.alphas, e.tensions
        dist[k] = float(np.linalg.norm(e.tip[:2] - path[k]))
        on[k], stable[k], feasible[k] = dist[k] <= tol, e.stable, e.feasible
        if e.friction is not None:
            # the history grows along the drive: this row's events follow the last row's
            known = 0 if before is None or before.friction is None else \
                len(before.friction.events)
            reports[k], changes[k] = e.friction, e.friction.events[known:]
            events.extend(PathEvent(k, "eyelet", f"{ev.cable} {ev.where}: {ev.before} -> "
                                    f"{ev.after} (tension ratio {ev.ratio:.6g})")
                          for ev in changes[k])

    record(0, eq, u, None)
    pace = _Pace(None, 1e-3 * grid.max_tension if control.name == "tension" else
                 1e-3 * float(max(grid.hi)))
    for k in range(1, P):
        step = _step(problem, grid, eq, u, path[k - 1], path[k], tol, lost, pace)
        for ev in step.contacts:
            kind: EventKind = "contact onset" if ev.kind == "onset" else "contact release"
            events.append(PathEvent(k, kind, f"{ev.bodies[0]} / {ev.bodies[1]} ({ev.feature}) "
                                    f"at ({ev.point[0]:.6g}, {ev.point[1]:.6g})"))
        if step.equilibrium is None:
            events.append(PathEvent(k, "no equilibrium", step.why))
            break
        before, eq, u = eq, step.equilibrium, step.u
        record(k, eq, u, before)
        if not on[k] and not lost:
            if "snap" in step.why:
                events.append(PathEvent(k, "snap-through", "staying on the path needs a "
                                        f"snap-through: {step.why}; the branch is kept, "
                                        f"{dist[k]:.6g} from the path"))
            else:
                why = f" ({step.why})" if step.why else ""
                events.append(PathEvent(k, "unreachable", "the path leaves the set reachable "
                                        "without a jump: the nearest point followed is "
                                        f"{dist[k]:.6g} away{why}"))
        elif on[k] and lost:
            events.append(PathEvent(k, "reachable again", "the tip is on the path again"))
        lost = not on[k]
    return result()


@dataclass(frozen=True)
class _Step:
    u: FloatArray
    equilibrium: Equilibrium | None
    contacts: tuple[ContactEvent, ...]
    why: str


def _step(problem: Problem, grid: ReachGrid, eq: Equilibrium, u: FloatArray,
          a: FloatArray, b: FloatArray, tol: float, lost: bool, pace: _Pace) -> _Step:
    """From ``eq`` (command ``u``, tip near ``a``) to path point ``b``: the target moves
    along the segment, its move halved where Newton falls short (at most
    :data:`MAX_HALVINGS` times in a row, never below 2^-MAX_HALVINGS of the segment, so
    a fold is not approached forever); then the nearest point is kept and the rest of the
    step aimed at ``b``; off the path already (``lost``), straight at ``b``. ``why``
    says why a point was missed (a snap-through the continuation refused, or the
    edge of the reachable set)."""
    t_done, h, halvings = 0.0, 1.0, MAX_HALVINGS if lost else 0
    contacts: list[ContactEvent] = []
    why = ""
    rate = pace.rate
    while t_done < 1.0:
        h = min(h, 1.0 - t_done)
        goal = a + (t_done + h) * (b - a)
        target = Target((float(goal[0]), float(goal[1])), 1.0)
        u0, max_step = u, math.inf
        if problem.friction:
            # the fit is anchored at the row's start (the eyelets' history): it starts
            # from the commands extrapolated along the path, inside a trust region
            move = h * float(np.linalg.norm(b - a))
            u0 = u if rate is None else np.clip(u + rate * move, grid.lo, grid.hi)
            max_step = max(2.0 * float(np.abs(u0 - u).max()),
                           TRUST * max(float(np.abs(u).max()), pace.scale))
        fit = slip_fit(problem, eq, u, target, grid.lo, grid.hi, tol) \
            if problem.friction else None
        if fit is None:
            fit = solve_commands(problem, FromState(problem, eq, u), target, u0, grid.lo,
                                 grid.hi, iterations=STEP_ITERATIONS,
                                 evaluations=STEP_EVALUATIONS, max_step=max_step)
            if problem.friction and fit.error > tol and np.any(u0 != u):
                fit = _from_start(problem, eq, u, target, grid, max_step, fit)
        if problem.friction:
            fit = centre_band(problem, eq, u, fit, target, grid.lo, grid.hi, tol)
        ok = fit.error <= tol
        if fit.equilibrium is not None and (ok or halvings >= MAX_HALVINGS
                                            or h <= 2.0 ** -MAX_HALVINGS):
            move = h * float(np.linalg.norm(b - a))
            if ok and move > 0:
                rate = (fit.u - u) / move
            eq, u = fit.equilibrium, fit.u
            contacts += fit.events
            t_done += h
            if ok:
                h, halvings = 2.0 * h, 0
            else:
                why = fit.why
                h = 1.0 - t_done
            continue
        h *= 0.5
        halvings += 1
    pace.rate = rate
    return _Step(u, eq, tuple(contacts), why)


def _from_start(problem: Problem, eq: Equilibrium, u: FloatArray, target: Target,
                grid: ReachGrid, max_step: float, fit: Fit) -> Fit:
    """The fit from the step's own start ``u`` where the one from the predictor fell short
    (``fit``), the better of the two. The predictor extrapolates the last step's command
    change, which a path through the eyelets may have to reverse: on issue 12's way back
    the row before went down in both commands, the predictor left the right cable
    slack (no equilibrium), and the halvings' zigzag of short drives ended 2.1e-4 off a
    point the straight drive from the row's start reaches to 1e-15."""
    again = solve_commands(problem, FromState(problem, eq, u), target, u, grid.lo, grid.hi,
                           first=Outcome(eq), iterations=STEP_ITERATIONS,
                           evaluations=STEP_EVALUATIONS, max_step=max_step)
    return again if again.equilibrium is not None and again.error < fit.error else fit


@dataclass
class _Pace:
    """The command change per unit of path length of the last step followed (friction:
    the predictor of the next step's fit), and the command scale of the trust region."""

    rate: FloatArray | None
    scale: float
