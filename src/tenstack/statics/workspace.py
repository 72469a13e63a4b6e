"""The workspace: tip poses at the tracked stable equilibria over a command grid.

Every grid point is reached quasi-statically, as the mechanism would be
driven: command 1 is ramped from rest with command 2 at its slack end, then
every row i drives command 2 from its slack end to its other end. The slack
end of an axis is the value that pulls least (:meth:`ControlMode.pull`): the
lowest tension, the longest cable. Driven from there a row starts where the
cables are slack or little loaded; in length control it starts at lengths
that can be reached (lengths that cannot be reached have no quasi-static path
through them) and reels cable 2 in until it stalls, if it does. A row stops at
its first failure (a stall, no equilibrium): the mechanism does not jump on
to a far branch. A row whose start the first column did not reach is driven
from rest.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.control import ControlMode, Mode, control_mode
from tenstack.statics.friction_workspace import loading_workspace
from tenstack.statics.model import FloatArray, StackModel, evaluate, load_vector, model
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
    lengths by ``mode``), sampled on ``shape`` points each; the arrays are
    indexed by those samples whatever order they are driven in (module docstring).
    ``cables`` with eyelet friction: every grid point reached by loading from
    rest instead (:mod:`tenstack.statics.friction_workspace`).
    """
    n1, n2 = int(shape[0]), int(shape[1])
    if n1 < 1 or n2 < 1:
        raise ValueError(f"grid shape must be positive, got {shape!r}")
    lo1, hi1 = (float(v) for v in np.asarray(first, float).reshape(2))
    lo2, hi2 = (float(v) for v in np.asarray(second, float).reshape(2))
    g1, g2 = np.linspace(lo1, hi1, n1), np.linspace(lo2, hi2, n2)
    if cables is not None and not cables.frictionless:
        return loading_workspace(stack, mode, g1, g2, tip_force, tip_moment, cables, callback)
    m = model(stack)
    control = control_mode(mode)
    o1, o2 = drive_order(control, m, g1), drive_order(control, m, g2)
    col = trajectory(stack, np.stack([g1[o1], np.full(n1, g2[o2[0]])], axis=1), mode,
                     tip_force, tip_moment, resume=False)
    w = Workspace.unfilled(control.name, (g1, g2), m.n, load_vector(tip_force, tip_moment))
    snaps = len(col.snaps)
    for k, i in enumerate(o1):
        cmds = np.stack([np.full(n2, g1[i]), g2[o2]], axis=1)
        start = _row_start(m, col, k, control) if col.ok[k] else None
        row = trajectory(stack, cmds, mode, tip_force, tip_moment, start=start, resume=False)
        w.alphas[i, o2], w.tips[i, o2] = row.alphas, row.tips
        w.tensions[i, o2], w.lengths[i, o2] = row.tensions, row.lengths
        w.energy[i, o2], w.stable[i, o2], w.ok[i, o2] = row.energy, row.stable, row.ok
        w.radius[i, o2], w.feasible[i, o2] = row.radius, row.feasible
        w.in_contact[i, o2], w.min_clearance[i, o2] = row.in_contact, row.min_clearance
        snaps += len(row.snaps)
        if callback is not None:
            callback(k + 1, n1)
    return w.filled(snaps)


def drive_order(control: ControlMode, m: StackModel, values: FloatArray) -> NDArray[np.intp]:
    """The indices of ``values`` in the order they are driven: from the slack end
    (the value that pulls least at home, :meth:`ControlMode.pull`), ties as given."""
    ev = evaluate(m, np.zeros(m.n), np.zeros(2), np.zeros(3))
    pull = np.array([float(control.pull(ev, np.array([v, v]))[0]) for v in values])
    return np.asarray(np.argsort(pull, kind="stable"))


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
                       multipliers=col.multipliers[i])
