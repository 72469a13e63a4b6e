"""Rates of a friction equilibrium along a command path, and the rate problem of stick and slip.

With its eyelet states held, a friction equilibrium (:mod:`tenstack.statics.eyelets`)
moves along a command path u(s) at the tangent :func:`friction_tangent`; the
pieces' lengths and tensions move at :func:`piece_rates` and
:func:`tension_rates`. Which of its slipping eyelets go on slipping is the
rate problem: each one either slips on -- its cable must then slide its way,
the length beyond it (unstretched, for a compliant cable) shrinking while it
slips in and growing while it slips out -- or sticks, and then its tension
ratio, on the bound of its cone the slip held it at, must move inside.
:func:`rate_states` solves it where the slipping eyelets do not all slide
their ways, trying the fewest sticking eyelets first (base first, left
before right); the return mapping of the step
(:func:`tenstack.statics.return_mapping.settle`) starts from its answer
instead of sticking one eyelet at a time from the old states, base first,
an order that can pick the wrong one.

Found unloading both cables of the three-segment stack h = 0.2, 1, 0.2,
l = 1, 0.8 at mu = 0.1 from its loading equilibrium at (2, 0.5) N: held in
their states, every eyelet slid against its slip; the base eyelet of the left
cable, changed first, stuck, and with both base eyelets sticking the stack is
nearly locked -- in its nearly uniform bend the gradients of the two cables'
lengths are parallel to 1 - 8e-8, so the split of the two tensions is nearly
free (a self-stress) -- and its cone test flipped with the round-off of the
Newton solve: the path crept by steps of 1e-7 of the command step. The one
consistent answer of the rate problem (of all 64 sets) is the right cable's
base eyelet sticking, the left cable slipping in on.

Where no set is consistent, the fewest sticking eyelets whose only
contradiction is a slipping eyelet sliding the wrong way by less than
:data:`IMPENDING_RTOL` of the pieces' motion are taken: on the cone, sliding
at a rate the inextensible model cannot resolve (a second-order effect of the
nearly locked stack, where sticking would leave the cone), that eyelet's slip
is impending."""

from __future__ import annotations

import itertools

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, material, stretch_rates, wrap_rates
from tenstack.statics.command import Command, load_rate
from tenstack.statics.eyelets import FrictionState, Setting, newton_friction
from tenstack.statics.model import FloatArray, StackModel

#: A rate below this fraction of the rates of the pieces' lengths (or tensions) is none.
RATE_RTOL = 1e-9
#: A slipping eyelet whose cable slides against its slip direction by less than this
#: fraction of the motion of all the pieces, where sticking would leave the cone, is
#: on the cone without sliding: its slip is impending, and it slips (module docstring).
IMPENDING_RTOL = 1e-3
#: A sticking eyelet whose tension ratio is outside its cone by less than this
#: (relative), where slipping would slide against the slip, is on the cone's bound
#: (a turning point located by halving to 1e-9 of a step leaves ~1e-11 there).
IMPENDING_CONE_RTOL = 1e-9
#: Sets of changed eyelets the rate problem tries at most (every set of six eyelets).
MAX_RATE_TRIALS = 64
#: Newton iterations of a candidate's solve at the pose (it starts converged).
_CANDIDATE_MAXIT = 4


def tangent_rates(st: FrictionState, du: Command, refs: FloatArray | None = None
                  ) -> FloatArray:
    """(d alpha / ds, d B / ds of the holding eyelets' multipliers): :func:`friction_tangent`."""
    assert st.chain is not None
    n = st.a.shape[0]
    ch, ev = st.chain, st.ev
    rate = load_rate(ev, du)
    # the actuators' tensions act on the pieces before the first holding eyelet
    rate = rate + np.einsum("j,ji->i", du.cables, ev.drho * ch.factor * (ch.governor < 0))
    hj, he = np.nonzero(st.held)
    hrate = np.zeros(len(hj) + len(st.contacts))
    if st.active:
        for r, (j, e) in enumerate(zip(hj, he, strict=True)):
            if e == 0 and j in st.active:
                hrate[r] = -du.cables[j]
    if refs is not None:  # the held lengths move: l_e(alpha) - l_e^ref stays 0
        hrate[:len(hj)] -= refs
    try:
        sol = np.linalg.solve(st.kkt, -np.concatenate([rate, hrate]))
    except np.linalg.LinAlgError:
        return np.zeros(n + len(hj))
    return np.asarray(sol[:n + len(hj)])


