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

r the equilibrium residual of virtual work, every eyelet slipping the way its
cable has moved since the fold (towards the actuator where the length beyond
it shrank), the segments' stops held (a joint that reaches its stop stays there
while the force presses it on). It is integrated (c = 1; the landing does not
depend on c) by linearly implicit Euler, (I / h + J) delta = r with the full,
non-symmetric Jacobian J, its time step h controlled by step doubling to a
local error of :data:`FLOW_TOL` rad (and a move of :data:`MAX_STEP`): stiff
where the stack is stiff, and Newton's step once h is long near the landing,
but on the motion's own path, so it lands in the basin the motion does. (It
replaced a modified Newton step -(S + c I)^-1 r, S the symmetric part of J and
c the least shift making it positive definite: a descent direction, but not
the motion's path, and a basin of its own.) The motion ends where a step moves
less than :data:`STEP_TOL`; the landing is then solved with its eyelet states by
:func:`tenstack.statics.return_mapping.settle`. Where two bodies of different
segments are about to meet, the motion stops and a descent with the piece
tensions of that pose frozen (which stops at bodies,
:mod:`tenstack.statics.descent`) finishes the fall, off the fold.
"""

from __future__ import annotations

import numpy as np

from tenstack.statics.capstan import Eyelets, beyond, chain
from tenstack.statics.compliance import stretched
from tenstack.statics.contacts import Stop
from tenstack.statics.eyelets import SLIP_IN, SLIP_OUT, FrictionState, Setting, system
from tenstack.statics.model import FloatArray, StackModel, evaluate
from tenstack.statics.solvers import feasible_here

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
#: Newton iterations for a compliant cable's tension at one pose of the fall.
WINCH_MAXIT = 50


def fall_path(m: StackModel, ey: Eyelets, fs: FrictionState, a0: FloatArray,
              actuator: FloatArray, load: FloatArray, winch: FloatArray | None = None
              ) -> tuple[FloatArray, np.ndarray, tuple[Stop, ...], bool]:
    """(landing pose, slip directions (2, n), the stops it lands on, whether it landed)
    of the fall from a0 (module docstring); not landed: the motion stopped where two
    bodies of different segments are about to meet, or had not settled after
    :data:`MAX_STEPS` (it used to be called landed there, mid-motion).

    Tension control: ``actuator`` the actuators' tensions; ``fs`` the equilibrium
    the fall leaves (its lengths beyond the eyelets give the slip directions).
    Length control with a compliant cable: ``winch`` the commanded (unstretched)
    lengths, the tensions those the cables' stretch gives at every pose of the
    fall (:func:`_winch_forces`; ``actuator`` unused).
    """
    n = m.n
    a = np.asarray(a0, float).copy()
    start = beyond(fs.ev.rho)
    sign = np.asarray(fs.sign, np.int64).copy()
    held = np.zeros((2, n), bool)
    slack = actuator <= 0
    stops = m.stops
    scale = m.stiffness * m.size**2 + float(np.abs(actuator).sum()) * m.size
    lam = np.zeros((2, n))
    if winch is not None:
        lam[:, 0] = fs.pieces[:, 0]

    def forces(at: FloatArray) -> tuple[FloatArray, FloatArray]:
        if winch is not None:
            return _winch_forces(m, ey, at, sign, winch, load, lam)
        ch = chain(ey, at, held, sign, actuator, np.zeros((2, n)), slack)
        ev = evaluate(m, at, ch.tensions, load)
        return ev.grad, ev.hess + np.einsum("ji,jim->im", ev.drho, ch.dtension)

    h = FIRST_TIME / scale  # the motion's time step (damping c = 1: time per unit c)
    for _ in range(MAX_STEPS):
        r, J = forces(a)
        at_stop = np.abs(a) >= stops - 1e-15
        # a joint on its stop stays there while the force presses it on
        free = ~(at_stop & (np.sign(a) * -r > 0))
        # one step h and two of h/2 of linearly implicit Euler: their difference is the
        # local error of the path (step doubling); the two halves are taken
        d1 = _implicit(J, r, free, h)
        mid = np.clip(a - _implicit(J, r, free, 0.5 * h), -stops, stops)
        r2, J2 = forces(mid)
        d = (a - mid) + _implicit(J2, r2, free, 0.5 * h)
        big = float(np.abs(d).max())
        if (float(np.abs(d - d1).max()) > FLOW_TOL or big > MAX_STEP) and h > MIN_TIME / scale:
            h *= 0.5
            continue
        nxt = np.clip(a - d, -stops, stops)
        on = tuple(Stop(int(i), 1 if nxt[i] > 0 else -1)
                   for i in np.flatnonzero(np.abs(nxt) >= stops - 1e-15))
        if len(m.checks.pairs) and not feasible_here(m, nxt, on):
            return a, sign, _on_stops(m, a), False  # bodies meet: a descent takes over
        a = nxt
        moved = beyond(evaluate(m, a, np.zeros(2), load).rho) - start
        sign = np.where(moved <= 0, SLIP_IN, SLIP_OUT)
        if big <= STEP_TOL:
            return a, sign, _on_stops(m, a), True
        if float(np.abs(d - d1).max()) <= 0.25 * FLOW_TOL:
            h *= 2.0
    # the motion has not settled (an eyelet's slip direction chattering: its cable's
    # length beyond it barely moving, where it would stick): a descent finishes it
    return a, sign, _on_stops(m, a), False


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


def _winch_forces(m: StackModel, ey: Eyelets, a: FloatArray, sign: np.ndarray,
                  winch: FloatArray, load: FloatArray,
                  lam: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(r, J) at ``a`` of compliant cables held by their winches at the unstretched
    lengths ``winch``, every eyelet slipping by ``sign``: each taut cable's tension
    (its first piece's, ``lam[:, 0]``, updated in place) solves M_0(alpha, T) = L by
    Newton (M_0 falls with T: a root from the last one), a cable shorter than L is
    slack; J is the Schur complement with the tensions following alpha
    (:func:`tenstack.statics.compliance.stretched`)."""
    n = m.n
    taut = evaluate(m, a, np.zeros(2), load).lengths > winch
    held = np.zeros((2, n), bool)
    held[taut, 0] = True
    refs = np.zeros((2, n))
    refs[:, 0] = winch
    s = Setting(ey, held, sign, ~taut, refs, np.zeros(2), load)
    lam[~taut, 0] = 0.0
    k = int(taut.sum())
    for _ in range(WINCH_MAXIT):
        _ch, _ev, r, h, jac, G, (K, _ce) = system(m, s, a, lam, [], np.zeros(0))
        if not k or float(np.abs(h).max()) <= 1e-13 * m.size:
            break
        lam[taut, 0] = np.maximum(lam[taut, 0] - np.linalg.solve(K[n:, n:], h), 0.0)
    return r, stretched(ey, K, jac, G)[0]


def _on_stops(m: StackModel, a: FloatArray) -> tuple[Stop, ...]:
    return tuple(Stop(int(i), 1 if a[i] > 0 else -1)
                 for i in np.flatnonzero(np.abs(a) >= m.stops - 1e-15))
