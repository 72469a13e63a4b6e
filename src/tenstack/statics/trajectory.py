"""The quasi-static path of equilibria along a sequence of commands (paper, sec. 6)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.command import Command
from tenstack.statics.contacts import (
    Constraint,
    Contact,
    contact_reports,
    feasibility,
)
from tenstack.statics.continuation import Tracker, path_from_rest, rest_pose
from tenstack.statics.control import ControlMode, Mode, control_mode
from tenstack.statics.curvature import curvature
from tenstack.statics.equilibria import state_of
from tenstack.statics.eyelets import EyeletReport
from tenstack.statics.failures import Failure
from tenstack.statics.friction import friction_mode
from tenstack.statics.model import FloatArray, load_vector, model
from tenstack.statics.results import Equilibrium, Trajectory
from tenstack.statics.stability import is_stable

#: ``until(i, alphas, tip, good, snaps)`` of :func:`trajectory`: end at row i?
Until = Callable[[int, FloatArray, FloatArray, bool, int], bool]


def trajectory(stack: Stack, commands: ArrayLike, mode: Mode | ControlMode = "tension",
               tip_force: ArrayLike = (0.0, 0.0), tip_moment: float = 0.0,
               start: Equilibrium | None = None,
               callback: Callable[[int, int], None] | None = None,
               resume: bool = True, cables: Cables | None = None,
               until: Until | None = None) -> Trajectory:
    """Quasi-static path of equilibria for a sequence of commands.

    ``commands`` is (S, 2): tensions (mode "tension") or commanded lengths
    ("length"), with a constant tip load. The first command is reached by
    continuation from rest (or from ``start``); each next one from the
    previous equilibrium, with adaptive sub-steps so snap-throughs and
    singular crossings between samples are found and located.
    ``callback(i, S)`` reports progress. After a failure (the lengths
    unreachable, no equilibrium) the later commands look for the lost branch
    again (Newton from the last good pose) if ``resume``, else they are left
    without an equilibrium: a quasi-static drive ends there. ``cables`` with
    eyelet friction: the path goes through slip, stick and reversal, each
    row's eyelet states and piece tensions in ``.friction``
    (:mod:`tenstack.statics.friction`). ``until(i, alphas, tip, good, snaps)``
    is asked after each row i that has an equilibrium (``good``: stable and
    feasible; ``snaps``: the snap-throughs so far): where it says True the
    trajectory ends at row i, the later commands dropped (a search that has
    found what it looks for does not drive on; the rows it has are the same).
    """
    control = friction_mode(control_mode(mode), stack, cables)
    cmds = np.asarray(commands, dtype=float)
    if cmds.ndim != 2 or cmds.shape[1] != 2 or cmds.shape[0] < 1:
        raise ValueError(f"commands must have shape (S, 2), got {cmds.shape}")
    for row in cmds:
        control.validate(row)
    load = load_vector(tip_force, tip_moment)
    m = model(stack)
    S = len(cmds)
    alphas = np.full((S, m.n), np.nan)
    tips = np.full((S, 3), np.nan)
    tens = np.full((S, 2), np.nan)
    lens = np.full((S, 2), np.nan)
    en = np.full(S, np.nan)
    stable = np.zeros(S, bool)
    ok = np.zeros(S, bool)
    feasible = np.zeros(S, bool)
    clearance = np.full(S, np.nan)
    short = np.zeros((S, 2, m.n), bool)
    contacts: list[tuple[Contact, ...]] = [()] * S
    tracker = Tracker(m, control)
    if start is not None:
        u_prev = Command(
            np.asarray(start.commanded if start.commanded is not None else start.tensions,
                       dtype=float), np.asarray(start.tip_force, dtype=float),
            float(start.tip_moment))
        st = control.resume(m, state_of(m, start), start.friction, u_prev)
    else:
        rest = rest_pose(control, m, Command.of(cmds[0], load))
        if isinstance(rest, Failure):
            return _empty_trajectory(control.name, cmds, load, m.n,
                                     rest.within(prefix="no rest pose: "))
        # the last waypoint is the first command: step 0 of the trajectory
        waypoints = path_from_rest(control, rest, Command.of(cmds[0], load))[:-1]
        lead = tracker.along(control.initial_state(rest), waypoints)
        if lead.failure is not None:
            return _empty_trajectory(control.name, cmds, load, m.n, lead.failure)
        st, u_prev = lead.state, waypoints[-1]
    first: tuple[int, Failure] | None = None
    lost = False
    cons_at: list[tuple[Constraint, ...]] = [()] * S
    mu_at: list[tuple[float, ...]] = [()] * S
    reports: list[EyeletReport | None] = [None] * S
    for i in range(S):
        u = Command.of(cmds[i], load)
        if lost and not resume:
            if callback is not None:
                callback(i + 1, S)
            continue
        if lost:
            # after a failure (a cable piece at zero length, no equilibrium) only
            # look for the lost branch again: Newton from the last good pose
            back = control.solve(m, st, st.a, u)
            if isinstance(back, Failure) or not is_stable(m, back) or \
                    float(np.abs(back.a - st.a).max()) > 2 * tracker.max_da:
                if callback is not None:
                    callback(i + 1, S)
                continue
            new, lost = back, False
        else:
            res = tracker.follow(st, u_prev, u, step=i)
            if res.failure is not None:
                first = first or (i, res.failure)
                lost = True
                if callback is not None:
                    callback(i + 1, S)
                continue
            new = res.state
        st, u_prev = new, u
        alphas[i], tips[i], tens[i], lens[i] = st.a, st.ev.tip, st.lam, st.ev.lengths
        en[i] = st.ev.energy
        stable[i] = is_stable(m, st)
        ok[i] = True
        feas = feasibility(m, st.a)
        feasible[i], clearance[i] = feas.feasible, feas.min_clearance
        short[i] = st.ev.rho < m.l0
        contacts[i] = contact_reports(m, st.contacts, st.mu, st.a) if st.contacts else ()
        cons_at[i], mu_at[i] = st.contacts, tuple(float(v) for v in st.mu)
        reports[i] = control.report(m, st)
        if callback is not None:
            callback(i + 1, S)
        if until is not None and until(i, alphas[i], tips[i], bool(stable[i] and feasible[i]),
                                       len(tracker.snaps)):
            S = i + 1
            break
    if S < len(cmds):  # ended by ``until``
        cmds, alphas, tips, tens, lens = cmds[:S], alphas[:S], tips[:S], tens[:S], lens[:S]
        en, stable, ok, feasible = en[:S], stable[:S], ok[:S], feasible[:S]
        clearance, short, contacts = clearance[:S], short[:S], contacts[:S]
        cons_at, mu_at, reports = cons_at[:S], mu_at[:S], reports[:S]
    radius = curvature(stack, np.where(np.isfinite(alphas), alphas, 0.0)).radius
    radius = np.where(ok, radius, np.nan)
    return Trajectory(control.name, cmds, alphas, tips, tens, lens, en, stable & feasible, ok,
                      radius, tuple(tracker.snaps), tuple(tracker.crossings),
                      (float(load[0]), float(load[1])), float(load[2]), bool(ok.all()),
                      "ok" if first is None else f"step {first[0]}: {first[1].message}",
                      None if first is None else first[1], feasible, clearance, tuple(contacts),
                      tuple(tracker.events), short, tuple(cons_at), tuple(mu_at),
                      tuple(reports) if any(r is not None for r in reports) else ())


def _empty_trajectory(mode: Mode, cmds: FloatArray, load: FloatArray, n: int,
                      failure: Failure) -> Trajectory:
    S = len(cmds)
    nan = np.full((S, 2), np.nan)
    return Trajectory(mode, cmds, np.full((S, n), np.nan), np.full((S, 3), np.nan), nan,
                      nan.copy(), np.full(S, np.nan), np.zeros(S, bool), np.zeros(S, bool),
                      np.full(S, np.nan), (), (), (float(load[0]), float(load[1])),
                      float(load[2]), False, failure.message, failure, np.zeros(S, bool),
                      np.full(S, np.nan), ((),) * S, (), np.zeros((S, 2, n), bool),
                      ((),) * S, ((),) * S)
