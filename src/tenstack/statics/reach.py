"""Reach: the cable commands that put the tip at a target (the inverse of sec. 6).

Two cables give the stack two inputs, so a tip position (x, y) asks for two
command values; several commands may lead to it (a cable slack or both
pulling, and the forward map folds where the stack snaps through), and a
target orientation theta is a third condition the stack meets only on a
surface of its (x, y, theta) space. :func:`reach` finds every command whose
equilibrium, reached from rest exactly as :func:`~tenstack.statics.equilibrium`
reaches it, puts the tip at the target:

1. the forward map from rest is sampled on a command grid (:func:`reach_grid`,
   reusable for many targets): tensions 0 .. ``max_tension`` (denser near 0,
   where the tip moves fastest), or commanded lengths between the shortest and
   the longest each cable can have inside the stops;
2. seeds: every grid triangle whose tip image contains the target (its three
   equilibria stable, feasible and without a jump between them), the command
   interpolated barycentrically; then the grid points nearest the target;
3. from each seed, Newton on the forward map (:func:`~tenstack.statics.inverse.
   solve_commands`: exact Jacobian, bounds on the commands) to |p - target| <=
   ``GOAL_RTOL`` x size.

A command *reaches* the target when its from-rest equilibrium is stable,
feasible and within :data:`REACH_RTOL` x size of it. The default choice among
several is the one with the smallest largest tension (the actuators' effort);
when none reaches, the nearest reachable point found is returned with its
distance (``reached`` False). The distance with a target theta is
sqrt(dx^2 + dy^2 + (ell dtheta)^2), ell the stack's home height.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.io.jsonio import json_ready
from tenstack.model.segment import rho
from tenstack.model.stack import Stack
from tenstack.statics.control import Mode, control_mode
from tenstack.statics.equilibria import SAME_POSE
from tenstack.statics.inverse import (
    Fit,
    FromRest,
    FromState,
    Outcome,
    Problem,
    Target,
    solve_commands,
)
from tenstack.statics.model import FloatArray, load_vector, model
from tenstack.statics.results import Equilibrium
from tenstack.statics.workspace import workspace

#: A target is reached when the from-rest tip lies within this fraction of the stack's size.
REACH_RTOL = 1e-10
#: Default largest tension of the grid and of the search, in units of k_max x the stack's
#: home cable length (the search goes to 4 x this: beyond, a target is called unreachable).
TENSION_SPAN = 3.0
#: Grid points per command axis by default.
GRID_POINTS = 16
#: Neighbouring grid equilibria further apart than this [rad] straddle a jump.
GRID_JUMP = 0.25
#: Two commands closer than this fraction of the command scale are the same seed.
SAME_COMMAND = 1e-9
#: The shortest commanded length searched, as a fraction of the longest.
MIN_LENGTH = 1e-3
#: Seeds fitted at most per target (the triangles holding it first, then the nearest
#: grid points) ...
MAX_SEEDS = 4
#: ... of at most this many tried (a seed that cannot be reached from rest is skipped).
MAX_ATTEMPTS = 10
#: Newton steps (and forward evaluations) on the from-rest map after the continued fit.
POLISH_ITERATIONS = 8
#: The polish stops within this fraction of the reach tolerance.
POLISH_GOAL = 1e-2


@dataclass(frozen=True)
class ReachGrid:
    """The forward map sampled on a command grid (:func:`reach_grid`): seeds for Newton.

    ``commands`` (N1, N2, 2); ``tips`` (N1, N2, 3) and ``alphas`` (N1, N2, n),
    NaN where no equilibrium was reached; ``usable`` marks the stable, feasible
    ones. ``lo``/``hi`` bound the commands of every search (the grid's box,
    except that tensions are searched up to 4 x the grid's largest).
    """

    problem: Problem
    commands: FloatArray
    tips: FloatArray
    alphas: FloatArray
    usable: NDArray[np.bool_]
    lo: tuple[float, float]
    hi: tuple[float, float]
    tensions: FloatArray
    max_tension: float

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.commands.shape[0]), int(self.commands.shape[1]))


def length_range(stack: Stack) -> tuple[FloatArray, FloatArray]:
    """The shortest and longest length (2,) each cable takes with every |alpha_i| <= its
    stop alpha_contact_i (exact: the length is a sum over segments, each rho monotone
    between its singular angles, eq. (9), so the extremes are at stops or at +-alpha_sing)."""
    m = model(stack)
    lo, hi = np.zeros(2), np.zeros(2)
    for i, seg in enumerate(stack.segments):
        s, a_s = float(m.stops[i]), float(m.alpha_sing[i])
        cand = np.array([-s, s] + [v for v in (-a_s, a_s) if abs(v) < s])
        for j in (0, 1):
            r = np.asarray(rho(*seg.params, cand, j + 1), dtype=float)
            lo[j] += float(r.min())
            hi[j] += float(r.max())
    return lo, hi


def default_max_tension(stack: Stack) -> float:
    """:data:`TENSION_SPAN` x k_max x the stack's home cable length."""
    m = model(stack)
    return float(TENSION_SPAN * m.stiffness * float(np.sum(m.home_lengths)))


def reach_grid(stack: Stack, mode: Mode = "tension", tip_force: ArrayLike = (0.0, 0.0),
               tip_moment: float = 0.0, points: int = GRID_POINTS,
               max_tension: float | None = None) -> ReachGrid:
    """The forward map on a ``points`` x ``points`` command grid, driven quasi-statically
    as :func:`~tenstack.statics.workspace` drives it (fast: one continuation per row).

    The grid is one of tensions tau_j in [0, max_tension]; in length control its
    commands are the cable lengths of those equilibria, and the search runs over
    :func:`length_range` (the shortest kept > 0). The grid only seeds the search:
    every answer is checked from rest.
    """
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= 1000:
        raise ValueError(f"grid points must be a whole number in [2, 1000], got {points!r}")
    control = control_mode(mode)
    load = load_vector(tip_force, tip_moment)
    problem = Problem(stack, control.name, (float(load[0]), float(load[1])), float(load[2]))
    top = default_max_tension(stack) if max_tension is None else float(max_tension)
    if not (math.isfinite(top) and top > 0):
        raise ValueError(f"max tension must be finite and > 0, got {max_tension!r}")
    # one tension workspace seeds both modes: a tension equilibrium is a length one
    # with the commanded lengths its cable lengths (same KKT point, the tensions its
    # multipliers), and length control is driven from it without the stalls that a
    # grid of lengths mostly runs into
    ws = workspace(stack, "tension", (0.0, top), (0.0, top), (points, points), tip_force,
                   tip_moment)
    usable = ws.stable & ws.feasible
    if control.name == "tension":
        cmds = np.stack(np.meshgrid(*ws.grid, indexing="ij"), axis=-1)
        lo, hi = (0.0, 0.0), (4.0 * top, 4.0 * top)
    else:
        cmds = ws.lengths
        lmin, lmax = length_range(stack)
        lmin = np.maximum(lmin, MIN_LENGTH * lmax)
        lo, hi = (float(lmin[0]), float(lmin[1])), (float(lmax[0]), float(lmax[1]))
    taus = np.stack(np.meshgrid(*ws.grid, indexing="ij"), axis=-1)
    return ReachGrid(problem, cmds, ws.tips, ws.alphas, usable, lo, hi, taus, top)


@dataclass(frozen=True)
class ReachSolution:
    """One command and the equilibrium it leads to from rest.

    ``distance`` is |p - target| (with theta: sqrt(dx^2 + dy^2 + (ell dtheta)^2)),
    ``theta_error`` theta - theta_target (None without a target theta);
    ``reached``: stable, feasible and within the tolerance.
    """

    commands: tuple[float, float]
    equilibrium: Equilibrium
    distance: float
    theta_error: float | None
    reached: bool

    @property
    def max_tension(self) -> float:
        return float(np.max(self.equilibrium.tensions))

    def to_dict(self) -> dict[str, Any]:
        eq = self.equilibrium
        out: dict[str, Any] = json_ready({
            "reached": self.reached, "commands": list(self.commands), "mode": eq.mode,
            "alphas": eq.alphas, "tip": eq.tip, "tensions": eq.tensions,
            "lengths": eq.lengths, "margin": eq.min_eigenvalue, "stable": eq.stable,
            "feasible": eq.feasible, "distance": self.distance,
            "theta_error": self.theta_error, "min_clearance": eq.min_clearance,
            "contacts": [c.to_dict() for c in eq.contacts],
            "snap_throughs": len(eq.snaps)})
        return out


@dataclass(frozen=True)
class Reach:
    """The answer of :func:`reach`.

    ``best``: the chosen solution (stable, feasible, smallest largest tension)
    when ``reached``, else the nearest reachable point found (None if no
    command of the grid has an equilibrium). ``solutions``: every command
    found that reaches the target, distinct poses, best first.
    """

    target: tuple[float, ...]
    mode: Mode
    reached: bool
    best: ReachSolution | None
    solutions: tuple[ReachSolution, ...]
    distance: float
    tolerance: float
    reason: str
    ell: float = field(default=1.0)

    def to_dict(self, every: bool = False) -> dict[str, Any]:
        """The JSON contract: reached, commands, mode, alphas, tip, tensions, margin,
        feasible, distance (+ target, reason, tolerance; ``every``: solutions)."""
        base: dict[str, Any] = {
            "reached": self.reached, "mode": self.mode, "target": list(self.target),
            "reason": self.reason, "tolerance": self.tolerance, "theta_weight": self.ell,
            "distance": json_ready(self.distance)}
        if self.best is None:
            base |= {"commands": None, "alphas": None, "tip": None, "tensions": None,
                     "margin": None, "feasible": False, "stable": False}
        else:
            base = self.best.to_dict() | base
        if every:
            base["solutions"] = [s.to_dict() for s in self.solutions]
        return base


def _target(stack: Stack, target: ArrayLike) -> Target:
    t = np.asarray(target, dtype=float).reshape(-1)
    if t.shape not in ((2,), (3,)) or not np.all(np.isfinite(t)):
        raise ValueError(f"target must be 2 or 3 finite numbers (x, y[, theta]), got {target!r}")
    ell = float(sum(s.h1 + s.h2 + s.h3 for s in stack.segments))
    return Target(tuple(float(v) for v in t), ell if ell > 0 else model(stack).size)


def _seeds(grid: ReachGrid, target: Target) -> list[tuple[FloatArray, FloatArray]]:
    """(command, tension) pairs to start Newton from: grid triangles whose tip image holds
    the target (barycentric interpolation), then the nearest usable grid points."""
    p = np.array(target.point[:2])
    n1, n2 = grid.shape
    seeds: list[tuple[FloatArray, FloatArray]] = []
    for i in range(n1 - 1):
        for j in range(n2 - 1):
            for tri in (((i, j), (i + 1, j), (i + 1, j + 1)), ((i, j), (i + 1, j + 1), (i, j + 1))):
                if not all(grid.usable[v] for v in tri):
                    continue
                al = [grid.alphas[v] for v in tri]
                if max(float(np.abs(x - y).max()) for x in al for y in al) > GRID_JUMP:
                    continue
                P = [grid.tips[v][:2] for v in tri]
                A = np.column_stack([P[1] - P[0], P[2] - P[0]])
                try:
                    w = np.linalg.solve(A, p - P[0])
                except np.linalg.LinAlgError:
                    continue
                if w.min() >= -1e-9 and w.sum() <= 1 + 1e-9:
                    U = [grid.commands[v] for v in tri]
                    T = [grid.tensions[v] for v in tri]
                    seeds.append((U[0] + w[0] * (U[1] - U[0]) + w[1] * (U[2] - U[0]),
                                  T[0] + w[0] * (T[1] - T[0]) + w[1] * (T[2] - T[0])))
    ok = np.argwhere(grid.usable)
    if len(ok):
        d = np.array([target.residual(grid.tips[tuple(v)]) for v in ok])
        order = np.lexsort((ok[:, 1], ok[:, 0], np.linalg.norm(d, axis=1)))
        seeds += [(grid.commands[tuple(ok[k])], grid.tensions[tuple(ok[k])])
                  for k in order[:MAX_ATTEMPTS]]
    return seeds


def reach(stack: Stack, target: ArrayLike, mode: Mode = "tension",
          tip_force: ArrayLike = (0.0, 0.0), tip_moment: float = 0.0,
          grid: ReachGrid | None = None, points: int = GRID_POINTS,
          max_tension: float | None = None) -> Reach:
    """The commands that put the tip at ``target`` = (x, y) or (x, y, theta) (module doc).

    ``grid`` (from :func:`reach_grid` for the same stack, mode and load) is
    reused when given; otherwise one of ``points`` x ``points`` is sampled.
    """
    t = _target(stack, target)
    if grid is None:
        grid = reach_grid(stack, mode, tip_force, tip_moment, points, max_tension)
    else:
        load = load_vector(tip_force, tip_moment)
        want = (grid.problem.stack, control_mode(mode).name, tuple(map(float, load)))
        have = (stack, grid.problem.mode, (*grid.problem.tip_force, grid.problem.tip_moment))
        if want != have:
            raise ValueError("the reach grid was sampled for another stack, mode or load")
    problem = grid.problem
    m = model(stack)
    tol = REACH_RTOL * m.size
    forward = FromRest(problem)
    scale = max(float(np.max(np.abs(grid.hi))), 1.0)
    fits: list[Fit] = []
    tried: list[FloatArray] = []
    for u0, tau0 in _seeds(grid, t):
        if len(fits) >= MAX_SEEDS or len(tried) >= MAX_ATTEMPTS:
            break
        if any(float(np.abs(u0 - v).max()) <= SAME_COMMAND * scale for v in tried):
            continue
        tried.append(u0)
        if any(_covers(f, u0, scale) for f in fits if f.error <= tol):
            continue
        fit = _fit(problem, t, u0, tau0, grid, forward)
        if fit is not None:
            fits.append(fit)
    sols = _solutions(t, fits, tol)
    reached = [s for s in sols if s.reached]
    if reached:
        best = reached[0]
        why = (f"{len(reached)} command(s) reach the target; chosen: the stable, feasible one "
               "with the smallest largest tension")
        return Reach(t.point, problem.mode, True, best, tuple(reached), best.distance, tol, why,
                     t.ell)
    near = min(sols, key=lambda s: (s.distance, s.commands), default=None)
    if near is None:
        return Reach(t.point, problem.mode, False, None, (), math.inf, tol,
                     "no command of the grid has an equilibrium", t.ell)
    return Reach(t.point, problem.mode, False, near, (), near.distance, tol,
                 f"unreachable: the nearest reachable point found is {near.distance:.6g} away",
                 t.ell)


def _local(problem: Problem, t: Target, u0: FloatArray, lo: Sequence[float],
           hi: Sequence[float]) -> tuple[Outcome, Fit] | None:
    """Newton continued from the from-rest equilibrium of ``u0`` (short continuations,
    cheap): the seed's outcome and the fit, None if ``u0`` has no equilibrium."""
    first = FromRest(problem)(u0)
    if first.equilibrium is None:
        return None
    local = FromState(problem, first.equilibrium, u0)
    return first, solve_commands(problem, local, t, u0, lo, hi, first=first)


def _fit(problem: Problem, t: Target, u0: FloatArray, tau0: FloatArray, grid: ReachGrid,
         forward: FromRest) -> Fit | None:
    """Newton from seed ``u0`` continued from its equilibrium, then polished on the
    from-rest map itself, which decides.

    In length control the continued fit runs in tension control first, from the
    seed's tensions ``tau0``: both cables taut, a length equilibrium is the tension
    one with the same pose (its tensions the multipliers), and the tension map has
    no slack kinks; its cable lengths are then the commands. Where that fails (the
    target stable under length control only), the fit runs on the lengths.
    """
    u0 = np.clip(u0, grid.lo, grid.hi)  # an interpolated seed may round past a bound
    fit: Fit | None = None
    if problem.mode == "length":
        tp = replace(problem, mode="tension")
        top = 4.0 * grid.max_tension
        tl = _local(tp, t, np.clip(tau0, 0.0, top), (0.0, 0.0), (top, top))
        if tl is not None and tl[1].equilibrium is not None and tl[1].error <= \
                REACH_RTOL * problem.m.size:
            eq_t = tl[1].equilibrium
            fit = Fit(np.clip(eq_t.lengths, grid.lo, grid.hi), eq_t, tl[1].r, tl[1].error,
                      tl[1].evaluations)
    first: Outcome | None = None
    if fit is None:
        loc = _local(problem, t, u0, grid.lo, grid.hi)
        if loc is None:
            return None
        first, fit = loc
    check = forward(fit.u)
    if check.equilibrium is None:
        # reached by continuation only (from rest the stack goes elsewhere, or nowhere):
        # the from-rest map is searched from the seed itself
        first = forward(u0) if first is None else first
        if first.equilibrium is None:
            return None
        return solve_commands(problem, forward, t, u0, grid.lo, grid.hi, first=first,
                              iterations=POLISH_ITERATIONS, evaluations=POLISH_ITERATIONS)
    # the from-rest pose matches the continued one to rounding unless the paths differ:
    # polish only what the tolerance needs
    return solve_commands(problem, forward, t, fit.u, grid.lo, grid.hi,
                          goal=POLISH_GOAL * REACH_RTOL * problem.m.size, first=check,
                          iterations=POLISH_ITERATIONS, evaluations=POLISH_ITERATIONS)


def _covers(fit: Fit, u0: FloatArray, scale: float) -> bool:
    return float(np.abs(fit.u - u0).max()) <= 1e-6 * scale


def _solutions(t: Target, fits: Sequence[Fit], tol: float) -> list[ReachSolution]:
    """Distinct poses, each with its command of smallest largest tension, ordered:
    reached first, then by largest tension, then by command."""
    out: list[ReachSolution] = []
    for f in fits:
        eq = f.equilibrium
        if eq is None:
            continue
        r = t.residual(eq.tip)
        dist = float(np.linalg.norm(r))
        th = float(eq.tip[2] - t.point[2]) if t.has_theta else None
        ok = bool(dist <= tol and eq.stable and eq.feasible)
        sol = ReachSolution((float(f.u[0]), float(f.u[1])), eq, dist, th, ok)
        same = [k for k, s in enumerate(out)
                if float(np.abs(s.equilibrium.alphas - eq.alphas).max()) < SAME_POSE]
        if not same:
            out.append(sol)
        elif _rank(sol) < _rank(out[same[0]]):
            out[same[0]] = sol
    out.sort(key=_rank)
    return out


def _rank(s: ReachSolution) -> tuple[Any, ...]:
    return (not s.reached, round(s.max_tension, 12) if s.reached else s.distance, s.commands)
