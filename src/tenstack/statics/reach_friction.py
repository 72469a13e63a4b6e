"""Reach through eyelets with friction: Newton on the from-rest loading map.

With eyelet friction (:mod:`tenstack.statics.friction`) the equilibrium of a
command depends on the path to it. :func:`~tenstack.statics.equilibrium` with
``cables`` takes the loading path from rest (the command ramped up
monotonically; in length control the cables that get longer paid out first),
and that map u -> tip is continuous but only piecewise smooth: it kinks where
an eyelet changes state on the path (slips, sticks, a cable goes slack).
:func:`reach_with_friction` solves p(u) = target on that map itself:

1. the Jacobian is the tangent of the final equilibrium with its eyelet
   states held (:func:`~tenstack.statics.inverse.friction_jacobian`), the
   lengths the sticking eyelets hold moving with the command as the stick
   events on the loading path make them move (tension control:
   :func:`~tenstack.statics.friction_jacobian.held_rates`): the map's
   derivative wherever it is smooth (a slipping eyelet keeps the capstan ratio
   whatever the path) and the walk of the stick events applies (a stick another
   eyelet's slip set off included); in length control a model of the map
   (:mod:`tenstack.statics.friction_jacobian`). The Levenberg-Marquardt of
   :func:`~tenstack.statics.inverse.solve_commands` accepts only steps that
   reduce the residual measured on the map;
2. tension control: seeded by every command the frictionless reach
   (:func:`~tenstack.statics.reach.reach`) finds (friction changes the map by
   O(mu)), then, where none reaches (friction moves the reachable set: a
   target near its edge may lie outside the frictionless one), by the nearest
   points of the friction map sampled on rays from rest (:func:`friction_rays`);
3. length control: from rest an inextensible cable with friction cannot go
   taut second (:data:`~tenstack.statics.return_mapping.GOING_TAUT`: reeling
   both cables in from rest has no consistent eyelet state), so the loading
   map reaches the two curves of one taut cable, the other slack: each is
   searched with the slack cable commanded at the longest length it can have
   inside the stops (it stays slack on the whole path), seeded by the loading
   curve sampled from rest (:func:`taut_curve`). A target off both curves is
   unreachable in length control with friction (the nearest point is given);
4. a command reaches the target when its from-rest equilibrium with friction
   is stable, feasible and within :data:`~tenstack.statics.reach.REACH_RTOL` x
   size of it: ``stack equilibrium --friction`` with the command lands there.

A target theta is a third condition, as without friction: the fit is the
least-squares point of the three residual rows (theta weighed by the stack's
home height), which reaches the target only where it lies on the surface the
two commands sweep (in length control: on a taut-cable curve).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.control import Mode, control_mode
from tenstack.statics.inverse import Fit, FromRest, Problem, Target, solve_commands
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
#: Seeds taken from each taut-cable curve at most (length control).
CURVE_SEEDS = 2


@dataclass(frozen=True)
class FrictionRays:
    """The from-rest friction map sampled on rays u = s d from rest (:func:`friction_rays`):
    ``commands`` (R, S, 2), ``tips`` (R, S, 3), ``usable`` (R, S) stable and feasible,
    ``lengths`` (R, S, 2) the cable lengths there."""

    commands: FloatArray
    tips: FloatArray
    usable: np.ndarray
    lengths: FloatArray


def friction_rays(stack: Stack, cables: Cables, top: float, tip_force: ArrayLike = (0.0, 0.0),
                  tip_moment: float = 0.0, rays: int = RAYS, samples: int | None = None,
                  phis: ArrayLike | None = None) -> FrictionRays:
    """``rays`` rays of directions from (1, 0) to (0, 1) (or at the angles ``phis``)
    across [0, top]^2, each driven as one monotone tension ramp from rest of ``samples``
    points (default ``rays``; :func:`~tenstack.statics.trajectory` with ``cables``):
    a monotone ramp along a ray passes the from-rest loading equilibrium of every
    command on it."""
    angles = np.linspace(0.0, 0.5 * math.pi, rays) if phis is None else np.asarray(phis, float)
    n_s = rays if samples is None else samples
    s = np.linspace(0.0, 1.0, n_s)[:, None] ** 2  # denser near rest: the tip moves fastest
    cmds, tips, usable, lens = [], [], [], []
    for phi in angles:
        d = np.array([math.cos(phi), math.sin(phi)])
        d = np.where(np.abs(d) < 1e-15, 0.0, d)  # cos(pi/2): the other cable exactly slack
        u = s * top * d / float(d.max())
        tr = trajectory(stack, u, "tension", tip_force, tip_moment, resume=False, cables=cables)
        cmds.append(u)
        tips.append(tr.tips)
        usable.append(tr.ok & tr.stable & tr.feasible)
        lens.append(tr.lengths)
    return FrictionRays(np.array(cmds), np.array(tips), np.array(usable), np.array(lens))


def _nearest(fr: FrictionRays, t: Target, count: int) -> list[tuple[int, int]]:
    """The ``count`` usable samples nearest the target (ties: by ray, then sample)."""
    idx = np.argwhere(fr.usable)
    if not len(idx):
        return []
    d = np.array([np.linalg.norm(t.residual(fr.tips[i, j])) for i, j in idx])
    order = np.lexsort((idx[:, 1], idx[:, 0], d))[:count]
    return [(int(idx[k, 0]), int(idx[k, 1])) for k in order]


def reach_with_friction(stack: Stack, target: ArrayLike, cables: Cables,
                        tip_force: ArrayLike = (0.0, 0.0), tip_moment: float = 0.0,
                        grid: ReachGrid | None = None, points: int = GRID_POINTS,
                        max_tension: float | None = None, mode: Mode = "tension") -> Reach:
    """The commands whose from-rest equilibrium through eyelets with friction puts the
    tip at ``target`` = (x, y) or (x, y, theta) (module doc); frictionless ``cables``:
    :func:`~tenstack.statics.reach.reach`, unchanged.

    ``grid`` is the frictionless seed grid (:func:`reach_grid` for the same ``mode``).
    """
    control = control_mode(mode)
    if cables.frictionless:
        return reach(stack, target, control.name, tip_force, tip_moment, grid, points,
                     max_tension)
    t = target_of(stack, target)
    if grid is None:
        grid = reach_grid(stack, control.name, tip_force, tip_moment, points, max_tension)
    elif grid.problem.mode != control.name:
        raise ValueError("the reach grid was sampled for another mode")
    problem = replace(grid.problem, cables=cables)
    tol = REACH_RTOL * model(stack).size
    if control.name == "tension":
        fits = _tension_fits(problem, t, grid, tol)
    else:
        fits = _length_fits(problem, t, grid)
    return answer(t, control.name, solutions(t, fits, tol), tol)


def _fit(problem: Problem, t: Target, u0: FloatArray, lo: tuple[float, float],
         hi: tuple[float, float]) -> Fit:
    tol = REACH_RTOL * problem.m.size
    return solve_commands(problem, FromRest(problem), t, u0, lo, hi, goal=POLISH_GOAL * tol)


def _tension_fits(problem: Problem, t: Target, grid: ReachGrid, tol: float) -> list[Fit]:
    """Fits from the frictionless answers, then (none reaching) from the rays' samples."""
    p = problem
    plain = reach(p.stack, t.point, "tension", p.tip_force, p.tip_moment, grid=grid)
    seeds = [np.array(s.commands) for s in (plain.solutions if plain.reached else
                                             (plain.best,) if plain.best is not None else ())]
    fits = [_fit(p, t, u0, grid.lo, grid.hi) for u0 in seeds[:MAX_SEEDS]]
    if not any(s.reached for s in solutions(t, fits, tol)):
        rays = friction_rays(p.stack, _cables(p), grid.max_tension, p.tip_force, p.tip_moment)
        # nearest first, until one reaches; a sample no nearer than the nearest point
        # found is not fitted (the fits only descend: it would need another basin)
        for i, k in _nearest(rays, t, RAY_SEEDS):
            if float(np.linalg.norm(t.residual(rays.tips[i, k]))) >= min(
                    (f.error for f in fits), default=math.inf):
                continue
            fits.append(_fit(p, t, rays.commands[i, k], grid.lo, grid.hi))
            if any(s.reached for s in solutions(t, fits[-1:], tol)):
                break
    return fits


