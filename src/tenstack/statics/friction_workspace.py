"""The workspace with eyelet friction: every grid point reached by loading from rest.

With friction the equilibrium of a command depends on the path to it. The
frictionless workspace drives rows across the grid (:mod:`tenstack.statics.workspace`),
which with friction would pull a slack cable in against a cable that then
pays out -- a path with its own hysteresis, different for every row. Here
every grid point is instead the equilibrium :func:`tenstack.statics.equilibrium`
reports for it, loading from rest (both commands ramped together from the
rest command): the workspace of the loading path, one continuation per point.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.control import Mode, control_mode
from tenstack.statics.curvature import curvature
from tenstack.statics.equilibria import equilibrium
from tenstack.statics.model import FloatArray, load_vector
from tenstack.statics.results import Workspace


def loading_workspace(stack: Stack, mode: Mode, g1: FloatArray, g2: FloatArray,
                      tip_force: ArrayLike, tip_moment: float, cables: Cables,
                      callback: Callable[[int, int], None] | None = None) -> Workspace:
    """The workspace over the grid g1 x g2 of the loading path (module docstring)."""
    n1, n2, n = len(g1), len(g2), stack.n
    A = np.full((n1, n2, n), np.nan)
    T = np.full((n1, n2, 3), np.nan)
    TE = np.full((n1, n2, 2), np.nan)
    LE = np.full((n1, n2, 2), np.nan)
    EN = np.full((n1, n2), np.nan)
    ST = np.zeros((n1, n2), bool)
    OK = np.zeros((n1, n2), bool)
    FE = np.zeros((n1, n2), bool)
    IC = np.zeros((n1, n2), bool)
    MC = np.full((n1, n2), np.nan)
    snaps = 0
    tension = control_mode(mode).name == "tension"
    for i in range(n1):
        for j in range(n2):
            cmd = (float(g1[i]), float(g2[j]))
            eq = equilibrium(stack, tensions=cmd if tension else None,
                             lengths=None if tension else cmd, tip_force=tip_force,
                             tip_moment=tip_moment, cables=cables)
            snaps += len(eq.snaps)
            if not eq.success:
                continue
            A[i, j], T[i, j], TE[i, j], LE[i, j] = eq.alphas, eq.tip, eq.tensions, eq.lengths
            EN[i, j], ST[i, j], OK[i, j] = eq.energy, eq.stable, True
            FE[i, j], IC[i, j], MC[i, j] = eq.feasible, bool(eq.contacts), eq.min_clearance
        if callback is not None:
            callback(i + 1, n1)
    R = curvature(stack, np.where(np.isfinite(A), A, 0.0)).radius
    R = np.where(OK, R, np.nan)
    load = load_vector(tip_force, tip_moment)
    return Workspace(control_mode(mode).name, (g1, g2), A, T, TE, LE, EN, ST & OK & FE, OK, R,
                     snaps, (float(load[0]), float(load[1])), float(load[2]), FE, IC, MC)
