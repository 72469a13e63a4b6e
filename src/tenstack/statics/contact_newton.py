"""The solvers with contacts: Newton on the KKT system with cables, stops and touches.

The contact counterpart of :mod:`tenstack.statics.solvers`: a contact (a joint
stop, two bodies touching) is a unilateral constraint like a taut cable, so the
same Newton on the KKT system takes the active contacts' gradients as further
rows, and an active set adds the contacts a step crosses and releases the ones
whose force would pull. :func:`feasible_here` is the check that lets a solve
which ignored contacts keep its result.
"""

from __future__ import annotations

import numpy as np

from tenstack.kinematics.clearance import feature_valid, smallest_gap, touching
from tenstack.statics.contacts import (
    ACTIVATE_RTOL,
    Constraint,
    Touch,
    evaluate_constraints,
    stops_crossed,
)
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import FloatArray, StackModel, evaluate, in_range
from tenstack.statics.solvers import (
    ACTIVE_SET_ROUNDS,
    NEWTON_MAX_STEP,
    NEWTON_MAXIT,
    Solved,
    State,
    gradient_tolerance,
    kkt_step,
)


def feasible_here(m: StackModel, a: FloatArray, held: tuple[Constraint, ...] = ()) -> bool:
    """No stop crossed and no gap between bodies of different segments below c (to the
    activation tolerance): a solve that ignored contacts may keep its result. The
    ``held`` contacts are not checked (a descent keeps them and restores them)."""
    # an angle's tolerance is in radians, a gap's scales with the design
    if stops_crossed(m, a, held, ACTIVATE_RTOL):
        return False
    tol = ACTIVATE_RTOL * m.size
    skip = np.array(sorted({c.feature.pair for c in held if isinstance(c, Touch)}), np.int64)
    return smallest_gap(m.checks, a, skip) >= m.clearance - tol


def newton_contact(m: StackModel, a: FloatArray, lam: FloatArray, active: tuple[int, ...],
                   cmd: FloatArray, load: FloatArray, cons: tuple[Constraint, ...],
                   mu: FloatArray, length: bool, maxit: int = NEWTON_MAXIT,
                   max_step: float = NEWTON_MAX_STEP) -> Solved:
    """Newton on the KKT system with the taut cables (length control) and contacts fixed.

    Unknowns: alpha, the tensions of the taut cables (length control; in
    tension control ``lam`` are the given tensions) and the contact forces mu.
    An iterate that crosses a stop lands on it, and the stop joins the contacts
    (a bound-constrained Newton): rho is not differentiable past a zero-length
    piece, so Newton must not step through one.
    """
    act = list(active)
    ka = len(act) if length else 0
    lam = np.where(np.isin(np.arange(2), act), lam, 0.0) if length else lam.copy()
    a = a.copy()
    con = list(cons)
    mus = np.asarray(mu, dtype=float).copy()
    for s in stops_crossed(m, a, con, 0.0):
        a[s.segment] = s.side * m.stops[s.segment]
        con.append(s)
        mus = np.append(mus, 0.0)
    ltol = 1e-13 * m.size
    with np.errstate(over="ignore", invalid="ignore"):
        return _newton_contact(m, a, lam, act, ka, cmd, load, con, mus, length, active, maxit,
                               max_step, ltol)


def _newton_contact(m: StackModel, a: FloatArray, lam: FloatArray, act: list[int], ka: int,
                    cmd: FloatArray, load: FloatArray, con: list[Constraint], mus: FloatArray,
                    length: bool, active: tuple[int, ...], maxit: int, max_step: float,
                    ltol: float) -> Solved:
    for _ in range(maxit):
        ev = evaluate(m, a, lam, load)
        ce = evaluate_constraints(m, con, a)
        r = ev.grad - ce.grad.T @ mus
        h = np.concatenate([ev.lengths[act] - cmd[act] if length else np.zeros(0), ce.g])
        tol = gradient_tolerance(m, lam, load) + 1e-13 * float(np.abs(mus).sum()) * m.size
        if float(np.abs(r).max()) <= tol and (h.size == 0 or float(np.abs(h).max()) <= ltol):
            return State(a, lam, active, ev, tuple(con), mus, ce)
        hess = ev.hess - np.einsum("k,kij->ij", mus, ce.hess)
        rows = np.vstack([ev.drho[act] if length else np.zeros((0, m.n)), ce.grad])
        d = kkt_step(hess, rows, np.concatenate([r, h]), max_step)
        if isinstance(d, Failure):
            return d
        a = a - d[:m.n]
        if ka:
            lam = lam.copy()
            lam[act] -= d[m.n:m.n + ka]
        mus = mus + d[m.n + ka:]
        for s in stops_crossed(m, a, con, 0.0):
            a[s.segment] = s.side * m.stops[s.segment]
            con.append(s)
            mus = np.append(mus, 0.0)
        if not in_range(a):
            return Failure(Reason.LEFT_RANGE, "left the joint range |alpha| < pi")
    return Failure(Reason.NOT_CONVERGED, "Newton did not converge")


