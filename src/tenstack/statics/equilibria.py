"""The equilibrium of one command, and every equilibrium of it (paper, sec. 6).

:func:`equilibrium` follows the stable equilibrium from rest
(:mod:`tenstack.statics.continuation`); :func:`equilibria` enumerates them
all by multi-start Newton. :func:`kkt_residual` checks any of them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import overload

import numpy as np
from numpy.typing import ArrayLike

from tenstack.kinematics.chain import cable_lengths
from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.command import Command
from tenstack.statics.contacts import (
    contact_reports,
    evaluate_constraints,
    feasibility,
    mirrored,
)
from tenstack.statics.continuation import Tracker, path_from_rest, rest_pose
from tenstack.statics.control import ControlMode, command_from, control_mode
from tenstack.statics.failures import Failure
from tenstack.statics.friction import friction_mode
from tenstack.statics.model import (
    ALPHA_LIMIT,
    FloatArray,
    StackModel,
    evaluate,
    in_range,
    joint_angles,
    load_vector,
    model,
    potential,
)
from tenstack.statics.results import Equilibrium, SingularCrossing, SnapThrough
from tenstack.statics.solvers import State
from tenstack.statics.stability import Stability, stability

#: Two equilibria closer than this [rad] in every joint are the same one.
SAME_POSE = 1e-7


def finish(mode: ControlMode, m: StackModel, st: State, u: Command,
           snaps: Sequence[SnapThrough] = (),
           crossings: Sequence[SingularCrossing] = ()) -> Equilibrium:
    """The :class:`Equilibrium` of state ``st`` under command ``u``."""
    verdict = stability(m, st)
    feas = feasibility(m, st.a)
    return Equilibrium(
        alphas=st.a.copy(), tensions=st.lam.copy(), lengths=st.ev.lengths.copy(),
        tip=st.ev.tip.copy(), energy=st.ev.energy, potential=st.ev.pi, stable=verdict.stable,
        success=True, reason=_reason(verdict),
        mode=mode.name, tip_force=(float(u.force[0]), float(u.force[1])),
        tip_moment=float(u.moment), commanded=mode.commanded(u.cables),
        residual=mode.residual(st, u), min_eigenvalue=verdict.min_eigenvalue, active=st.active,
        snaps=tuple(snaps), crossings=tuple(crossings),
        beyond_singularity=tuple(bool(v) for v in np.abs(st.a) > m.alpha_sing),
        feasible=feas.feasible, contacts=contact_reports(m, st.contacts, st.mu, st.a),
        min_clearance=feas.min_clearance, short_springs=short_springs(m, st.ev.rho),
        constraints=st.contacts, multipliers=tuple(float(v) for v in st.mu),
        friction=mode.report(m, st))


def _reason(verdict: Stability) -> str:
    if not verdict.stable:
        return "equilibrium (unstable)"
    return "stable equilibrium" if verdict.hill else f"equilibrium {verdict.label}"


def short_springs(m: StackModel, rho: FloatArray) -> tuple[tuple[bool, ...], tuple[bool, ...]]:
    """Per loop, per segment: the spring is shorter than its free length (rho < l0);
    a tension-only spring is slack there, a linear one pushes (eq. 11)."""
    short = rho < m.l0
    return (tuple(bool(v) for v in short[0]), tuple(bool(v) for v in short[1]))


def failed(mode: ControlMode, m: StackModel, u: Command, failure: Failure,
           a: FloatArray | None = None, snaps: Sequence[SnapThrough] = ()) -> Equilibrium:
    """The result of a command with no equilibrium: ``failure`` says why."""
    a = np.full(m.n, np.nan) if a is None else a
    nan2, nan3 = np.full(2, np.nan), np.full(3, np.nan)
    return Equilibrium(
        alphas=a.copy(), tensions=mode.known_tensions(u), lengths=nan2, tip=nan3,
        energy=float("nan"), potential=float("nan"), stable=False, success=False,
        reason=failure.message, mode=mode.name,
        tip_force=(float(u.force[0]), float(u.force[1])), tip_moment=float(u.moment),
        commanded=mode.commanded(u.cables), snaps=tuple(snaps), failure=failure)


def equilibrium(stack: Stack, tensions: ArrayLike | None = None,
                lengths: ArrayLike | None = None, tip_force: ArrayLike = (0.0, 0.0),
                tip_moment: float = 0.0, start: ArrayLike | None = None,
                cables: Cables | None = None) -> Equilibrium:
    """The equilibrium of the stack for one command (tension or length control).

    Exactly one of ``tensions`` (tau_left, tau_right >= 0) or ``lengths``
    (commanded L_left, L_right > 0) is given. With ``start=None`` the result is
    the stable equilibrium reached by quasi-static continuation from rest along
    the straight command path (loads ramped with it); snap-throughs on the way
    are listed in ``.snaps``. With ``start`` (joint angles) the equilibrium is
    the local minimum the mechanism settles into when released there (descent,
    then Newton)    (no continuation).

    ``cables`` (:class:`~tenstack.model.cables.Cables`) with friction: the
    equilibrium reached by loading from rest (the command ramped up
    monotonically), with its eyelet states and piece tensions in ``.friction``
    (:mod:`tenstack.statics.friction`); mu = 0 is the frictionless model.
    """
    mode, u = command_from(tensions, lengths, tip_force, tip_moment)
    mode = friction_mode(mode, stack, cables)
    m = model(stack)
    if start is not None:
        # released at ``start``, the mechanism settles into a local minimum
        st = mode.relax(m, joint_angles(m, start), u, far=True)
        if isinstance(st, Failure):
            return failed(mode, m, u, st)
        return finish(mode, m, st, u)
    rest = rest_pose(mode, m, u)
    if isinstance(rest, Failure):
        return failed(mode, m, u, rest.within(prefix="no rest pose: "))
    tracker = Tracker(m, mode)
    res = tracker.along(mode.initial_state(rest), path_from_rest(mode, rest, u))
    if res.failure is not None:
        return failed(mode, m, u, res.failure, res.state.a, tracker.snaps)
    return finish(mode, m, res.state, u, snaps=tracker.snaps, crossings=tracker.crossings)


#: Quasi-random starts of :func:`equilibria` by default: a Sobol sequence over the
#: whole joint range; for three segments it finds every equilibrium of the
#: examples of the tests and the README in about a second.
DEFAULT_STARTS = 1024
#: Starts of :func:`equilibria` from which a descent looks for a minimum in contact.
DESCENT_STARTS = 8
#: Starts drawn at a time (a power of two keeps the Sobol sequence balanced).
START_BATCH = 256


@dataclass(frozen=True)
class EquilibriumSet(Sequence[Equilibrium]):
    """The equilibria :func:`equilibria` found, and how the search went.

    A sequence of :class:`Equilibrium`. ``starts`` is the number of starts
    used, ``last_new`` the start that found the last new equilibrium;
    ``budget_reached`` says that new ones were still being found in the last
    quarter of the budget (more may exist), told in ``reason``.
    """

    equilibria: tuple[Equilibrium, ...]
    starts: int
    last_new: int
    budget_reached: bool
    reason: str
    mirrored: bool

    def __len__(self) -> int:
        return len(self.equilibria)

    @overload
    def __getitem__(self, k: int) -> Equilibrium: ...
    @overload
    def __getitem__(self, k: slice) -> Sequence[Equilibrium]: ...

    def __getitem__(self, k: int | slice) -> Equilibrium | Sequence[Equilibrium]:
        return self.equilibria[k]


def equilibria(stack: Stack, tensions: ArrayLike | None = None,
               lengths: ArrayLike | None = None, tip_force: ArrayLike = (0.0, 0.0),
               tip_moment: float = 0.0, bound: float = ALPHA_LIMIT,
               starts: int = DEFAULT_STARTS, seed: int = 0,
               include_infeasible: bool = False) -> EquilibriumSet:
    """Every equilibrium (stable or not) found from many starts, deduplicated.

    Starts: ``starts`` points of a scrambled Sobol sequence (seeded) over
    (-bound, bound)^n, bound = pi by default (the whole joint range), drawn
    :data:`START_BATCH` at a time and deduplicated on the fly, so memory stays
    bounded whatever the number of segments. From each start: pure Newton
    (tension) or active-set Newton for each set of taut cables (length) --
    the stationary points of the smooth model -- and, from a feasible start,
    the active-set solve with the contacts (equilibria pressed against a
    body). Only feasible equilibria are kept unless ``include_infeasible``.

    Mirror symmetry: the mechanism mirrored about its base's axis (alpha ->
    -alpha) swaps the cables and mirrors the load (x -> -x, M -> -M). For a
    symmetric command (equal cable values, Fx = 0, M = 0) the equilibria come
    in mirror pairs: the starts are folded into the half alpha_A >= 0, and
    each equilibrium found is mirrored. Sorted by (infeasible last, unstable
    last, potential, alphas); the equilibrium of :func:`equilibrium` is
    always included.
    """
    mode, u = command_from(tensions, lengths, tip_force, tip_moment)
    if isinstance(starts, bool) or int(starts) != starts or starts < 1:
        raise ValueError(f"starts must be a whole number >= 1, got {starts!r}")
    if not (math.isfinite(bound) and 0 < bound <= ALPHA_LIMIT):
        raise ValueError(f"bound must lie in (0, pi], got {bound!r}")
    m = model(stack)
    symmetric = bool(u.cables[0] == u.cables[1] and u.force[0] == 0 and u.moment == 0)
    found: list[State] = []
    keys: list[FloatArray] = []

    def add(st: State) -> bool:
        if not in_range(st.a) or float(np.abs(st.a).max()) > bound + 1e-9:
            return False
        if not include_infeasible and not feasibility(m, st.a).feasible:
            return False
        new = False
        for cand in (st, _mirror(mode, m, st, u)) if symmetric else (st,):
            if cand is None or any(float(np.abs(k - cand.a).max()) < SAME_POSE for k in keys):
                continue
            found.append(cand)
            keys.append(cand.a)
            new = True
        return new

    tracked = equilibrium(stack, tensions, lengths, tip_force, tip_moment)
    from scipy.stats import qmc  # here: scipy.stats costs 0.3 s at start-up

    sobol = qmc.Sobol(m.n, scramble=True, seed=seed)
    lim = bound * (1 - 1e-9)
    used = last_new = descents = 0
    if tracked.success:
        add(state_of(m, tracked))
    zero = State(np.zeros(m.n), np.zeros(2), (), evaluate(m, np.zeros(m.n), np.zeros(2),
                                                          u.load))
    while used < starts:
        batch = lim * (2 * sobol.random(START_BATCH) - 1)
        for a0 in batch[:starts - used]:
            used += 1
            if symmetric and a0[0] < 0:
                a0 = -a0
            sts = list(mode.stationary_points(m, a0, u))
            if feasibility(m, a0).feasible:
                st = mode.solve(m, State(a0, zero.lam, (), zero.ev), a0, u)
                if isinstance(st, State):
                    sts.append(st)
                if descents < DESCENT_STARTS:
                    # minima pressed against bodies are found by falling into them
                    descents += 1
                    st = mode.descend(m, a0, u, None, False)
                    if isinstance(st, State):
                        sts.append(st)
            for st in sts:
                if add(st):
                    last_new = used
    out = [finish(mode, m, st, u) for st in found]
    out.sort(key=lambda e: (not e.feasible, not e.stable, round(e.potential, 12),
                            tuple(e.alphas)))
    late = last_new > 0.75 * used
    reason = (f"budget reached: {used} starts, new equilibria still found at start "
              f"{last_new} (more may exist; raise starts)" if late else
              f"{used} starts; the last new equilibrium at start {last_new}")
    return EquilibriumSet(tuple(out), used, last_new, late, reason, symmetric)


def _mirror(mode: ControlMode, m: StackModel, st: State, u: Command) -> State | None:
    """The mirror image of an equilibrium of a symmetric command (alpha -> -alpha).

    The cables swap, and so do the vertices of the contacts; a pose in contact
    is solved again from the mirrored pose (one Newton step: a check).
    """
    a = -st.a
    lam = st.lam[::-1].copy()
    act = tuple(sorted(1 - j for j in st.active))
    ev = evaluate(m, a, lam, u.load)
    if not st.contacts:
        return State(a, lam, act, ev)
    cons = tuple(mirrored(m, c) for c in st.contacts)
    res = mode.solve(m, State(a, lam, act, ev, cons, st.mu.copy()), a, u)
    return res if isinstance(res, State) else None


def state_of(m: StackModel, eq: Equilibrium) -> State:
    """The solver's state of a reported equilibrium (to continue from it)."""
    a = joint_angles(m, eq.alphas)
    cons = eq.constraints
    return State(a.copy(), eq.tensions.copy(), eq.active,
                 evaluate(m, a, eq.tensions, load_vector(eq.tip_force, eq.tip_moment)), cons,
                 np.array(eq.multipliers, dtype=float),
                 evaluate_constraints(m, cons, a) if cons else None)


