"""Stalls: where the commanded lengths leave the reach of every nearby pose.

In length control the cables are inextensible. Along a command path u(s) the
tracked equilibrium can come to a pose a* where the gradients of its active
constraints phi_k <= 0 (taut cables L_j - c_j(s), contacts -g_k) become
positively dependent,

    sum_k nu_k grad phi_k(a*) = 0,   nu >= 0,  sum nu = 1,

so the cable tensions grow without bound as s -> s* (the KKT matrix turns
singular while the reduced Hessian stays positive: not a fold of the energy).
If moreover nu.phi has a strict local minimum at a* (its Hessian positive
definite on the motions that keep the active constraints to first order) and
the path tightens them, d(nu.phi)/ds > 0, then for s > s* every pose near a*
violates a constraint: nu.phi(a, s) >= (s - s*) d(nu.phi)/ds > 0 there. The
mechanism cannot follow the command without stretching a cable; the motors
stall. It does not fall anywhere either: a descent to a far pose would pass
through poses that stretch a cable, so a stall is not a snap-through.

The stall point solves phi(a, s) = 0, B(a)^T nu = 0, sum nu = 1 (B the
gradients of the active constraints; n + k + 1 equations in a, nu, s), here
by Newton from the last tracked state, its multipliers giving nu (they grow
along nu as the stall nears). The continuation aims its last steps at s*
(:mod:`tenstack.statics.continuation`) and ends there without a descent.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tenstack.statics.contacts import evaluate_constraints
from tenstack.statics.model import FloatArray, StackModel, evaluate, in_range
from tenstack.statics.solvers import State

#: Newton iterations of the stall locator.
STALL_MAXIT = 20
#: Relative tolerance of the certificate's signs (nu >= 0, the curvature, the rate).
CERTIFY_RTOL = 1e-9


@dataclass(frozen=True)
class Stall:
    """A certified stall at path parameter ``s``, pose ``a``, with the dependence ``nu``
    of the active constraints (taut cables first, then contacts, as in :meth:`State.rows`)."""

    s: float
    a: FloatArray
    nu: FloatArray


def _system(m: StackModel, st: State, a: FloatArray, s: float, c0: FloatArray,
            dc: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """phi (k,), their gradients B (k, n), Hessians (k, n, n) and rates d phi/ds (k,)."""
    act = list(st.active)
    ev = evaluate(m, a, np.zeros(2), np.zeros(3))
    phi = ev.lengths[act] - c0[act] - s * dc[act]
    grad = ev.drho[act]
    hess = np.array([np.diag(ev.d2rho[j]) for j in act]).reshape(len(act), m.n, m.n)
    rate = -dc[act]
    if st.contacts:
        ce = evaluate_constraints(m, st.contacts, a)
        phi = np.concatenate([phi, -ce.g])
        grad = np.vstack([grad, -ce.grad])
        hess = np.concatenate([hess, -ce.hess])
        rate = np.concatenate([rate, np.zeros(len(st.contacts))])
    return phi, grad, hess, rate


def locate_stall(m: StackModel, st: State, s0: float, c0: FloatArray, dc: FloatArray,
                 radius: float) -> Stall | None:
    """The certified stall near ``st`` (the equilibrium at s0 of the path c0 + s dc of
    the commanded lengths), or None: no stall within ``radius`` [rad] of st, or one
    that is not certified (see the module docstring)."""
    k = len(st.active) + len(st.contacts)
    if k == 0 or not np.any(dc[list(st.active)] < 0):
        return None  # nothing is reeled in: the path cannot tighten into a stall
    nu = np.concatenate([st.lam[list(st.active)], st.mu]) if st.contacts \
        else st.lam[list(st.active)].copy()
    if not float(nu.sum()) > 0:
        return None
    nu = nu / float(nu.sum())
    a, s, n = st.a.copy(), float(s0), m.n
    ltol = 1e-13 * m.size
    with np.errstate(all="ignore"):
        for _ in range(STALL_MAXIT):
            phi, B, H, rate = _system(m, st, a, s, c0, dc)
            res = B.T @ nu
            if float(np.abs(phi).max()) <= ltol and \
                    float(np.abs(res).max()) <= 1e-12 * (1.0 + float(np.abs(B).max())):
                return _certified(m, a, s, nu, B, H, rate)
            J = np.zeros((k + n + 1, k + n + 1))
            J[:k, :n], J[:k, -1] = B, rate
            J[k:k + n, :n] = np.einsum("k,kij->ij", nu, H)
            J[k:k + n, n:n + k] = B.T
            J[-1, n:n + k] = 1.0
            try:
                dx = np.linalg.solve(J, -np.concatenate([phi, res, [float(nu.sum()) - 1.0]]))
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(dx)):
                return None
            a, nu, s = a + dx[:n], nu + dx[n:n + k], s + float(dx[-1])
            if not in_range(a) or float(np.abs(a - st.a).max()) > radius:
                return None
    return None


def _certified(m: StackModel, a: FloatArray, s: float, nu: FloatArray, B: FloatArray,
               H: FloatArray, rate: FloatArray) -> Stall | None:
    """The stall if nu >= 0, nu.phi is strictly minimal at a on the motions that keep the
    active constraints to first order, and the path tightens them; else None."""
    k = B.shape[0]
    if float(nu.min()) <= CERTIFY_RTOL:
        return None  # every active constraint takes part in the dependence (else: fewer rows)
    _u, sv, vt = np.linalg.svd(B)
    if k >= 2 and sv[k - 2] <= 1e-6 * sv[0]:
        return None  # more than one dependence: not the fold of one constraint set
    Z = vt[k - 1:].T  # the null space of B at the stall (rank k - 1)
    curv = float(np.linalg.eigvalsh(Z.T @ np.einsum("k,kij->ij", nu, H) @ Z)[0])
    if curv <= CERTIFY_RTOL * m.size or float(nu @ rate) <= CERTIFY_RTOL * float(
            np.abs(rate).max()):
        return None
    return Stall(s, a, nu)


def stall_predictor(stall: Stall, a: FloatArray, s: float, s_new: float) -> FloatArray:
    """The pose at s_new on the branch through ``a`` at s that ends at the stall:
    near it a(s) = a* + (a - a*) sqrt((s* - s_new) / (s* - s)) to leading order
    (the feasible set shrinks to a* like a parabola's section)."""
    room = stall.s - s
    frac = np.sqrt(max(stall.s - s_new, 0.0) / room) if room > 0 else 0.0
    return np.asarray(stall.a + (a - stall.a) * frac)


def refit_multipliers(m: StackModel, st: State, a: FloatArray, load: FloatArray) -> State:
    """``st`` with the multipliers of its active constraints fitted at pose ``a`` (least
    squares of stationarity): towards a stall they grow like 1/sqrt(s* - s), faster
    than a Newton warm-started with the last ones can follow."""
    act = list(st.active)
    ev = evaluate(m, a, np.zeros(2), load)
    rows = ev.drho[act]
    if st.contacts:
        rows = np.vstack([rows, -evaluate_constraints(m, st.contacts, a).grad])
    nu = np.linalg.lstsq(rows.T, -ev.grad, rcond=None)[0]
    lam = st.lam.copy()
    lam[act] = nu[:len(act)]
    return State(st.a, lam, st.active, st.ev, st.contacts, np.asarray(nu[len(act):], dtype=float),
                 st.cev)
