"""The Jacobian of the inverse problems' forward maps with eyelet friction.

:func:`~tenstack.statics.inverse.tip_jacobian` gives d(x, y, theta)/du at an
equilibrium; with eyelet friction it is :func:`friction_jacobian`: the tangent
of the friction equilibrium with its eyelet states held
(:func:`~tenstack.statics.friction_rates.friction_tangent`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from tenstack.statics.capstan import beyond, chain
from tenstack.statics.command import Command
from tenstack.statics.continuation import rest_pose
from tenstack.statics.control import ControlMode
from tenstack.statics.equilibria import state_of
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, FrictionState
from tenstack.statics.friction import FrictionControl
from tenstack.statics.friction_rates import friction_tangent
from tenstack.statics.model import FloatArray
from tenstack.statics.results import Equilibrium
from tenstack.statics.solvers import State

if TYPE_CHECKING:
    from tenstack.statics.inverse import Problem


def friction_jacobian(problem: Problem, eq: Equilibrium, u: FloatArray,
                      from_rest: bool = False) -> FloatArray:
    """d(x, y, theta)/du (3, 2) with eyelet friction: the tangent of the friction
    equilibrium ``eq`` (its eyelet states, read back from its report, held) for a unit
    change of each cable (:func:`~tenstack.statics.friction_rates.friction_tangent`).

    It is the exact derivative of :class:`FromState` (a continuation keeps the
    states), and of the from-rest loading map (:class:`FromRest`) wherever no
    eyelet of ``eq`` sticks: a slipping eyelet holds the capstan ratio whatever
    the path was, so the equilibrium is a function of the final command alone.
    A sticking eyelet holds the length it had where it stuck on the path, which
    moves with the command: there the held-state tangent is a model of the
    loading map, not its derivative (the fits accept only steps that reduce the
    residual measured on the map itself). A slack cable's column is the
    tangent of loading it (tension control), its eyelets slipping the way the
    cable moves through them: on the loading path from rest (``from_rest``) the
    way the length beyond each moved from rest to ``eq`` (the ramp pulls it
    with the other cable), in a continuation the way the other cable's tangent
    draws it (its own pull is small at first; with both slack, the way its own
    tangent moves it); in length control zero (a slack cable's length moves
    nothing). These columns are one-sided: which way a slack cable's eyelets
    slip depends on the step, so there the model is one piece of the map.
    """
    m, control = problem.m, problem.driven
    at = problem.command(np.array(u, dtype=float))
    st = control.resume(m, state_of(m, eq), eq.friction, at)
    jac = np.zeros((3, 2))
    slack = [isinstance(st, FrictionState) and problem.mode == "tension" and bool(st.slack[j])
             for j in (0, 1)]
    moves: dict[int, FloatArray] = {}
    for j in sorted((0, 1), key=lambda i: slack[i]):  # a taut cable's column first
        du = np.zeros(2)
        du[j] = 1.0
        cmd = Command(du, np.zeros(2), 0.0)
        if slack[j]:
            assert isinstance(st, FrictionState)
            moved = None
            if from_rest:
                rest = rest_pose(control, m, at)
                if isinstance(rest, State):
                    moved = beyond(st.ev.rho)[j] - beyond(rest.ev.rho)[j]
            elif 1 - j in moves:
                # in a continuation the other cable drives the stack: the slack cable,
                # pulled with it, slides the way that motion draws it
                moved = beyond(st.ev.drho * moves[1 - j])[j]
            dalpha = _loading_tangent(control, st, j, cmd, moved)
        else:
            dalpha = control.tangent(m, st, cmd, at)
        moves[j] = dalpha
        jac[:, j] = st.ev.jac @ dalpha
    return jac


def _loading_tangent(control: ControlMode, st: FrictionState, j: int, du: Command,
                     moved: FloatArray | None) -> FloatArray:
    """The tangent of pulling slack cable ``j`` (tension control): each of its eyelets
    slips the way the cable moves through it (in where the length beyond it shortens,
    out where it grows: :func:`~tenstack.statics.return_mapping.settle`'s rule for a
    cable loaded from slack): by ``moved`` (the change of the lengths beyond since
    rest) when given, else by the tangent's own rates, iterated to a consistent set."""
    assert isinstance(control, FrictionControl)
    sign = st.sign.copy()
    sign[j] = SLIP_IN if moved is None else np.where(moved > 0, SLIP_OUT, SLIP_IN)
    slack = st.slack.copy()
    slack[j] = False
    dalpha = np.zeros(st.a.shape[0])
    for _ in range(st.a.shape[0] + 1):
        fs = replace(st, sign=sign, slack=slack,
                     chain=chain(control.ey, st.a, st.held, sign, np.zeros(2), st.pieces, slack))
        dalpha = friction_tangent(fs, du)
        if moved is not None:
            break
        rate = beyond(st.ev.drho * dalpha)[j]
        want = np.where(rate > 0, SLIP_OUT, SLIP_IN)
        if np.array_equal(want, sign[j]):
            break
        sign = sign.copy()
        sign[j] = want
    return dalpha
