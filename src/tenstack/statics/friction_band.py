"""The dead band of a cable whose base eyelet sticks, and the one-sided model across it.

While the base eyelet of cable j sticks, the whole length of the cable is held
and its actuator tension u_j acts only on the piece before that eyelet (on the
base): every u_j with the base ratio T_0 / u_j inside the cone
[e^(-mu phi), e^(mu phi)] (capstan law, :mod:`tenstack.statics.capstan`) gives the
same equilibrium, so the drive map's column for u_j is zero there. The band's
edges (:func:`band`) are u_j = T_0 e^(-mu phi), where the base starts slipping
out, and T_0 e^(mu phi), where it slips in.

A fit whose target needs that cable to move cannot see the way out of the band
with a zero column. :func:`band_models` gives the model of the map beyond it:
the command moved to the band's edge (the tip stays), and the Jacobian of the
state there with the base eyelet slipping the way that edge lets it
(:func:`~tenstack.statics.friction_rates.friction_tangent`, the references the
other sticking eyelets hold moving at
:func:`~tenstack.statics.friction_jacobian.held_rates`): one-sided, as a slack
cable's loading column is (:func:`~tenstack.statics.friction_jacobian.friction_jacobian`),
a model the fits of :func:`~tenstack.statics.inverse.solve_commands` test on the
map itself. Tension control.
"""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING

import numpy as np

from tenstack.statics.command import Command
from tenstack.statics.equilibria import state_of
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, EyeletReport, FrictionState
from tenstack.statics.friction import FrictionControl, at_pose
from tenstack.statics.friction_jacobian import Start, held_rates, set_off
from tenstack.statics.friction_rates import friction_tangent
from tenstack.statics.model import FloatArray
from tenstack.statics.results import Equilibrium

if TYPE_CHECKING:
    from tenstack.statics.inverse import Problem, Target


def band(report: EyeletReport, mu: float, j: int) -> tuple[float, float]:
    """The dead band (low, high) of cable ``j``'s command while its base eyelet (friction
    coefficient ``mu``) sticks: T_0 e^(-mu phi), T_0 e^(mu phi) (module doc)."""
    t0, half = float(report.pieces[j, 0]), mu * float(report.wrap[j, 0])
    return t0 * math.exp(-half), t0 * math.exp(half)


def dead_bands(problem: Problem, eq: Equilibrium, u: FloatArray, start: Start | None
               ) -> list[int]:
    """The cables in a dead band at ``eq`` (command ``u``) of the drive from ``start``
    (tension control; else none): the base eyelet sticks, held since the drive's start
    or stuck where the cable stopped sliding through it. Not one whose stick another
    eyelet's slip set off on the way (a cascade,
    :func:`~tenstack.statics.friction_jacobian.set_off`): the length it holds moves with
    s*, which moves with the command, and its column is not zero."""
    if problem.mode != "tension" or eq.friction is None or start is None:
        return []
    stuck = [j for j in (0, 1) if eq.friction.states[j][0] == "stick"]
    cascade = set_off(eq.friction, u, start) if stuck else set()
    return [j for j in stuck if (j, 0) not in cascade]


def band_models(problem: Problem, eq: Equilibrium, u: FloatArray, start: Start | None
                ) -> list[tuple[list[int], tuple[int, ...], FloatArray, FloatArray]]:
    """For every way out of the dead bands at ``eq`` (command ``u``; ``start`` the drive's,
    as for :func:`~tenstack.statics.friction_jacobian.held_rates`): the cables in a dead
    band (:func:`dead_bands`, in order), the slip sign of each one's base, the command
    at those edges and the
    model's d(x, y, theta)/du (3, 2) there (module doc). Empty where no cable is in a
    dead band; a way whose state at the edges is not found is left out."""
    control, m = problem.driven, problem.m
    stuck = dead_bands(problem, eq, u, start)
    if not stuck or not isinstance(control, FrictionControl) or eq.friction is None:
        return []
    report = eq.friction
    at = problem.command(np.array(u, dtype=float))
    st = control.resume(m, state_of(m, eq), report, at)
    if not isinstance(st, FrictionState):
        return []
    refs = held_rates(problem, eq, at, start)
    hj, he = np.nonzero(st.held)
    out = []
    for signs in itertools.product((SLIP_IN, SLIP_OUT), repeat=len(stuck)):
        base = np.array(u, dtype=float)
        held, sign = st.held.copy(), st.sign.copy()
        for j, sd in zip(stuck, signs, strict=True):
            low, high = band(report, float(control.ey.mu[j, 0]), j)
            base[j] = high if sd == SLIP_IN else low
            held[j, 0], sign[j, 0] = False, sd
        keep = np.array([bool(held[a, b]) for a, b in zip(hj, he, strict=True)], bool)
        try:
            fs = at_pose(m, control.ey, state_of(m, eq), held, sign, sign[:, 0].copy(),
                         problem.command(base), False, report.pieces, report.events)
        except ValueError:
            continue
        jac = np.zeros((3, 2))
        for c in (0, 1):
            du = np.zeros(2)
            du[c] = 1.0
            r = None if refs is None else refs[keep, c]
            jac[:, c] = fs.ev.jac @ friction_tangent(fs, Command(du, np.zeros(2), 0.0), r)
        out.append((stuck, tuple(int(s) for s in signs), base, jac))
    return out


def across_band(problem: Problem, eq: Equilibrium, u: FloatArray, start: Start | None,
                target: Target, r: FloatArray) -> tuple[FloatArray, FloatArray] | None:
    """The model (residual rows of the Jacobian, command to step from) of a fit's step
    out of the dead bands at ``eq`` (:func:`band_models`; ``r`` the residual there): of
    the ways out whose Gauss-Newton step leaves each band the way its column slips (up
    past the edge where the base slips in, down where it slips out), the shortest; None
    where there is none."""
    best: tuple[float, FloatArray, FloatArray] | None = None
    for stuck, signs, at, jac in band_models(problem, eq, u, start):
        rows = target.rows(jac)
        step = np.linalg.lstsq(rows, -r, rcond=None)[0]
        moves = [float(step[j]) * sd for j, sd in zip(stuck, signs, strict=True)]
        size = float(np.abs(at + step - u).max())
        if all(mv >= 0.0 for mv in moves) and np.all(np.isfinite(step)) and (
                best is None or size < best[0]):
            best = (size, rows, at)
    return None if best is None else (best[1], best[2])


def event_order(start: EyeletReport, end: EyeletReport) -> tuple[tuple[str, int, str, str], ...]:
    """The branch of a drive from the equilibrium of report ``start`` that ends at
    ``end``: the order of its eyelet events since the start (cable, eyelet, before,
    after).

    The drive map is continuous but only piecewise smooth in u: it kinks where the
    order of the events on the straight drive changes, and each order is a smooth
    piece with its own Jacobian. A fit keeps to the piece of its first command (the
    predictor's) while a step there descends
    (:func:`~tenstack.statics.inverse.solve_commands`): a step into another piece that
    happens to lower |r| leads to that piece's nearest point, not to the target the
    first piece reaches (issue 12's unloading path: from the edge of the right base's
    dead band, or hopping to the left slipping on with the right base stuck). Tension
    control: in length control a winch holds each taut cable's base, and its paths are
    followed as before."""
    return tuple((ev.cable, int(ev.eyelet), ev.before, ev.after)
                 for ev in end.events[len(start.events):])
