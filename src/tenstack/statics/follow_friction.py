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

Inside the dead band the tip does not say the command: while a cable's base
eyelet sticks, its whole length is held and every actuator tension u_j with
the base ratio T_0 / u_j inside the cone [e^(-mu phi), e^(mu phi)] gives the
same equilibrium (its Jacobian column is zero). A fit returns some point of
the band -- the slip map's answer is its edge, where the eyelet is about to
slip -- but the next step depends on where: from the edge any move of the
command the wrong way slips the base at once, and a path that needs the other
event first is out of reach. :func:`centre_band` moves the command to the
band's centre u_j = T_0 cosh(mu phi), equally far (in the command) from both
slip events: the state alone fixes it (not the fit's iterates), and the next
step can move the cable either way by the most before its base slips.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np

from tenstack.statics.equilibria import finish, state_of
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT
from tenstack.statics.friction import FrictionControl, at_pose
from tenstack.statics.friction_band import band, dead_bands
from tenstack.statics.inverse import Fit, FromState, Outcome, Problem, Target, solve_commands
from tenstack.statics.model import FloatArray
from tenstack.statics.results import Equilibrium

#: Newton iterations (and evaluations) of one fit on a :class:`SlipMap`.
SLIP_ITERATIONS = 12
#: Continuation steps of the drive that checks a slip map's answer (:func:`slip_fit`) at
#: most: a straight drive takes tens, hundreds with events; on issue 12's way back (row
#: 10) the first answer, the right cable near slack, crept for the continuation's 5000
#: steps (75 s of the follow's 99) to fail, and the step went on without it.
SLIP_DRIVE_ROUNDS = 1000
#: Drives tried by :func:`centre_band` (the centre, then halfway back to the fit's
#: command each time) before the fit's command is kept.
BAND_TRIALS = 3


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
    here = target.residual(eq.tip)
    if float(np.linalg.norm(here)) <= 1e-2 * tol:
        # the row's start is on the target already (a path point repeated while a
        # reversed cable sticks): the command stays; a slip map's answer would be the
        # far edge of the dead band, and the next step's predictor a command change
        # divided by a tip move of ~1e-13 (issue 12's way back)
        return Fit(np.array(u, dtype=float), eq, here, float(np.linalg.norm(here)), 0)
    now = tuple(SLIP_OUT if s[0] == "slip-out" else SLIP_IN for s in eq.friction.states)
    options = sorted(itertools.product((SLIP_IN, SLIP_OUT), repeat=2),
                     key=lambda s: (s != now, s))
    drive = FromState(problem, eq, u, SLIP_DRIVE_ROUNDS)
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


def centre_band(problem: Problem, eq: Equilibrium, u: FloatArray, fit: Fit, target: Target,
                lo: Sequence[float], hi: Sequence[float], tol: float) -> Fit:
    """``fit`` (a step's fit of the drive from ``eq``, command ``u``) with the command
    of every cable in a dead band at its end
    (:func:`~tenstack.statics.friction_band.dead_bands`) moved to the band's centre,
    T_0 cosh(mu phi) (module doc), where the drive from ``eq`` there lands
    within ``tol`` of ``target`` in the same eyelet states (else halfway back to the
    fit's command, :data:`BAND_TRIALS` drives at most); ``fit`` itself otherwise."""
    end = fit.equilibrium
    control = problem.driven
    if (end is None or end.friction is None or eq.friction is None or fit.error > tol
            or not isinstance(control, FrictionControl)):
        return fit
    rep = end.friction
    v = np.array(fit.u, dtype=float)
    for j in dead_bands(problem, end, fit.u, (u, eq.friction)):
        low, high = band(rep, float(control.ey.mu[j, 0]), j)
        v[j] = min(max(0.5 * (low + high), lo[j]), hi[j])
    drive = FromState(problem, eq, u)
    for k in range(BAND_TRIALS):
        if float(np.abs(v - fit.u).max()) <= 1e-12 * max(1.0, float(np.abs(fit.u).max())):
            break
        out = drive(v)
        if out.equilibrium is not None and out.equilibrium.friction is not None \
                and out.equilibrium.friction.states == rep.states:
            r = target.residual(out.equilibrium.tip)
            err = float(np.linalg.norm(r))
            if err <= tol:
                return Fit(v, out.equilibrium, r, err, fit.evaluations + k + 1, out.events)
        v = 0.5 * (v + fit.u)
    return fit
