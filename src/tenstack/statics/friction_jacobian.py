"""The Jacobian of the inverse problems' forward maps with eyelet friction.

:func:`~tenstack.statics.inverse.tip_jacobian` gives d(x, y, theta)/du at an
equilibrium; with eyelet friction it is :func:`friction_jacobian`: the tangent
of the friction equilibrium with its eyelet states held
(:func:`~tenstack.statics.friction_rates.friction_tangent`), the lengths the
sticking eyelets hold moving with the command as the stick events of the
drive make them move (:func:`held_rates`; tension control).

A sticking eyelet e keeps the length of cable beyond it, l_e = sum_{k >= e}
rho_k, at the value l_e^ref it had where it stuck. The forward maps drive the
command along a straight ramp c(s) = u0 + s (u - u0), 0 <= s <= 1: from rest
(u0 = 0, the loading map :class:`~tenstack.statics.inverse.FromRest`) or from
the last equilibrium of a path (:class:`~tenstack.statics.inverse.FromState`).
An eyelet that sticks on the ramp holds a length that depends on u; the
tangent with l_e^ref held misses that term (on the three-segment test head at
mu = 0.1 by about a quarter of the largest entry). :func:`held_rates`
differentiates it through the stick event, by the implicit function theorem on
the event condition: the eyelet stuck at s* where the cable stopped sliding
through it, d l_e/ds (s*) = 0, so in
d l_e^ref/du = dl_e/dalpha (d alpha/du|_s + d alpha/ds ds*/du) the second
term vanishes and d l_e^ref/du_j is dl_e/dalpha times the tangent at the
event for the command s* e_j, with the eyelet still slipping and the
references of the eyelets stuck before it moving at their own rates (the
events are walked in order; an eyelet that slips again drops its reference;
one stuck where the drive starts, s* = 0, or before it, holds a length u does
not move). A stick another eyelet's event set off at the same command (a
cascade: that eyelet's tension ratio reached its cone's bound and it slipped;
there the cable had not stopped sliding, d l_e/ds != 0) keeps the second term:
s* is fixed by the trigger's cone condition g = T_e' - e^(+-mu phi) T_(e'-1) = 0,
so ds*/du = -g_u/g_s (the implicit function theorem on g). The final tangent
then moves every held reference at its rate (the ``refs`` of
:func:`~tenstack.statics.friction_rates.friction_tangent`). The tests check it
by central differences of both maps where one and two eyelets stick at the end,
and after a cascade.

Where the walk does not apply the held-state tangent remains, a model of the
map, not its derivative (the fits of
:func:`~tenstack.statics.inverse.solve_commands` accept only steps that reduce
the residual measured on the map itself), and :func:`held_rates` says so by
returning None:

* an eyelet still stuck at the end whose stick a group of events at the same
  command set off without one eyelet leaving its cone there (no single trigger
  whose cone condition fixes s*); its rate is NaN and spreads to every later
  rate it enters;
* length control (its loading path pays the lengthening cables out first, not
  one straight ramp), compliant cables (the held length is a material one,
  :func:`~tenstack.statics.capstan.material`), contacts at the end, and
  histories with an event the walk does not rebuild (an eyelet that sticks
  straight from slack).

The event's located command (found by halving the continuation's step) stands
for s*; the error this leaves is second order in the location's error, as
d l_e/ds vanishes there.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, chain, wrap_rates
from tenstack.statics.command import Command
from tenstack.statics.continuation import rest_pose
from tenstack.statics.control import ControlMode
from tenstack.statics.equilibria import state_of
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, EyeletEvent, EyeletReport, FrictionState
from tenstack.statics.friction import FrictionControl, at_pose
from tenstack.statics.friction_rates import (
    cone_rate,
    friction_tangent,
    tangent_rates,
    tension_rates,
)
from tenstack.statics.model import FloatArray, evaluate, joint_angles, load_vector
from tenstack.statics.results import Equilibrium
from tenstack.statics.solvers import State

if TYPE_CHECKING:
    from tenstack.statics.inverse import Problem

#: A stick event at s* <= AT_START of the drive is where it starts: the length held is
#: the start's (no rate).
AT_START = 1e-9
#: The cable's sliding rate through an eyelet where it sticks, d l_e/ds, relative to
#: the rate of l_e with the commands: above this the event is not where the sliding
#: stops (another eyelet's event set it off) and :func:`held_rates` gives up. The ratio
#: bounds the relative error of the rate the dropped term (d l_e/ds) ds*/du could make;
#: a cascade's cable slides at a ratio of order one. Not 1e-5: the continuation finds a
#: stick from the rates at a step's start (the return mapping's trial states), so the
#: event is located at the first step starting past the stop, to that step's length,
#: and the cable still slides a little there (issue 12's way back, row 14: located at
#: s = 43/256 of the drive, ratio 1.05e-5; the held-state model used instead was
#: singular there and the follow's fit stalled 7.7e-6 off the point).
ENVELOPE_RTOL = 1e-3
#: Eyelet events of one drive located within this of each other in s (its fraction)
#: are one cascade: the continuation locates each event by its own halvings (the left
#: base's stick set off by the right base's slip on the unloading ramp of issue 12 was
#: located 3e-9 before it).
CASCADE_S = 1e-6
#: Where a straight drive starts: its command and the eyelet report there.
Start = tuple[FloatArray, "EyeletReport"]


def friction_jacobian(problem: Problem, eq: Equilibrium, u: FloatArray,
                      from_rest: bool = False, start: Start | None = None) -> FloatArray:
    """d(x, y, theta)/du (3, 2) with eyelet friction: the tangent of the friction
    equilibrium ``eq`` (its eyelet states, read back from its report, held) for a unit
    change of each cable (:func:`~tenstack.statics.friction_rates.friction_tangent`).

    ``from_rest``: the derivative of the from-rest loading map (:class:`FromRest`);
    ``start`` (u0 and the eyelet report there): of the drive from that
    equilibrium (:class:`FromState`); neither: the tangent with every held
    length fixed. Wherever no eyelet of ``eq`` sticks it is the map's
    derivative: a slipping eyelet holds the capstan ratio whatever the path
    was. A sticking eyelet holds the length it had where it stuck on the path,
    which moves with the command: in tension control that motion is
    differentiated through the stick events (:func:`held_rates`, module doc);
    where the walk does not apply, the held-state tangent is a model of the
    map (module doc). A slack cable's column is the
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
    refs = held_rates(problem, eq, at, None if from_rest else start) \
        if (from_rest or start is not None) and isinstance(st, FrictionState) else None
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


