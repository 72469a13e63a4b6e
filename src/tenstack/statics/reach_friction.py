"""Reach through eyelets with friction: a secant fit on the from-rest loading map.

With eyelet friction (:mod:`tenstack.statics.friction`) the equilibrium of a
command depends on the path to it. :func:`~tenstack.statics.equilibrium` with
``cables`` takes the loading path from rest (the command ramped up
monotonically), and that map u -> tip is continuous but only piecewise
smooth: it kinks where an eyelet changes state (slips, sticks, a cable goes
slack). The exact Jacobian of :mod:`~tenstack.statics.inverse` is the
frictionless model's, so :func:`reach_with_friction` uses no derivative of the
friction map:

1. seeds: every command the frictionless reach
   (:func:`~tenstack.statics.reach.reach`) finds, with its exact frictionless
   Jacobian as the first secant model (friction changes the map by O(mu));
   then, since friction moves the reachable set (a target near its edge may
   lie outside the frictionless one), the nearest points of the friction map
   sampled on rays from rest (:func:`friction_rays`: a monotone ramp along a
   ray passes the from-rest loading equilibrium of every command on it), the
   first model the least-squares secant of their grid neighbours;
2. from each seed, Broyden's method on the from-rest map with friction
   (:func:`secant_commands`): the step that zeroes the model, halved until
   |r| decreases, the model updated by the secant of every trial (Broyden's
   "good" rank-one update), inside the commands' bounds (a slack cable's
   tension stays at 0);
3. a command reaches the target when its from-rest equilibrium with friction
   is stable, feasible and within :data:`~tenstack.statics.reach.REACH_RTOL` x
   size of it, measured on that map itself: ``stack equilibrium --friction``
   with the command lands there.

Tension control and (x, y) targets only. A target theta is a third condition
for two commands, met only on a surface of (x, y, theta), where the
frictionless reach stops at a least-squares point certified by its exact
Jacobian; a secant model of a kinked map certifies no such point. In length
control a slack cable's command moves nothing (a zero column the secant
updates cannot recover) and the fit is not verified there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.inverse import (
    MAX_TRIALS,
    STEP_RTOL,
    Fit,
    FromRest,
    Target,
    tip_jacobian,
    to_box,
)
from tenstack.statics.model import FloatArray, model
from tenstack.statics.reach import (
    MAX_SEEDS,
    POLISH_GOAL,
    REACH_RTOL,
    Reach,
    answer,
    reach,
    solutions,
    target_of,
)
from tenstack.statics.reach_grid import GRID_POINTS, ReachGrid, reach_grid
from tenstack.statics.trajectory import trajectory

#: Rays (and samples per ray) of :func:`friction_rays` by default.
RAYS = 12
#: Seeds taken from the rays at most.
RAY_SEEDS = 6

#: Broyden iterations of one fit, and forward evaluations (each a from-rest loading) at most.
SECANT_ITERATIONS = 30
SECANT_EVALUATIONS = 60


def secant_commands(forward: FromRest, target: Target, u0: FloatArray, jac0: FloatArray,
                    lo: Sequence[float], hi: Sequence[float], goal: float,
                    iterations: int = SECANT_ITERATIONS,
                    evaluations: int = SECANT_EVALUATIONS) -> Fit:
    """Broyden's method on r(u) = p(forward(u)) - target within lo <= u <= hi (module doc).

    ``jac0`` is the first model of dr/du (the target's rows). A trial step is
    kept when the forward map has an equilibrium there and |r| decreases, else
    halved (:data:`~tenstack.statics.inverse.MAX_TRIALS` times at most); every
    trial with an equilibrium updates the model. Ends at |r| <= ``goal``, when
    steps vanish, or after ``iterations`` (``evaluations`` of the map).
    """
    lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    u = to_box(np.asarray(u0, dtype=float), lo_a, hi_a)
    out = forward(u)
    evals = 1
    if out.equilibrium is None:
        return Fit(u, None, np.full(len(target.point), math.nan), math.inf, evals, (), out.why)
    eq = out.equilibrium
    r = target.residual(eq.tip)
    err = float(np.linalg.norm(r))
    J = np.array(jac0, dtype=float)
    scale = float(max(np.abs(hi_a[np.isfinite(hi_a)]).max(initial=0.0), 1.0))
    refused = ""
    for _ in range(iterations):
        if err <= goal:
            break
        step = _step(J, r, u, lo_a, hi_a)
        if step is None:
            break
        accepted = False
        for _trial in range(MAX_TRIALS):
            if evals >= evaluations:
                break
            trial = to_box(u + step, lo_a, hi_a)
            s = trial - u
            if float(np.abs(s).max()) <= STEP_RTOL * scale:
                break
            new = forward(trial)
            evals += 1
            refused = new.why or refused
            if new.equilibrium is not None:
                r_new = target.residual(new.equilibrium.tip)
                J = J + np.outer((r_new - r) - J @ s, s) / float(s @ s)
                e_new = float(np.linalg.norm(r_new))
                if e_new < err:
                    u, eq, r, err = trial, new.equilibrium, r_new, e_new
                    accepted = True
                    break
            step = 0.5 * step
        if not accepted:
            break
    return Fit(u, eq, r, err, evals, (), "" if err <= goal else refused)


def _step(J: FloatArray, r: FloatArray, u: FloatArray, lo: FloatArray,
          hi: FloatArray) -> FloatArray | None:
    """The model's step, a command held at a bound it would cross (a slack cable stays
    slack): least squares on the free commands (the nearest point of the boundary
    curve when the other command is held)."""
    free = np.ones(len(u), bool)
    for _ in range(len(u)):
        step = np.zeros(len(u))
        if not free.any():
            return None
        try:
            step[free] = np.linalg.lstsq(J[:, free], -r, rcond=None)[0]
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(step)):
            return None
        out = free & (((u <= lo) & (step < 0)) | ((u >= hi) & (step > 0)))
        if not out.any():
            return step
        free &= ~out
    return None


@dataclass(frozen=True)
class FrictionRays:
    """The from-rest friction map sampled on rays u = s d from rest (:func:`friction_rays`):
    ``commands`` (R, S, 2), ``tips`` (R, S, 3), ``usable`` (R, S) stable and feasible."""

    commands: FloatArray
    tips: FloatArray
    usable: np.ndarray


def friction_rays(stack: Stack, cables: Cables, top: float, tip_force: ArrayLike = (0.0, 0.0),
                  tip_moment: float = 0.0, rays: int = RAYS) -> FrictionRays:
    """``rays`` rays of directions from (1, 0) to (0, 1) across [0, top]^2, each driven as one
    monotone ramp from rest (:func:`~tenstack.statics.trajectory` with ``cables``)."""
    phis = np.linspace(0.0, 0.5 * math.pi, rays)
    s = np.linspace(0.0, 1.0, rays)[:, None] ** 2  # denser near rest: the tip moves fastest
    cmds, tips, usable = [], [], []
    for phi in phis:
        d = np.array([math.cos(phi), math.sin(phi)])
        u = s * top * d / float(d.max())
        tr = trajectory(stack, u, "tension", tip_force, tip_moment, resume=False, cables=cables)
        cmds.append(u)
        tips.append(tr.tips)
        usable.append(tr.ok & tr.stable & tr.feasible)
    return FrictionRays(np.array(cmds), np.array(tips), np.array(usable))


def _ray_seeds(fr: FrictionRays, t: Target) -> list[tuple[FloatArray, FloatArray]]:
    """The usable samples nearest the target, each with the least-squares secant of the
    tips of its usable grid neighbours (the first model of its fit)."""
    R, S = fr.usable.shape
    idx = np.argwhere(fr.usable)
    if not len(idx):
        return []
    d = np.array([np.linalg.norm(t.residual(fr.tips[i, j])) for i, j in idx])
    out: list[tuple[FloatArray, FloatArray]] = []
    for k in np.lexsort((idx[:, 1], idx[:, 0], d)):
        i, j = (int(v) for v in idx[k])
        nb = [(a, b) for a, b in ((i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1))
              if 0 <= a < R and 0 <= b < S and fr.usable[a, b]]
        dU = np.array([fr.commands[a, b] - fr.commands[i, j] for a, b in nb]).reshape(-1, 2)
        dP = np.array([t.residual(fr.tips[a, b]) - t.residual(fr.tips[i, j])
                       for a, b in nb]).reshape(len(nb), -1)
        if len(nb) < 2 or np.linalg.matrix_rank(dU) < 2:
            continue
        out.append((fr.commands[i, j], np.linalg.lstsq(dU, dP, rcond=None)[0].T))
        if len(out) >= RAY_SEEDS:
            break
    return out


def reach_with_friction(stack: Stack, target: ArrayLike, cables: Cables,
                        tip_force: ArrayLike = (0.0, 0.0), tip_moment: float = 0.0,
                        grid: ReachGrid | None = None, points: int = GRID_POINTS,
                        max_tension: float | None = None) -> Reach:
    """The tensions whose from-rest equilibrium through eyelets with friction puts the
    tip at ``target`` = (x, y) (module doc); frictionless ``cables``: :func:`reach`.

    ``grid`` is the frictionless seed grid (:func:`reach_grid`, tension control).
    """
    if cables.frictionless:
        return reach(stack, target, "tension", tip_force, tip_moment, grid, points, max_tension)
    t = target_of(stack, target)
    if t.has_theta:
        raise ValueError("with eyelet friction reach takes (x, y) targets only: a tip "
                         "orientation is a third condition a secant fit of the kinked "
                         "friction map cannot certify")
    if grid is None:
        grid = reach_grid(stack, "tension", tip_force, tip_moment, points, max_tension)
    plain = reach(stack, t.point, "tension", tip_force, tip_moment, grid=grid)
    seeds = [(np.array(s.commands), t.rows(tip_jacobian(grid.problem, s.equilibrium,
                                                        np.array(s.commands))))
             for s in (plain.solutions if plain.reached else
                       (plain.best,) if plain.best is not None else ())][:MAX_SEEDS]
    forward = FromRest(replace(grid.problem, cables=cables))
    tol = REACH_RTOL * model(stack).size
    fits = [secant_commands(forward, t, u0, jac0, grid.lo, grid.hi, POLISH_GOAL * tol)
            for u0, jac0 in seeds]
    if not any(f.error <= tol for f in fits):  # friction moved the target out of the seeds'
        rays = friction_rays(stack, cables, grid.max_tension, tip_force, tip_moment)
        fits += [secant_commands(forward, t, u0, jac0, grid.lo, grid.hi, POLISH_GOAL * tol)
                 for u0, jac0 in _ray_seeds(rays, t)]
    return answer(t, "tension", solutions(t, fits, tol), tol)
