"""The Jacobian of the inverse problems' forward maps with eyelet friction.

:func:`~tenstack.statics.inverse.tip_jacobian` gives d(x, y, theta)/du at an
equilibrium; with eyelet friction it is :func:`friction_jacobian`: the tangent
of the friction equilibrium with its eyelet states held
(:func:`~tenstack.statics.eyelets.friction_tangent`) -- on the from-rest
loading map (tension control) with the lengths the sticking eyelets hold
moving with the command (:func:`held_rates`).

A sticking eyelet e keeps the length of cable beyond it, l_e = sum_{k >= e}
rho_k, at the value l_e^ref it had where it stuck on the path. On the loading
map from rest the path is the straight ramp c(s) = s u, 0 <= s <= 1, so
l_e^ref depends on u; the tangent with l_e^ref held misses that term (on the
three-segment test head at mu = 0.1 by about a quarter of the largest entry).
:func:`held_rates` differentiates it through the stick event, by the implicit
function theorem on the event condition: the eyelet stuck at s* where the
cable stopped sliding through it, d l_e/ds (s*) = 0, so in
d l_e^ref/du = dl_e/dalpha (d alpha/du|_s + d alpha/ds ds*/du) the second
term vanishes and d l_e^ref/du_j is dl_e/dalpha times the tangent at the
event for the command s* e_j, with the eyelet still slipping and the
references of the eyelets stuck before it moving at their own rates (the
events are walked in order from rest; an eyelet that slips again drops its
reference). The final tangent then moves every held reference at its rate
(the ``refs`` of :func:`~tenstack.statics.eyelets.friction_tangent`). The
tests check it by central differences of the map where one and two eyelets
stick at the end.

Where the walk does not apply the held-state tangent remains, a model of
the map, not its derivative (the fits of
:func:`~tenstack.statics.inverse.solve_commands` accept only steps that reduce
the residual measured on the map itself): length control (its loading path
pays the lengthening cables out first, not one straight ramp), compliant
cables (the held length is a material one, :func:`~tenstack.statics.capstan.material`),
contacts at the end, and histories with an event the walk does not rebuild
(an eyelet that sticks straight from slack). The event's located command
(found by halving the continuation's step) stands for s*; the error this
leaves is second order in the location's error, as d l_e/ds vanishes there.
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
from tenstack.statics.eyelets import (
    SLIP_IN,
    SLIP_OUT,
    EyeletEvent,
    FrictionState,
    friction_tangent,
)
from tenstack.statics.friction import FrictionControl, at_pose
from tenstack.statics.model import FloatArray, evaluate, joint_angles, load_vector
from tenstack.statics.results import Equilibrium
from tenstack.statics.solvers import State

if TYPE_CHECKING:
    from tenstack.statics.inverse import Problem


def friction_jacobian(problem: Problem, eq: Equilibrium, u: FloatArray,
                      from_rest: bool = False) -> FloatArray:
    """d(x, y, theta)/du (3, 2) with eyelet friction: the tangent of the friction
    equilibrium ``eq`` (its eyelet states, read back from its report, held) for a unit
    change of each cable (:func:`~tenstack.statics.eyelets.friction_tangent`).

    It is the exact derivative of :class:`FromState` (a continuation keeps the
    states), and of the from-rest loading map (:class:`FromRest`, ``from_rest``)
    wherever no eyelet of ``eq`` sticks: a slipping eyelet holds the capstan
    ratio whatever the path was, so the equilibrium is a function of the final
    command alone. A sticking eyelet holds the length it had where it stuck on
    the path, which moves with the command: on the loading map in tension
    control that motion is differentiated through the stick event
    (:func:`held_rates`, module doc), elsewhere the held-state tangent is a
    model of the map (module doc). A slack cable's column is the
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
    refs = held_rates(problem, eq, at) if from_rest and isinstance(st, FrictionState) \
        else None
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
            dalpha = _loading_tangent(control, st, j, cmd, moved,
                                      None if refs is None else refs[:, j])
        elif refs is not None:
            assert isinstance(st, FrictionState)
            dalpha = friction_tangent(st, cmd, refs[:, j])
        else:
            dalpha = control.tangent(m, st, cmd, at)
        moves[j] = dalpha
        jac[:, j] = st.ev.jac @ dalpha
    return jac


