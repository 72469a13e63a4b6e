"""The workspace: tip poses at the tracked stable equilibria over a command grid."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.control import ControlMode, Mode, control_mode
from tenstack.statics.model import StackModel, load_vector, model
from tenstack.statics.results import Equilibrium, Trajectory, Workspace
from tenstack.statics.trajectory import trajectory


def workspace(stack: Stack, mode: Mode = "tension",
              first: ArrayLike = (0.0, 1.0), second: ArrayLike = (0.0, 1.0),
              shape: tuple[int, int] = (100, 100), tip_force: ArrayLike = (0.0, 0.0),
              tip_moment: float = 0.0,
              callback: Callable[[int, int], None] | None = None,
              cables: Cables | None = None) -> Workspace:
    """Tip positions/orientations at stable equilibria over a command grid.

    ``first``/``second``: (low, high) of the left/right command (tensions or
    lengths by ``mode``), sampled on ``shape`` points each. ``cables`` with
    eyelet friction: every grid point reached along that monotone (loading)
    path, the eyelet states carried from the first column into each row.
    """
    n1, n2 = int(shape[0]), int(shape[1])
    if n1 < 1 or n2 < 1:
        raise ValueError(f"grid shape must be positive, got {shape!r}")
    lo1, hi1 = (float(v) for v in np.asarray(first, float).reshape(2))
    lo2, hi2 = (float(v) for v in np.asarray(second, float).reshape(2))
    g1, g2 = np.linspace(lo1, hi1, n1), np.linspace(lo2, hi2, n2)
    m = model(stack)
    control = control_mode(mode)
    col = trajectory(stack, np.stack([g1, np.full(n1, g2[0])], axis=1), mode,
                     tip_force, tip_moment, cables=cables)
    A = np.full((n1, n2, m.n), np.nan)
    T = np.full((n1, n2, 3), np.nan)
    TE = np.full((n1, n2, 2), np.nan)
    LE = np.full((n1, n2, 2), np.nan)
    EN = np.full((n1, n2), np.nan)
    ST = np.zeros((n1, n2), bool)
    OK = np.zeros((n1, n2), bool)
    FE = np.zeros((n1, n2), bool)
    IC = np.zeros((n1, n2), bool)
    MC = np.full((n1, n2), np.nan)
    R = np.full((n1, n2), np.nan)
    snaps = len(col.snaps)
    for i in range(n1):
        cmds = np.stack([np.full(n2, g1[i]), g2], axis=1)
        if col.ok[i]:
            start = _row_start(m, col, i, control)
            row = trajectory(stack, cmds, mode, tip_force, tip_moment, start=start,
                             cables=cables)
        else:
            row = trajectory(stack, cmds, mode, tip_force, tip_moment, cables=cables)
        A[i], T[i], TE[i], LE[i], EN[i] = row.alphas, row.tips, row.tensions, row.lengths, \
            row.energy
        ST[i], OK[i], R[i] = row.stable, row.ok, row.radius
        FE[i], IC[i], MC[i] = row.feasible, row.in_contact, row.min_clearance
        snaps += len(row.snaps)
        if callback is not None:
            callback(i + 1, n1)
    load = load_vector(tip_force, tip_moment)
    return Workspace(control.name, (g1, g2), A, T, TE, LE, EN, ST & OK & FE, OK, R, snaps,
                     (float(load[0]), float(load[1])), float(load[2]), FE, IC, MC)


def _row_start(m: StackModel, col: Trajectory, i: int, control: ControlMode) -> Equilibrium:
    """Row i's start: the equilibrium the first column reached at its command."""
    a = col.alphas[i]
    lam = col.tensions[i]
    return Equilibrium(alphas=a, tensions=lam, lengths=col.lengths[i], tip=col.tips[i],
                       energy=float(col.energy[i]), potential=float("nan"),
                       stable=bool(col.stable[i]), success=True, reason="", mode=control.name,
                       tip_force=col.tip_force, tip_moment=col.tip_moment,
                       commanded=control.commanded(col.commands[i]),
                       active=control.taut(lam), beyond_singularity=tuple(np.abs(a) > m.alpha_sing),
                       feasible=bool(col.feasible[i]), constraints=col.constraints[i],
                       multipliers=col.multipliers[i],
                       friction=col.friction[i] if col.friction else None)