def kkt_residual(stack: Stack, eq: Equilibrium) -> float:
    """max of |grad Lagrangian|, |L_j - c_j| on taut cables, and sign violations.

    For tension control it is max |grad Pi|; it is what the tests hold to 1e-9.
    With contacts: max |grad Pi - sum_k mu_k grad g_k| and, for every active
    contact, |g_k| and max(0, -mu_k) (the force pushes, never pulls).
    """
    # with eyelet friction the cables act by their piece tensions (virtual work)
    tensions = eq.tensions if eq.friction is None else eq.friction.pieces
    _, grad, _ = potential(stack, eq.alphas, tensions, eq.tip_force, eq.tip_moment)
    mu = np.asarray(eq.multipliers, dtype=float)
    if eq.constraints:
        ce = evaluate_constraints(model(stack), eq.constraints, joint_angles(model(stack),
                                                                             eq.alphas))
        grad = grad - ce.grad.T @ mu
    r = float(np.abs(grad).max())
    r = max(r, float(max(0.0, -float(eq.tensions.min()))))
    if eq.constraints:
        r = max(r, float(np.abs(ce.g).max()), float(max(0.0, -float(mu.min()))))
    if eq.commanded is not None:
        # a compliant cable's winch holds its unstretched length
        held = cable_lengths(stack, eq.alphas) if eq.friction is None or \
            eq.friction.unstretched is None else eq.friction.unstretched
        r = max(r, control_mode(eq.mode).constraint_residual(held, eq.tensions, eq.commanded))
    return r