def _loading_tangent(control: ControlMode, st: FrictionState, j: int, du: Command,
                     moved: FloatArray | None, refs: FloatArray | None = None) -> FloatArray:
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
        dalpha = friction_tangent(fs, du, refs)
        if moved is not None:
            break
        rate = beyond(st.ev.drho * dalpha)[j]
        want = np.where(rate > 0, SLIP_OUT, SLIP_IN)
        if np.array_equal(want, sign[j]):
            break
        sign = sign.copy()
        sign[j] = want
    return dalpha


def held_rates(problem: Problem, eq: Equilibrium, at: Command) -> FloatArray | None:
    """d l_e^ref / du (k, 2): how the length each sticking eyelet of ``eq`` holds moves
    with the command ``at`` of the from-rest loading map (tension control), rows in the
    order of ``np.nonzero(held)``; None where the history is not one this follows
    (module doc).

    The loading path is the straight ramp c(s) = s u from rest. An eyelet that slipped
    sticks at s* where the cable stops sliding through it: the rate of the length
    beyond it along the ramp, d l_e/ds, is zero there (the event condition). It holds
    l_e^ref = l_e(alpha(s*, u)), so by the implicit function theorem on the event
    condition dl_e^ref/du = dl_e/dalpha (d alpha/du at fixed s + d alpha/ds ds*/du),
    and the second term is (dl_e/ds) ds*/du = 0: the event's location drops out and
    dl_e^ref/du_j = dl_e/dalpha . d alpha/du_j at s*, the tangent there (with the
    eyelet still slipping, the earlier sticking ones' references moving as found
    before) for the command s* e_j. The events are walked in order."""
    m, control = problem.m, problem.driven
    report = eq.friction
    if (problem.mode != "tension" or report is None or eq.constraints
            or not isinstance(control, FrictionControl) or control.ey.compliance):
        return None
    u = np.asarray(at.cables, dtype=float)
    k = int(np.argmax(np.abs(u)))
    if u[k] <= 0:
        return None
    n = m.n
    names = np.full((2, n), "slack", dtype=object)
    rates: dict[tuple[int, int], FloatArray] = {}
    idx = np.arange(n)
    for ev in report.events:
        j, e = (0 if ev.cable == "left" else 1), int(ev.eyelet)
        if ev.before != names[j, e]:
            return None  # not the history this walk rebuilds
        if ev.after == "stick":
            if ev.before not in ("slip-in", "slip-out"):
                return None
            s_star = float(ev.command[k]) / float(u[k])
            here = _event_state(problem, ev, names)
            if here is None:
                return None
            hj, he = np.nonzero(here.held)
            rate = np.zeros(2)
            for c in (0, 1):
                du = np.zeros(2)
                du[c] = s_star
                prior = np.array([rates[(int(a), int(b))][c] for a, b in zip(hj, he,
                                                                          strict=True)])
                dalpha = friction_tangent(here, Command(du, np.zeros(2), 0.0), prior)
                rate[c] = float(here.ev.drho[j] @ (dalpha * (idx >= e)))
            rates[(j, e)] = rate
        else:
            rates.pop((j, e), None)
        names[j, e] = ev.after
    final = np.array(report.states)
    if not np.array_equal(names, final):
        return None
    hj, he = np.nonzero(final == "stick")
    if set(rates) != {(int(a), int(b)) for a, b in zip(hj, he, strict=True)}:
        return None
    return np.array([rates[(int(a), int(b))] for a, b in zip(hj, he, strict=True)]
                    ).reshape(-1, 2)


def _event_state(problem: Problem, ev: EyeletEvent, names: np.ndarray
                 ) -> FrictionState | None:
    """The friction state at eyelet event ``ev`` with the states before it (``names``)."""
    m, control = problem.m, problem.driven
    assert isinstance(control, FrictionControl)
    c = np.asarray(ev.command, dtype=float)
    cmd = Command(c[:2].copy(), c[2:4].copy(), float(c[4]))
    a = joint_angles(m, ev.alphas)
    st = State(a, np.zeros(2), (), evaluate(m, a, np.zeros(2), load_vector(c[2:4], c[4])))
    sign = np.where(names == "slip-out", SLIP_OUT, SLIP_IN)
    try:
        return at_pose(m, control.ey, st, names == "stick", sign, sign[:, 0].copy(), cmd,
                       False)
    except ValueError:
        return None
