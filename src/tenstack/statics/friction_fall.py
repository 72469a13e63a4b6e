"""A snap-through with eyelet friction: the fall, as the motion of a non-gradient system.

Past a fold of a friction branch the mechanism moves fast to another
equilibrium. Without friction that is a descent of Pi
(:mod:`tenstack.statics.descent`). With friction the forces are not a
gradient (the capstan factors depend on alpha), and a fold of the friction
branch need not be a fold of Pi with the piece tensions frozen (the frozen
problem can still have a minimum where the branch folds), so the fall is
followed as the motion under the model's damping -- uniform viscous damping of
the joint angles, the damping behind the stability label
:data:`~tenstack.statics.stability.DAMPED` --

    c d alpha / dt = -r(alpha),

r the equilibrium residual of virtual work with the eyelet states of the fall:
with compliant cables a stick state (:mod:`tenstack.statics.fall_stick`: an
eyelet whose cable would slide against its slip sticks, one whose tension
ratio reaches its cone's bound slips; it ends the chatter of a slip direction
flipping every step), each switch located within its step (the first zero of
the largest switching function along the step, :func:`_locate`, to
:data:`EVENT_TOL`) and the motion restarted there with the new states, so the
landing converges with the tolerance at the integrator's order (released
1e-2 off the jammed S-bend: 7.4e-5, 1.5e-5, 4.2e-6 from 1e-3 to 1e-6; 1.1e-2,
9.0e-4, 1.6e-4 where a switch was taken at the end of the step that crossed
it: tests/test_friction_fall.py); with inextensible cables every eyelet slipping
the way its cable has moved since the fold (towards the actuator where the
length beyond it shrank). The segments' stops are held (a joint that reaches
its stop stays there while the force presses it on). It is integrated (c = 1;
the landing does not depend on c) by linearly implicit Euler, (I / h + J) delta
= r with the full, non-symmetric Jacobian J, its time step h controlled by step
doubling to a local error of :data:`FLOW_TOL` rad (and a move of
:data:`MAX_STEP`): stiff where the stack is stiff, and Newton's step once h is
long near the landing, but on the motion's own path, so it lands in the basin
the motion does. (It replaced a modified Newton step -(S + c I)^-1 r, S the
symmetric part of J and c the least shift making it positive definite: a
descent direction, but not the motion's path, and a basin of its own.) The
motion ends where a step moves less than :data:`STEP_TOL`; the landing is then
solved with its eyelet states by :func:`tenstack.statics.return_mapping.settle`
(with compliant cables from the fall's own stick states and lengths). Where two
bodies of different segments are about to meet, the motion stops and a descent
with the piece tensions of that pose frozen (which stops at bodies,
:mod:`tenstack.statics.descent`) finishes the fall, off the fold.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import NamedTuple

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, chain
from tenstack.statics.contact_newton import feasible_here
from tenstack.statics.contacts import Stop
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, FrictionState
from tenstack.statics.fall_stick import Sticking
from tenstack.statics.model import FloatArray, StackModel, evaluate

#: Largest move of one step of the fall [rad].
MAX_STEP = 0.05
#: The fall ends where a step moves less than this [rad].
STEP_TOL = 1e-11
#: Steps of the fall at most (tried steps, accepted or halved).
MAX_STEPS = 400
#: Local error of the path per step at most [rad] (step doubling).
FLOW_TOL = 1e-3
#: The first time step, and the smallest, in units of the stiffness scale's time
#: (1 / (k size^2 + |T| size) with unit damping).
FIRST_TIME = 0.1
MIN_TIME = 1e-8
#: A switch of an eyelet's state is located within its step to this [rad]
#: (:func:`_locate`).
EVENT_TOL = 1e-12
#: Evaluations of the switching functions to locate one switch at most.
EVENT_MAXIT = 60


class Fall(NamedTuple):
    """The end of a fall (:func:`fall_path`)."""

    #: the pose where the motion ended
    a: FloatArray
    #: (2, n) the slip direction of every eyelet there
    sign: np.ndarray
    #: the stops it lands on
    stops: tuple[Stop, ...]
    #: whether it settled (not: bodies about to meet, or not settled in MAX_STEPS)
    landed: bool
    #: compliant cables: the friction state there with the fall's stick states
    #: (:class:`~tenstack.statics.fall_stick.Sticking`); None for inextensible cables
    state: FrictionState | None = None


def fall_path(m: StackModel, ey: Eyelets, fs: FrictionState, a0: FloatArray,
              actuator: FloatArray, load: FloatArray, winch: FloatArray | None = None
              ) -> Fall:
    """The fall from a0 (module docstring); not landed: the motion stopped where two
    bodies of different segments are about to meet, or had not settled after
    :data:`MAX_STEPS` (it used to be called landed there, mid-motion).

    Tension control: ``actuator`` the actuators' tensions; ``fs`` the equilibrium
    the fall leaves (its lengths beyond the eyelets give the slip directions).
    Length control with a compliant cable: ``winch`` the commanded (unstretched)
    lengths, the tensions those the cables' stretch gives at every pose of the
    fall (``actuator`` unused). Compliant cables have a stick state in the fall
    (:mod:`tenstack.statics.fall_stick`); an inextensible cable's eyelets slip all the way, each
    the way its cable has moved since the fold.
    """
    n = m.n
    a = np.asarray(a0, float).copy()
    start = beyond(fs.ev.rho)
    sign = np.asarray(fs.sign, np.int64).copy()
    slack = actuator <= 0
    stops = m.stops
    scale = m.stiffness * m.size**2 + float(np.abs(actuator).sum()) * m.size
    sticky = Sticking(m, ey, fs, actuator, load, winch) if ey.compliance else None

    def forces(at: FloatArray) -> tuple[FloatArray, FloatArray]:
        if sticky is not None:
            return sticky.forces(at)
        ch = chain(ey, at, np.zeros((2, n), bool), sign, actuator, np.zeros((2, n)), slack)
        ev = evaluate(m, at, ch.tensions, load)
        return ev.grad, ev.hess + np.einsum("ji,jim->im", ev.drho, ch.dtension)

    def end(at: FloatArray, landed: bool) -> Fall:
        if sticky is None:
            return Fall(at, sign, _on_stops(m, at), landed)
        return Fall(at, sticky.sign.copy(), _on_stops(m, at), landed, sticky.state(at))

    if sticky is not None:
        # the fold's states, consistent along the command, made so along the motion
        sticky.map_states(a, partial(_velocity, a=a, stops=stops))
    h = FIRST_TIME / scale  # the motion's time step (damping c = 1: time per unit c)
    for _ in range(MAX_STEPS):
        r, J = forces(a)
        free = _free(a, r, stops)

        def step(t: float, r: FloatArray = r, J: FloatArray = J, free: np.ndarray = free,
                 a: FloatArray = a) -> tuple[FloatArray, FloatArray, FloatArray]:
            # one step t and two of t/2 of linearly implicit Euler: their difference is
            # the local error of the path (step doubling); the two halves are taken
            d1 = _implicit(J, r, free, t)
            mid = np.clip(a - _implicit(J, r, free, 0.5 * t), -stops, stops)
            r2, J2 = forces(mid)
            d = (a - mid) + _implicit(J2, r2, free, 0.5 * t)
            return np.clip(a - d, -stops, stops), d, d1

        nxt, d, d1 = step(h)
        big = float(np.abs(d).max())
        if (float(np.abs(d - d1).max()) > FLOW_TOL or big > MAX_STEP) and h > MIN_TIME / scale:
            h *= 0.5
            continue
        whole = True
        if sticky is not None:
            # an eyelet's state switches within the step: the step ends at the switch
            def probe(t: float, a: FloatArray = a) -> tuple[float, FloatArray]:
                at = a if t == 0.0 else step(t)[0]
                return _switching(sticky, at, stops), at

            t, at = _locate(probe, h)
            if t < h:
                nxt, whole = at, False
        on = tuple(Stop(int(i), 1 if nxt[i] > 0 else -1)
                   for i in np.flatnonzero(np.abs(nxt) >= stops - 1e-15))
        if len(m.checks.pairs) and not feasible_here(m, nxt, on):
            return end(a, False)  # bodies meet: a descent takes over
        a = nxt
        if sticky is not None:
            sticky.map_states(a, partial(_velocity, a=a, stops=stops), not whole)
        else:
            slid = beyond(evaluate(m, a, np.zeros(2), load).rho) - start
            sign = np.where(slid <= 0, SLIP_IN, SLIP_OUT)
        if whole and big <= STEP_TOL:
            return end(a, True)
        if whole and float(np.abs(d - d1).max()) <= 0.25 * FLOW_TOL:
            h *= 2.0
    # the motion has not settled (an inextensible cable's eyelet chattering: its
    # length beyond it barely moving, where it would stick): a descent finishes it
    return end(a, False)


def _free(a: FloatArray, r: FloatArray, stops: FloatArray) -> np.ndarray:
    """The joints that move: a joint on its stop stays there while the force presses
    it on."""
    at_stop = np.abs(a) >= stops - 1e-15
    return np.asarray(~(at_stop & (np.sign(a) * -r > 0)), bool)


def _velocity(r: FloatArray, a: FloatArray, stops: FloatArray) -> FloatArray:
    """alpha' = -r of the motion (c = 1) at ``a``, the joints held on their stops still."""
    return np.where(_free(a, r, stops), -r, 0.0)


