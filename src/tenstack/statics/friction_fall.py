"""A snap-through with eyelet friction: the fall, as the motion of a non-gradient system.

Past a fold of a friction branch the mechanism moves fast to another
equilibrium. Without friction that is a descent of Pi
(:mod:`tenstack.statics.descent`). With friction the forces are not a
gradient (the capstan factors depend on alpha), and a fold of the friction
branch need not be a fold of Pi with the piece tensions frozen (the frozen
problem can still have a minimum where the branch folds), so the fall is
followed as a damped motion instead: every eyelet slipping the way its cable
moves (towards the actuator where the length beyond it shrinks), the pose
moves by

    delta alpha = -(S + c I)^-1 r(alpha),

r the equilibrium residual of virtual work, S the symmetric part of its
Jacobian and c >= 0 the least shift that makes S + c I positive definite (a
modified Newton step: a descent direction of the motion, never towards an
unstable equilibrium), the step at most :data:`MAX_STEP` rad, the segments'
stops held (a joint that reaches its stop stays there). The motion ends where
the step is below :data:`STEP_TOL`; the landing is then solved with its
eyelet states by :func:`tenstack.statics.friction.settle`. Where two bodies of
different segments are about to meet, the motion stops and a descent with the
piece tensions of that pose frozen (which stops at bodies,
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
#: Steps of the fall at most.
MAX_STEPS = 300
#: Newton iterations for a compliant cable's tension at one pose of the fall.
WINCH_MAXIT = 50


def fall_path(m: StackModel, ey: Eyelets, fs: FrictionState, a0: FloatArray,
              actuator: FloatArray, load: FloatArray, winch: FloatArray | None = None
              ) -> tuple[FloatArray, np.ndarray, tuple[Stop, ...], bool]:
    """(landing pose, slip directions (2, n), the stops it lands on, whether it landed)
    of the fall from a0 (module docstring); not landed: the motion stopped where two
    bodies of different segments are about to meet.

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
    for _ in range(MAX_STEPS):
        if winch is None:
            ch = chain(ey, a, held, sign, actuator, np.zeros((2, n)), slack)
            ev = evaluate(m, a, ch.tensions, load)
            r = ev.grad
            J = ev.hess + np.einsum("ji,jim->im", ev.drho, ch.dtension)
        else:
            r, J = _winch_forces(m, ey, a, sign, winch, load, lam)
        S = 0.5 * (J + J.T)
        at_stop = np.abs(a) >= stops - 1e-15
        # a joint on its stop stays there while the force presses it on
        fixed = at_stop & (np.sign(a) * -r > 0)
        free = ~fixed
        d = np.zeros(n)
        if free.any():
            Sf = S[np.ix_(free, free)]
            w = float(np.linalg.eigvalsh(Sf)[0])
            c = max(0.0, -2.0 * w) + 1e-6 * scale
            d[free] = np.linalg.solve(Sf + c * np.eye(int(free.sum())), r[free])
        big = float(np.abs(d).max())
        if big > MAX_STEP:
            d *= MAX_STEP / big
        nxt = np.clip(a - d, -stops, stops)
        on = tuple(Stop(int(i), 1 if nxt[i] > 0 else -1)
                   for i in np.flatnonzero(np.abs(nxt) >= stops - 1e-15))
        if len(m.checks.pairs) and not feasible_here(m, nxt, on):
            return a, sign, _on_stops(m, a), False  # bodies meet: a descent takes over
        a = nxt
        moved = beyond(evaluate(m, a, np.zeros(2), load).rho) - start
        sign = np.where(moved <= 0, SLIP_IN, SLIP_OUT)
        if big <= STEP_TOL:
            break
    return a, sign, _on_stops(m, a), True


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
