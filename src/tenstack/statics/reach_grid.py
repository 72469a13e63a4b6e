"""The seed grid of reach and follow: the forward map sampled on a command grid.

:func:`~tenstack.statics.reach.reach` starts Newton from seeds (step 1 and 2
of its module doc): :func:`reach_grid` samples the forward map from rest on a
command grid (tensions 0 .. ``max_tension``, or the cable lengths of those
equilibria in length control), and :func:`seeds` gives the grid triangles
whose tip image holds a target, the command interpolated barycentrically,
then the grid points nearest it. The grid only seeds the search: every answer
is checked from rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.model.segment import rho
from tenstack.model.stack import Stack
from tenstack.statics.control import Mode, control_mode
from tenstack.statics.inverse import Problem, Target
from tenstack.statics.model import FloatArray, load_vector, model
from tenstack.statics.workspace import workspace

#: Default largest tension of the grid and of the search, in units of k_max x the stack's
#: home cable length (the search goes to 4 x this: beyond, a target is called unreachable).
TENSION_SPAN = 3.0
#: Grid points per command axis by default.
GRID_POINTS = 16
#: Neighbouring grid equilibria further apart than this [rad] straddle a jump.
GRID_JUMP = 0.25
#: The shortest commanded length searched, as a fraction of the longest.
MIN_LENGTH = 1e-3
#: Nearest grid points offered as seeds after the triangles holding the target.
NEAREST = 10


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


def seeds(grid: ReachGrid, target: Target) -> list[tuple[FloatArray, FloatArray]]:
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
                  for k in order[:NEAREST]]
    return seeds