def held_rates(problem: Problem, eq: Equilibrium, at: Command, start: Start | None = None
               ) -> FloatArray | None:
    """d l_e^ref / du (k, 2): how the length each sticking eyelet of ``eq`` holds moves
    with the command ``at`` of the from-rest loading map (tension control), or of the
    straight drive from ``start`` (its command u0 and eyelet report: a continuation,
    :class:`~tenstack.statics.inverse.FromState`), rows in the order of
    ``np.nonzero(held)``; None where the history is not one this follows (module doc).

    The path is the straight ramp c(s) = u0 + s (u - u0), u0 = 0 from rest. The
    eyelets that stick at ``start`` keep references the drive does not move (rate
    0); only the events after it are walked. An eyelet that slipped
    sticks at s* where the cable stops sliding through it: the rate of the length
    beyond it along the ramp, d l_e/ds, is zero there (the event condition). It holds
    l_e^ref = l_e(alpha(s*, u)), so by the implicit function theorem on the event
    condition dl_e^ref/du = dl_e/dalpha (d alpha/du at fixed s + d alpha/ds ds*/du),
    and the second term is (dl_e/ds) ds*/du = 0: the event's location drops out and
    dl_e^ref/du_j = dl_e/dalpha . d alpha/du_j at s*, the tangent there (with the
    eyelet still slipping, the earlier sticking ones' references moving as found
    before) for the command s* e_j. A cascade (a stick set off by another eyelet
    slipping off its cone at the same s*) keeps the second term, ds*/du from that
    eyelet's cone condition (:func:`_stick_rate`). The events are walked in order."""
    m, control = problem.m, problem.driven
    report = eq.friction
    if (problem.mode != "tension" or report is None or eq.constraints
            or not isinstance(control, FrictionControl) or control.ey.compliance):
        return None
    n = m.n
    u0 = np.zeros(2) if start is None else np.asarray(start[0], dtype=float)
    known = () if start is None else start[1].events
    if report.events[:len(known)] != known:
        return None  # not a drive from ``start``
    names = np.full((2, n), "slack", dtype=object) if start is None else \
        np.array(start[1].states, dtype=object)
    rates: dict[tuple[int, int], FloatArray] = {
        (int(a), int(b)): np.zeros(2) for a, b in zip(*np.nonzero(names == "stick"),
                                                      strict=True)}
    d = np.asarray(at.cables, dtype=float) - u0
    k = int(np.argmax(np.abs(d)))
    if abs(float(d[k])) <= 1e-12 * max(1.0, float(np.abs(u0).max())) and \
            len(report.events) > len(known):
        return None
    drive = report.events[len(known):]
    # d c/ds along the drive (from rest the load is ramped with the cables)
    ramp = Command(d, at.force.copy() if start is None else np.zeros(2),
                   at.moment if start is None else 0.0)
    where = [(float(ev.command[k]) - float(u0[k])) / float(d[k]) for ev in drive]
    groups = _groups(where)
    before_group: tuple[np.ndarray, dict[tuple[int, int], FloatArray]] = (names, rates)
    for i, ev in enumerate(drive):
        j, e = (0 if ev.cable == "left" else 1), int(ev.eyelet)
        if ev.before != names[j, e]:
            return None  # not the history this walk rebuilds
        group = [drive[g] for g in groups[i]]
        if groups[i][0] == i:
            before_group = (names.copy(), dict(rates))  # the states where the group fires
        if ev.after == "stick":
            if ev.before not in ("slip-in", "slip-out"):
                return None
            s_star = where[i]
            if s_star <= AT_START:  # stuck where the drive starts: it holds the start's length
                rates[(j, e)] = np.zeros(2)
            else:
                # set off by another eyelet's event there (a cascade): s* is that
                # eyelet's, the one that left its cone; no such single trigger: no rate,
                # which matters only if it is still held where one is needed (NaN spreads)
                trigger = _trigger(group, ev) if len(group) > 1 else None
                if len(group) > 1 and trigger is None:
                    rate: FloatArray | None = np.full(2, np.nan)
                else:
                    rate = _stick_rate(problem, ev, *before_group, s_star, ramp, trigger) \
                        if trigger is not None else \
                        _stick_rate(problem, ev, names, rates, s_star, ramp)
                if rate is None:
                    return None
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
    out = np.array([rates[(int(a), int(b))] for a, b in zip(hj, he, strict=True)]
                   ).reshape(-1, 2)
    return out if np.all(np.isfinite(out)) else None


