"""A followed path through eyelets with friction: steps across a stick (the dead band).

Where a cable's command turns back on a path (a tension lowered after it was
raised) its eyelets stick: a finite change of the command moves nothing until
the tension ratio leaves the friction cone and the cable slips the other way
(paper's model with the capstan law, :mod:`tenstack.statics.eyelets`). The
continuation map of :class:`~tenstack.statics.inverse.FromState` is flat across
that dead band, so Newton started on one side cannot see the other. A step of
:func:`~tenstack.statics.follow.follow_path` with friction therefore first asks
where the step would end with every eyelet slipping one way per cable
(:class:`SlipMap`: a slipping eyelet keeps the capstan ratio whatever the path,
so that equilibrium is a function of the command alone, smooth, its Jacobian
exact), the directions of the row before first; a command found there is kept
only if the drive itself -- the continuation from the row before, its eyelet
history carried -- lands on the target (:func:`slip_fit`). Tension control.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from tenstack.statics.equilibria import finish, state_of
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT
from tenstack.statics.friction import FrictionControl, at_pose
from tenstack.statics.inverse import Fit, FromState, Outcome, Problem, Target, solve_commands
from tenstack.statics.model import FloatArray
from tenstack.statics.results import Equilibrium

#: Newton iterations (and evaluations) of one fit on a :class:`SlipMap`.
SLIP_ITERATIONS = 12


class SlipMap:
    """u -> the friction equilibrium with every eyelet of cable j slipping ``signs[j]``
    (:data:`~tenstack.statics.eyelets.SLIP_IN` or ``SLIP_OUT``), solved from the pose
    of ``start`` (no path: slipping eyelets hold no memory)."""

    def __init__(self, problem: Problem, start: Equilibrium, signs: tuple[int, int]) -> None:
        self.problem = problem
        self.start = start
        self.signs = signs

    def __call__(self, u: FloatArray) -> Outcome:
        p, m = self.problem, self.problem.m
        control = p.driven
        assert isinstance(control, FrictionControl)
        cmd = p.command(u)
        sign = np.repeat(np.array(self.signs, np.int64)[:, None], m.n, axis=1)
        try:
            fs = at_pose(m, control.ey, state_of(m, self.start), np.zeros((2, m.n), bool),
                         sign, sign[:, 0].copy(), cmd, False)
        except ValueError as exc:
            return Outcome(None, (), str(exc))
        return Outcome(finish(control, m, fs, cmd))

    def anchored(self, eq: Equilibrium, u: FloatArray) -> SlipMap:
        return self


def slip_fit(problem: Problem, eq: Equilibrium, u: FloatArray, target: Target,
             lo: Sequence[float], hi: Sequence[float], tol: float) -> Fit | None:
    """The command whose drive from ``eq`` (command ``u``) lands within ``tol`` of
    ``target``, found on the slip maps (module doc), or None."""
    if problem.mode != "tension" or eq.friction is None:
        return None
    now = tuple(SLIP_OUT if s[0] == "slip-out" else SLIP_IN for s in eq.friction.states)
    options = sorted(itertools.product((SLIP_IN, SLIP_OUT), repeat=2),
                     key=lambda s: (s != now, s))
    drive = FromState(problem, eq, u)
    for signs in options:
        slip = SlipMap(problem, eq, (int(signs[0]), int(signs[1])))
        fit = solve_commands(problem, slip, target, u, lo, hi, goal=1e-2 * tol,
                             iterations=SLIP_ITERATIONS, evaluations=SLIP_ITERATIONS)
        if fit.equilibrium is None or fit.error > tol or not fit.equilibrium.stable:
            continue
        out = drive(fit.u)
        if out.equilibrium is None:
            continue
        r = target.residual(out.equilibrium.tip)
        err = float(np.linalg.norm(r))
        if err <= tol:
            return Fit(fit.u, out.equilibrium, r, err, fit.evaluations + 1, out.events)
    return None