def friction_tangent(st: FrictionState, du: Command, refs: FloatArray | None = None
                     ) -> FloatArray:
    """d alpha / ds along a command moving at ``du`` with the eyelet states held.

    The Newton matrix at ``st`` times the tangent balances the rate of the
    residual: the actuators' tensions act on the pieces they govern (tension
    control), the winches change the held length at the base (length control),
    the load changes its terms; ``refs`` (one per holding eyelet, in the order
    of ``np.nonzero(st.held)``): the rates of the lengths beyond them that the
    holding eyelets keep (None: they keep theirs).
    """
    return np.asarray(tangent_rates(st, du, refs)[:st.a.shape[0]])


def tension_rates(st: FrictionState, du: Command, length: bool,
                  sol: FloatArray | None = None) -> FloatArray:
    """(2, n): the rates of the piece tensions along ``du``, the eyelet states held
    (``sol``: :func:`tangent_rates`, if known); ``length``: length control (no
    actuator tension governs a piece)."""
    assert st.chain is not None
    n = st.a.shape[0]
    sol = tangent_rates(st, du) if sol is None else sol
    ch = st.chain
    hj, he = np.nonzero(st.held)
    # the rate of every piece's governor: an actuator's command, or a multiplier
    gov = np.zeros((2, n))
    for j in (0, 1):
        for k in range(n):
            g = int(ch.governor[j, k])
            if g < 0:
                gov[j, k] = 0.0 if length else du.cables[j]
            else:
                gov[j, k] = sol[n + int(np.flatnonzero((hj == j) & (he == g))[0])]
    return np.asarray(np.einsum("jkm,m->jk", ch.dtension, sol[:n]) + ch.factor * gov)


def piece_rates(st: FrictionState, ey: Eyelets, du: Command, length: bool,
                sol: FloatArray | None = None) -> FloatArray:
    """(2, n): the rates of the pieces' unstretched lengths along ``du``, the eyelet
    states held (their lengths' rates for an inextensible cable); ``length``: length
    control (the commands are lengths, no actuator tension governs a piece)."""
    n = st.a.shape[0]
    sol = tangent_rates(st, du) if sol is None else sol
    da = sol[:n]
    if not ey.compliance:
        return np.asarray(st.ev.drho * da)
    assert st.chain is not None
    w, dm = stretch_rates(ey, st.ev.rho, st.chain.tensions)
    return np.asarray(w * st.ev.drho * da + dm * tension_rates(st, du, length, sol))


def sliding_rates(st: FrictionState, ey: Eyelets, du: Command,
                   length: bool) -> tuple[FloatArray, float]:
    """The rates of the (unstretched) lengths beyond the eyelets along ``du`` (states
    held), and the rate below which there is none (RATE_RTOL x the pieces' rates; at a
    fold the tangent is unbounded and so is this floor: no rate counts there)."""
    with np.errstate(over="ignore", invalid="ignore"):
        rates = piece_rates(st, ey, du, length)
        return beyond(rates), float(np.abs(rates).sum()) * RATE_RTOL


def _slipping(st: FrictionState, ey: Eyelets, length: bool) -> list[tuple[int, int]]:
    """The slipping eyelets (of taut cables, with friction, not winches), base first."""
    return [(j, e) for e in range(st.a.shape[0]) for j in (0, 1)
            if not (st.slack[j] or ey.mu[j, e] == 0 or st.held[j, e]
                    or (length and e == 0 and j in st.active))]


def consistent(st: FrictionState, ey: Eyelets, du: Command, length: bool,
               stuck: tuple[tuple[int, int, int], ...] = (), impending: bool = False) -> bool:
    """Whether ``st``'s eyelet states are consistent along ``du`` (module docstring).

    ``stuck``: the eyelets (j, e, slip direction) that slipped and stick from here:
    on the bound of their cone the slip held them at, their ratio must move inside.
    ``impending``: a slipping eyelet may slide against its slip by
    :data:`IMPENDING_RTOL` of the pieces' motion.
    """
    assert st.chain is not None
    n = st.a.shape[0]
    with np.errstate(over="ignore", invalid="ignore"):
        sol = tangent_rates(st, du)
        dT = tension_rates(st, du, length, sol)
        dl = piece_rates(st, ey, du, length, sol)
        slide = beyond(dl)
        floor_l = (IMPENDING_RTOL if impending else RATE_RTOL) * float(np.abs(dl).sum())
        floor_t = RATE_RTOL * (float(np.abs(dT).sum()) + float(np.abs(du.cables).sum()))
    if not (np.isfinite(floor_l) and np.isfinite(floor_t)):
        return True  # at a fold the tangent is unbounded: no rate counts there
    for j, e in _slipping(st, ey, length):
        # the length beyond shrinks slipping in, grows slipping out
        if float(slide[j, e]) * int(st.sign[j, e]) > floor_l:
            return False
    if not stuck:
        return True
    dphi = wrap_rates(ey, st.a, sol[:n])
    for j, e, sign in stuck:
        side = -sign  # +1: the upper bound t_low e^(mu phi) (slipping out), -1: the lower
        if side * cone_rate(st, ey, du, length, dT, dphi, j, e, side) > floor_t:
            return False
    return True