def set_off(report: EyeletReport, u: FloatArray, start: Start) -> set[tuple[int, int]]:
    """The eyelets (j, e) whose last stick on the straight drive from ``start`` to command
    ``u`` (eyelet report ``report`` at its end) another eyelet's slip off its cone set
    off at the same s* (a cascade, :func:`held_rates`)."""
    u0 = np.asarray(start[0], dtype=float)
    drive = report.events[len(start[1].events):]
    d = np.asarray(u, dtype=float)[:2] - u0
    k = int(np.argmax(np.abs(d)))
    if not drive or d[k] == 0.0:
        return set()
    groups = _groups([(float(ev.command[k]) - float(u0[k])) / float(d[k]) for ev in drive])
    last: dict[tuple[int, int], bool] = {}
    for i, ev in enumerate(drive):
        if ev.after == "stick":
            last[((0 if ev.cable == "left" else 1), int(ev.eyelet))] = \
                _trigger([drive[g] for g in groups[i]], ev) is not None
    return {key for key, cascade in last.items() if cascade}


def _groups(where: list[float]) -> list[range]:
    """Per event, the run of events (indices) located at the same s* of the drive to
    :data:`CASCADE_S` (``where``: the events' s*, in drive order): one cascade."""
    out: list[range] = []
    first = 0
    for i in range(1, len(where) + 1):
        if i == len(where) or where[i] - where[i - 1] > CASCADE_S:
            out.extend([range(first, i)] * (i - first))
            first = i
    return out


