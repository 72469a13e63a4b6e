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
    w = Workspace.unfilled(control_mode(mode).name, (g1, g2), stack.n,
                           load_vector(tip_force, tip_moment))
    snaps = 0
    tension = control_mode(mode).name == "tension"
    for i in range(len(g1)):
        for j in range(len(g2)):
            cmd = (float(g1[i]), float(g2[j]))
            eq = equilibrium(stack, tensions=cmd if tension else None,
                             lengths=None if tension else cmd, tip_force=tip_force,
                             tip_moment=tip_moment, cables=cables)
            snaps += len(eq.snaps)
            if not eq.success:
                continue
            w.alphas[i, j], w.tips[i, j] = eq.alphas, eq.tip
            w.tensions[i, j], w.lengths[i, j] = eq.tensions, eq.lengths
            w.energy[i, j], w.stable[i, j], w.ok[i, j] = eq.energy, eq.stable, True
            w.feasible[i, j], w.in_contact[i, j] = eq.feasible, bool(eq.contacts)
            w.min_clearance[i, j] = eq.min_clearance
        if callback is not None:
            callback(i + 1, len(g1))
    R = curvature(stack, np.where(np.isfinite(w.alphas), w.alphas, 0.0)).radius
    w.radius[...] = np.where(w.ok, R, np.nan)
    return w.filled(snaps)
