"""The minimum the mechanism falls into: a descent that never passes through a body.

Where the tracked equilibrium ends (a snap-through) or the mechanism is released
at a pose, it moves downhill in its potential until it comes to rest. A general
minimiser may jump through bodies (and a pose beyond them need not overlap
anything any more: a stack curled through its own base plate); this descent
moves in short steps and stops at every constraint it meets on the way:

* the objective is Pi with the commanded tensions (tension control) or
  E - F.p - M theta (length control, the cables L_j <= c_j being constraints);
* each step is a Newton step in the motions the active constraints allow
  (the reduced Hessian made positive definite by its eigenvalues' moduli,
  which also leaves a saddle), plus a Gauss-Newton step back onto the active
  constraints, at most :data:`DESCENT_STEP` rad, with a backtracking line
  search on Pi plus a penalty on the active constraints;
* a step that reaches a stop ends on it; one that brings two bodies of
  different segments closer than c, or stretches a slack cable, is bisected
  to the first contact, which becomes active;
* a constraint whose multiplier would be negative (it would pull) is released.

At the end the active-set Newton of :func:`~tenstack.statics.contact_newton.solve_contact`
polishes the point to the KKT conditions.
"""

from __future__ import annotations

import numpy as np

from tenstack.kinematics.clearance import smallest_gap, touching
from tenstack.statics.contact_newton import solve_contact
from tenstack.statics.contacts import (
    ACTIVATE_RTOL,
    Constraint,
    Stop,
    Touch,
    evaluate_constraints,
    stops_crossed,
)
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import FloatArray, StackModel, evaluate, in_range
from tenstack.statics.solvers import Solved, gradient_tolerance

#: Largest joint move of one descent step [rad]: the fall is followed, not jumped.
DESCENT_STEP = 0.1
#: Iterations of one descent.
DESCENT_MAXIT = 400
#: Bisections that locate a contact met within one step.
CONTACT_BISECTIONS = 40


def descend(m: StackModel, a0: FloatArray, cmd: FloatArray, load: FloatArray, length: bool,
            cons0: tuple[Constraint, ...] = ()) -> Solved:
    """The local minimum reached from a0 (see the module docstring).

    ``cmd``: the tensions (tension control; (2, n) piece tensions held fixed
    with eyelet friction) or the commanded lengths (length control); ``cons0``:
    contacts active at a0.
    """
    a = np.array(a0, dtype=float)
    cons = list(cons0)
    for s in stops_crossed(m, a, cons, 0.0):
        a[s.segment] = s.side * m.stops[s.segment]
        cons.append(s)
    tau = np.zeros(2) if length else np.asarray(cmd, dtype=float)
    ltol = 1e-10 * m.size
    act: list[int] = [j for j in (0, 1) if length and
                      evaluate(m, a, tau, load).lengths[j] >= cmd[j] - ltol]
    tol_g = 1e3 * gradient_tolerance(m, tau, load)
    mu = np.zeros(len(cons))
    lam = np.zeros(2)
    dropped: list[FloatArray] = []  # gradients of phi of the constraints just released
    for _ in range(DESCENT_MAXIT):
        ev = evaluate(m, a, tau, load)
        ce = evaluate_constraints(m, cons, a)
        # rows of the active constraints phi <= 0: cables L_j - c_j, contacts -g_k
        B = np.vstack([ev.drho[act], -ce.grad])
        phi = np.concatenate([ev.lengths[act] - cmd[act] if act else np.zeros(0), -ce.g])
        nu = (np.linalg.lstsq(B.T, -ev.grad, rcond=None)[0] if len(B) else np.zeros(0))
        slack = [i for i in range(len(nu)) if nu[i] < -1e-9 * (m.stiffness * m.size + 1.0)
                 and phi[i] <= ltol]
        if slack:
            k = min(slack, key=lambda i: nu[i])
            dropped.append(B[k])
            if k < len(act):
                del act[k]
            else:
                del cons[k - len(act)]
            continue
        lam = np.zeros(2)
        lam[act] = np.maximum(nu[:len(act)], 0.0)
        mu = np.maximum(nu[len(act):], 0.0)
        grad_l = ev.grad + B.T @ np.maximum(nu, 0.0)
        hess = evaluate(m, a, tau + lam if length else tau, load).hess - \
            np.einsum("k,kij->ij", mu, ce.hess)
        if len(B):
            q, _r = np.linalg.qr(B.T, mode="complete")
            Z = q[:, np.linalg.matrix_rank(B):]
        else:
            Z = np.eye(m.n)
        red = Z.T @ grad_l
        if (red.size == 0 or float(np.abs(red).max()) <= tol_g) and \
                (phi.size == 0 or float(phi.max()) <= ltol):
            break
        d = np.zeros(m.n)
        if red.size:
            w, V = np.linalg.eigh(Z.T @ hess @ Z)
            floor = 1e-6 * (m.stiffness * m.size**2 + float(np.abs(tau).sum()) * m.size)
            d = -Z @ (V @ ((V.T @ red) / np.maximum(np.abs(w), floor)))
        if any(float(row @ d) > 0 for row in dropped):
            # the Newton step would go back into a constraint just released: the
            # projected steepest descent leaves it (its multiplier was negative)
            d = -Z @ red
        if len(B):
            d = d - np.linalg.pinv(B) @ phi
        big = float(np.abs(d).max())
        if big > DESCENT_STEP:
            d *= DESCENT_STEP / big
        step = _line_search(m, a, d, tau, cmd, load, act, cons, float(np.abs(nu).sum()) + 1.0)
        if step is None:
            break
        a, hit = _advance(m, a, step, tau, cmd, load, act, cons, length)
        dropped = []
        if isinstance(hit, int):
            act.append(hit)
        elif hit is not None:
            cons.append(hit)
        if not in_range(a):
            return Failure(Reason.LEFT_RANGE, "no local minimum with every |alpha| < pi")
    mus = np.zeros(len(cons))
    mus[:len(mu)] = mu[:len(cons)]
    st = solve_contact(m, a, a, lam if length else tau, tuple(sorted(act)), cmd, load,
                       tuple(cons), mus, length, maxit=100)
    if isinstance(st, Failure):
        return st.within(suffix=" after descent")
    return st