def _trigger(group: list[EyeletEvent], ev: EyeletEvent) -> tuple[int, int, int] | None:
    """The eyelet (j, e, side of its cone) whose slip set off the stick ``ev`` at the same
    command (the events of ``group``): the one event there of a sticking eyelet that
    slips, its ratio on the cone's bound (``side`` +1: the upper, slipping out), or
    None where there is not exactly one."""
    slips = [o for o in group if o is not ev and o.before == "stick"
             and o.after in ("slip-in", "slip-out")]
    if len(slips) != 1:
        return None
    o = slips[0]
    return (0 if o.cable == "left" else 1), int(o.eyelet), 1 if o.after == "slip-out" else -1


def _stick_rate(problem: Problem, ev: EyeletEvent, names: np.ndarray,
                rates: dict[tuple[int, int], FloatArray], s_star: float, ramp: Command,
                trigger: tuple[int, int, int] | None = None) -> FloatArray | None:
    """d l_e^ref/du (2,) of the eyelet that sticks at event ``ev`` (at s* of the drive
    whose command moves at ``ramp``), the states before it ``names`` and the rates of
    the references held there ``rates``: the tangent at the event for the command
    s* e_j (:func:`held_rates`); None where the state there is not found.

    ``trigger`` (j', e', side): a cascade, the stick set off by eyelet e' of cable j'
    leaving its cone there. s* is then fixed by that eyelet's cone condition g = T_e' -
    e^(side mu phi) T_(e'-1) = 0 (:func:`~tenstack.statics.friction_rates.cone_rate`),
    not by the cable stopping (d l_e/ds != 0), and the term the walk drops stays:
    by the implicit function theorem on g(alpha(s, u), s, u) = 0, ds*/du = -g_u / g_s,
    and d l_e^ref/du = dl_e/dalpha (d alpha/du|_s + d alpha/ds ds*/du). Without a
    trigger, NaN where d l_e/ds is not zero (the step does not apply)."""
    here = _event_state(problem, ev, names)
    if here is None:
        return None
    j, e = (0 if ev.cable == "left" else 1), int(ev.eyelet)
    n = here.a.shape[0]
    grad = here.ev.drho[j] * (np.arange(n) >= e)  # d l_e/dalpha
    hj, he = np.nonzero(here.held)
    ey = problem.driven.ey if isinstance(problem.driven, FrictionControl) else None
    along = tangent_rates(here, ramp)  # held references: fixed along s
    rate = np.zeros(2)
    for c in (0, 1):
        du = np.zeros(2)
        du[c] = s_star
        prior = np.array([rates[(int(a), int(b))][c] for a, b in zip(hj, he, strict=True)])
        at_s = tangent_rates(here, Command(du, np.zeros(2), 0.0), prior)
        da = at_s[:n]
        if trigger is not None:
            assert ey is not None
            g_u = _cone(here, ey, Command(du, np.zeros(2), 0.0), at_s, trigger)
            g_s = _cone(here, ey, ramp, along, trigger)
            da = da - along[:n] * (g_u / g_s)
        rate[c] = float(grad @ da)
    if trigger is not None:
        return rate
    sliding = float(grad @ along[:n])
    if abs(sliding) > ENVELOPE_RTOL * (float(np.abs(rate).sum()) / s_star) * float(
            np.abs(ramp.cables).max()):
        return np.full(2, np.nan)
    return rate


def _cone(st: FrictionState, ey: Eyelets, du: Command, sol: FloatArray,
          trigger: tuple[int, int, int]) -> float:
    """The rate along ``du`` (the tangent ``sol`` of :func:`tangent_rates` there) of the
    cone condition of the ``trigger`` eyelet (j, e, side)."""
    n = st.a.shape[0]
    j, e, side = trigger
    dT = tension_rates(st, du, False, sol)
    return cone_rate(st, ey, du, False, dT, wrap_rates(ey, st.a, sol[:n]), j, e, side)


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