def taut_curve(problem: Problem, grid: ReachGrid, cable: int) -> FrictionRays:
    """The loading curve of one taut cable from rest, the other slack: a tension ramp of
    cable ``cable`` to 4 x the grid's largest tension, sampled at the grid's size."""
    p = problem
    return friction_rays(p.stack, _cables(p), 4.0 * grid.max_tension, p.tip_force,
                         p.tip_moment, rays=1, samples=grid.shape[0],
                         phis=(0.5 * math.pi * cable,))


def _length_fits(problem: Problem, t: Target, grid: ReachGrid) -> list[Fit]:
    """Per cable: the fit with it taut and the other commanded at its longest (slack),
    from the nearest samples of its loading curve."""
    fits = []
    for j in (0, 1):
        o = 1 - j
        lo, hi = list(grid.lo), list(grid.hi)
        lo[o] = hi[o]
        box = (float(lo[0]), float(lo[1])), (float(hi[0]), float(hi[1]))
        curve = taut_curve(problem, grid, j)
        for _, k in _nearest(curve, t, CURVE_SEEDS):
            u0 = np.array(box[1], dtype=float)
            u0[j] = curve.lengths[0, k, j]
            fits.append(_fit(problem, t, u0, *box))
    return fits


def _cables(p: Problem) -> Cables:
    assert p.cables is not None
    return p.cables
