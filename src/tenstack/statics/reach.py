"""Reach: the cable commands that put the tip at a target (the inverse of sec. 6).

Two cables give the stack two inputs, so a tip position (x, y) asks for two
command values; several commands may lead to it (a cable slack or both
pulling, and the forward map folds where the stack snaps through), and a
target orientation theta is a third condition the stack meets only on a
surface of its (x, y, theta) space. :func:`reach` finds every command whose
equilibrium, reached from rest exactly as :func:`~tenstack.statics.equilibrium`
reaches it, puts the tip at the target:

1. the forward map from rest is sampled on a command grid
   (:func:`~tenstack.statics.reach_grid.reach_grid`, reusable for many targets):
   tensions 0 .. ``max_tension`` (denser near 0, where the tip moves fastest),
   or commanded lengths between the shortest and the longest each cable can
   have inside the stops;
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
from numpy.typing import ArrayLike

from tenstack.io.jsonio import json_ready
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
from tenstack.statics.reach_grid import GRID_POINTS, NEAREST, ReachGrid, reach_grid, seeds
from tenstack.statics.results import Equilibrium

#: A target is reached when the from-rest tip lies within this fraction of the stack's size.
REACH_RTOL = 1e-10
#: Two commands closer than this fraction of the command scale are the same seed.
SAME_COMMAND = 1e-9
#: Seeds fitted at most per target (the triangles holding it first, then the nearest
#: grid points) ...
MAX_SEEDS = 4
#: ... of at most this many tried (a seed that cannot be reached from rest is skipped).
MAX_ATTEMPTS = NEAREST
#: Newton steps (and forward evaluations) on the from-rest map after the continued fit.
POLISH_ITERATIONS = 8
#: The polish stops within this fraction of the reach tolerance.
POLISH_GOAL = 1e-2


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


def target_of(stack: Stack, target: ArrayLike) -> Target:
    t = np.asarray(target, dtype=float).reshape(-1)
    if t.shape not in ((2,), (3,)) or not np.all(np.isfinite(t)):
        raise ValueError(f"target must be 2 or 3 finite numbers (x, y[, theta]), got {target!r}")
    ell = float(sum(s.h1 + s.h2 + s.h3 for s in stack.segments))
    return Target(tuple(float(v) for v in t), ell if ell > 0 else model(stack).size)


def reach(stack: Stack, target: ArrayLike, mode: Mode = "tension",
          tip_force: ArrayLike = (0.0, 0.0), tip_moment: float = 0.0,
          grid: ReachGrid | None = None, points: int = GRID_POINTS,
          max_tension: float | None = None) -> Reach:
    """The commands that put the tip at ``target`` = (x, y) or (x, y, theta) (module doc).

    ``grid`` (from :func:`reach_grid` for the same stack, mode and load) is
    reused when given; otherwise one of ``points`` x ``points`` is sampled.
    """
    t = target_of(stack, target)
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
    for u0, tau0 in seeds(grid, t):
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
    return answer(t, problem.mode, solutions(t, fits, tol), tol)


def answer(t: Target, mode: Mode, sols: Sequence[ReachSolution], tol: float) -> Reach:
    """The :class:`Reach` of ranked solutions (:func:`solutions`): the best that reaches,
    else the nearest point found."""
    reached = [s for s in sols if s.reached]
    if reached:
        best = reached[0]
        why = (f"{len(reached)} command(s) reach the target; chosen: the stable, feasible one "
               "with the smallest largest tension")
        return Reach(t.point, mode, True, best, tuple(reached), best.distance, tol, why, t.ell)
    near = min(sols, key=lambda s: (s.distance, s.commands), default=None)
    if near is None:
        return Reach(t.point, mode, False, None, (), math.inf, tol,
                     "no command of the grid has an equilibrium", t.ell)
    return Reach(t.point, mode, False, near, (), near.distance, tol,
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


def solutions(t: Target, fits: Sequence[Fit], tol: float) -> list[ReachSolution]:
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