def cone_rate(st: FrictionState, ey: Eyelets, du: Command, length: bool, dT: FloatArray,
              dphi: FloatArray, j: int, e: int, side: int) -> float:
    """The rate of g = T_e - e^(side mu phi) T_(e-1) (T_(-1) the actuator's tension),
    eyelet e of cable j, along ``du`` (tension and wrap rates ``dT``, ``dphi``): g = 0
    on the bound of its cone, the upper (``side`` = +1, where it slips out) or the
    lower (-1, slipping in): the capstan law, :mod:`tenstack.statics.capstan`."""
    assert st.chain is not None
    T, phi, mu = st.pieces, st.chain.phi, ey.mu
    t_low = st.lam[j] if e == 0 else T[j, e - 1]
    dt_low = (0.0 if length else float(du.cables[j])) if e == 0 else float(dT[j, e - 1])
    f = float(np.exp(side * mu[j, e] * phi[j, e]))
    return float(dT[j, e] - f * (dt_low + t_low * side * mu[j, e] * dphi[j, e]))


def rate_states(m: StackModel, ey: Eyelets, st: FrictionState, du: Command,
                length: bool) -> FrictionState | None:
    """The friction state at ``st``'s pose with the eyelet states consistent along
    ``du``, where ``st``'s slipping eyelets do not all slide their ways (module
    docstring): the fewest of them stick, at most :data:`MAX_RATE_TRIALS` sets. None
    where they do, or no set tried is consistent.

    Only slip turning into stick is chosen here: an eyelet that leaves its cone
    leaves it unambiguously by the end of a step, which the return mapping tests
    (:func:`tenstack.statics.return_mapping.settle`). A candidate is solved at the
    pose (an eyelet that starts to stick holds the length it has with the tension it
    has: it is an equilibrium there), for its Newton matrix.
    """
    if consistent(st, ey, du, length):
        return None
    slipping = _slipping(st, ey, length)
    refs = beyond(material(ey, st.ev.rho, st.pieces))
    if length:
        refs[:, 0] = np.where(st.slack, refs[:, 0], st.command)
    act = np.zeros(2) if length else st.lam
    sets = itertools.chain.from_iterable(
        itertools.combinations(slipping, k) for k in range(1, len(slipping) + 1))
    tried: list[tuple[FrictionState, tuple[tuple[int, int, int], ...]]] = []
    for sticking in itertools.islice(sets, MAX_RATE_TRIALS):
        held = st.held.copy()
        for j, e in sticking:
            held[j, e] = True
        s = Setting(ey, held, st.sign, st.slack, refs, act, st.load)
        res = newton_friction(m, s, st.a, st.pieces, st.contacts, st.mu, st.active,
                              _CANDIDATE_MAXIT)
        if isinstance(res, FrictionState) and _determinate(res):
            stuck = tuple((j, e, int(st.sign[j, e])) for j, e in sticking)
            if consistent(res, ey, du, length, stuck):
                return res
            tried.append((res, stuck))
    # none consistent: the fewest changes whose only contradiction is an impending slip
    if consistent(st, ey, du, length, impending=True):
        return None
    return next((res for res, stuck in tried
                 if consistent(res, ey, du, length, stuck, impending=True)), None)


def _determinate(st: FrictionState) -> bool:
    """Whether the holding eyelets and contacts of ``st`` are independent constraints:
    more sticking eyelets than the stack can hold apart leave their tensions
    indeterminate (the Newton matrix singular), not a state to go on with."""
    rows = st.rows()
    return len(rows) == 0 or int(np.linalg.matrix_rank(rows)) == len(rows)