def _merit(m: StackModel, a: FloatArray, tau: FloatArray, cmd: FloatArray, load: FloatArray,
           act: list[int], cons: list[Constraint], rho: float) -> float:
    ev = evaluate(m, a, tau, load)
    pen = float(np.abs(ev.lengths[act] - cmd[act]).sum()) if act else 0.0
    if cons:
        pen += float(np.abs(evaluate_constraints(m, cons, a).g).sum())
    return ev.pi + rho * pen


def _line_search(m: StackModel, a: FloatArray, d: FloatArray, tau: FloatArray,
                 cmd: FloatArray, load: FloatArray, act: list[int], cons: list[Constraint],
                 rho: float) -> FloatArray | None:
    """A step t d (t = 1, 1/2, ...) that lowers the merit; None when none does."""
    f0 = _merit(m, a, tau, cmd, load, act, cons, rho)
    t = 1.0
    for _ in range(30):
        if _merit(m, a + t * d, tau, cmd, load, act, cons, rho) < f0:
            return np.asarray(t * d)
        t *= 0.5
    return None


def _advance(m: StackModel, a: FloatArray, d: FloatArray, tau: FloatArray, cmd: FloatArray,
             load: FloatArray, act: list[int], cons: list[Constraint],
             length: bool) -> tuple[FloatArray, Constraint | int | None]:
    """a + d, cut at the first stop, touch or stretched cable met on the way (returned)."""
    on = {c.key for c in cons}
    t_stop, stop = 1.0, None
    for i in range(m.n):
        for side in (1, -1):
            if Stop(i, side).key in on or side * d[i] <= 0:
                continue
            t = (m.stops[i] - side * a[i]) / (side * d[i])
            if 0 <= t < t_stop:
                t_stop, stop = t, Stop(i, side)
    tol = ACTIVATE_RTOL * m.size

    held = {c.feature.pair for c in cons if isinstance(c, Touch)}
    skip = np.array(sorted(held), np.int64)

    def bad(x: FloatArray) -> bool:
        # pairs held by an active touch are kept on it by the restoration step
        if length and any(evaluate(m, x, tau, load).lengths[j] > cmd[j] + tol
                          for j in (0, 1) if j not in act):
            return True
        return smallest_gap(m.checks, x, skip) < m.clearance - tol

    end = a + t_stop * d
    if stop is not None:
        end[stop.segment] = stop.side * m.stops[stop.segment]
    if not bad(end):
        return end, stop
    lo, hi = 0.0, t_stop
    for _ in range(CONTACT_BISECTIONS):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if bad(a + mid * d) else (mid, hi)
    before, after = a + lo * d, a + hi * d
    if length:
        over = [j for j in (0, 1) if j not in act
                and evaluate(m, after, tau, load).lengths[j] > cmd[j] + tol]
        if over:
            return before, over[0]
    # the side of each feature from the step's start: at ``before`` the bodies are
    # too close for the sign of a normal distance to be sure
    new = [t for t in (Touch(f) for f in touching(m.checks, m.bodies.positions(a),
                                                  m.bodies.positions(after), m.clearance, tol))
           if t.key not in on]
    return before, (new[0] if new else None)