def solve_contact(m: StackModel, a: FloatArray, ref: FloatArray, lam: FloatArray,
                  active: tuple[int, ...], cmd: FloatArray, load: FloatArray,
                  cons: tuple[Constraint, ...], mu: FloatArray, length: bool,
                  maxit: int = NEWTON_MAXIT) -> Solved:
    """The active-set loop over cables (length control) and contacts together.

    Cables and contacts that would push are dropped (negative multiplier),
    cables that would stretch are added, stops and touches between bodies of
    different segments that a solution crosses are added (the touching feature
    found from the feasible pose ``ref``), a vertex that slides past its edge's
    end touches that end instead.
    """
    act, con, mus = tuple(sorted(active)) if length else (), tuple(cons), np.asarray(mu, float)
    # the sets Newton was started with, and with the sets it came back with: Newton
    # adds the stops an iterate crosses, so a set started again from the pose on
    # such a stop (its force pulled, it was released) is not yet a cycle
    tried: set[tuple[object, ...]] = set()
    seen: set[tuple[object, ...]] = set()
    tol = ACTIVATE_RTOL * m.size
    P_ref = m.bodies.positions(ref) if len(m.checks.pairs) else None
    for _ in range(4 * ACTIVE_SET_ROUNDS):
        key = (act, frozenset(c.key for c in con))
        tried.add(key)
        res = newton_contact(m, a, lam, act, cmd, load, con, mus, length, maxit=maxit)
        if isinstance(res, Failure):
            if length and len(act) < 2:
                nxt = tuple(sorted(act + tuple(sorted({0, 1} - set(act)))[:1]))
                if (nxt, key[1]) not in tried:
                    act = nxt
                    continue
            return res
        st = res
        back = (key, st.active, frozenset(c.key for c in st.contacts))
        if back in seen:
            return Failure(Reason.DEGENERATE, "active set cycles (degenerate command)")
        seen.add(back)
        scale = m.stiffness * m.size + float(np.abs(st.lam).sum()) + float(np.abs(st.mu).sum())
        lt = 1e-12 * scale
        neg = [j for j in (st.active if length else ()) if st.lam[j] < -lt]
        negc = [k for k in range(len(st.contacts)) if st.mu[k] < -lt]
        over = [j for j in range(2) if length and j not in st.active
                and st.ev.lengths[j] > cmd[j] + 1e-10 * m.size]
        con, mus, act, a, lam = st.contacts, st.mu, st.active if length else (), st.a, st.lam
        if negc:
            k = min(negc, key=lambda i: st.mu[i])
            con = con[:k] + con[k + 1:]
            mus = np.delete(mus, k)
            continue
        if neg:
            j = min(neg, key=lambda i: st.lam[i])
            act = tuple(i for i in act if i != j)
            continue
        if over:
            j = max(over, key=lambda i: st.ev.lengths[i] - cmd[i])
            act = tuple(sorted((*act, j)))
            continue
        if P_ref is not None:
            P = m.bodies.positions(st.a)
            slid = tuple(Touch(feature_valid(c.feature, P)) if isinstance(c, Touch) else c
                         for c in con)
            if any(x.key != y.key for x, y in zip(slid, con, strict=True)):
                con = slid
                continue
            if smallest_gap(m.checks, st.a) < m.clearance - tol:
                on = {c.key for c in con}
                new = [t for t in (Touch(f) for f in touching(m.checks, P_ref, P, m.clearance,
                                                              tol)) if t.key not in on]
                if new:
                    con = (*con, *new)
                    mus = np.concatenate([mus, np.zeros(len(new))])
                    continue
                return Failure(Reason.DEGENERATE, "bodies pass through each other and no "
                               "contact feature holds them")
        return State(st.a, np.where(st.lam < 0, 0.0, st.lam) if length else st.lam,
                     st.active, st.ev, st.contacts, np.where(st.mu < 0, 0.0, st.mu), st.cev)
    return Failure(Reason.DEGENERATE, "no consistent set of taut cables and contacts")