def _switching(sticky: Sticking, a: FloatArray, stops: FloatArray) -> float:
    """The largest switching function of the fall's eyelets at ``a`` (positive: a
    state is contradicted there, :meth:`Sticking.switching`)."""
    s, st = sticky.solve(a)
    g = sticky.switching(s, st, _velocity(st.ev.grad, a, stops))
    return float(g.max()) if g.size else -np.inf


def _locate(probe: Callable[[float], tuple[float, FloatArray]], h: float
            ) -> tuple[float, FloatArray]:
    """The time t <= h of a step at which g (the largest switching function, the
    states held; ``probe(t)``: g and the pose at t) first turns positive, and the
    pose there, located to :data:`EVENT_TOL` rad (regula falsi, Illinois, halving
    where g has no value); h where g(h) <= 0 or g(0) > 0 already (a state the
    mapping left contradicted)."""
    lo, hi = 0.0, h
    (g_lo, p_lo), (g_hi, p_hi) = probe(0.0), probe(h)
    if not g_hi > 0 or g_lo > 0:
        return h, p_hi
    side = 0
    for _ in range(EVENT_MAXIT):
        if float(np.abs(p_hi - p_lo).max()) <= EVENT_TOL:
            break
        if np.isfinite(g_lo) and np.isfinite(g_hi):
            t = hi - g_hi * (hi - lo) / (g_hi - g_lo)
            if not lo < t < hi:
                t = 0.5 * (lo + hi)
        else:
            t = 0.5 * (lo + hi)
        gt, pt = probe(t)
        if gt > 0:
            hi, g_hi, p_hi = t, gt, pt
            if side == 1 and np.isfinite(g_lo):
                g_lo *= 0.5  # Illinois: the end kept twice gets half its weight
            side = 1
        else:
            lo, g_lo, p_lo = t, gt, pt
            if side == -1 and np.isfinite(g_hi):
                g_hi *= 0.5
            side = -1
    return hi, p_hi


def _implicit(J: FloatArray, r: FloatArray, free: np.ndarray, h: float) -> FloatArray:
    """The move of one linearly implicit Euler step of alpha' = -r over time h, the
    joints not ``free`` held: (I / h + J) d = r on the free ones (the whole J, not
    its symmetric part: the motion's own linearisation)."""
    d = np.zeros(r.shape[0])
    if free.any():
        Jf = J[np.ix_(free, free)]
        try:
            d[free] = np.linalg.solve(Jf + np.eye(int(free.sum())) / h, r[free])
        except np.linalg.LinAlgError:
            d[free] = h * r[free]  # I/h + J singular at this h: the explicit step
    return d


def _on_stops(m: StackModel, a: FloatArray) -> tuple[Stop, ...]:
    return tuple(Stop(int(i), 1 if a[i] > 0 else -1)
                 for i in np.flatnonzero(np.abs(a) >= m.stops - 1e-15))
