"""The solvers: Newton on grad Pi = 0, Newton on the KKT system, the active set, descents.

A :class:`State` is (alpha, multipliers, active set) with its evaluation. For
tension control the multipliers are the commanded tensions and the active set
is empty; for length control they are the KKT multipliers of the taut cables
(the cable tensions), the active set those taut cables. The active set is the
door for further unilateral constraints (a contact is a constraint that can go
slack like a cable; their solvers are in :mod:`tenstack.statics.contact_newton`).
Every solver returns a :class:`State` or a
:class:`~tenstack.statics.failures.Failure`; stability is decided apart
(:mod:`tenstack.statics.stability`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tenstack.model.stack import segment_names
from tenstack.statics.contacts import Constraint, ConstraintEval
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import ALPHA_LIMIT, Eval, FloatArray, StackModel, evaluate, in_range

if TYPE_CHECKING:
    from scipy.optimize import OptimizeResult

#: Newton iterations of one solve (the continuation's corrector uses fewer).
NEWTON_MAXIT = 30
#: Largest Newton step [rad]: keeps Newton local, a warm start must not wander off.
NEWTON_MAX_STEP = 0.5
#: Attempts of the active-set loop; four sets of taut cables exist, so it cycles before.
ACTIVE_SET_ROUNDS = 8


_NONE = np.zeros(0)


@dataclass(frozen=True)
class State:
    """A pose ``a`` with multipliers ``lam``, the ``active`` (taut) cables and ``ev``;
    the active ``contacts`` with their forces ``mu`` and evaluation ``cev``."""

    a: FloatArray
    lam: FloatArray
    active: tuple[int, ...]
    ev: Eval
    contacts: tuple[Constraint, ...] = ()
    mu: FloatArray = field(default_factory=lambda: _NONE)
    cev: ConstraintEval | None = None

    @property
    def touching(self) -> frozenset[tuple[object, ...]]:
        """The keys of the active contacts (to compare two states)."""
        return frozenset(c.key for c in self.contacts)

    def rows(self) -> FloatArray:
        """Gradients of the active constraints (taut cables, then contacts), (k, n)."""
        cab = self.ev.drho[list(self.active)]
        if self.cev is None or not self.contacts:
            return np.asarray(cab)
        return np.vstack([cab, self.cev.grad])

    def hessian(self) -> FloatArray:
        """The Hessian of the Lagrangian: Hess Pi - sum mu_k Hess g_k."""
        if self.cev is None or not self.contacts:
            return self.ev.hess
        return np.asarray(self.ev.hess - np.einsum("k,kij->ij", self.mu, self.cev.hess))

    def jacobian(self) -> FloatArray | None:
        """The Jacobian of the equilibrium residual where it is not symmetric (a
        non-gradient system, :class:`~tenstack.statics.eyelets.FrictionState`);
        None for a gradient system, whose Hessian is the whole story."""
        return None


Solved = State | Failure

_FOLDS_FLAT = Failure(Reason.LEFT_RANGE, "no local minimum with every |alpha| < pi (folds flat)")


def gradient_tolerance(m: StackModel, tau: FloatArray, load: FloatArray) -> float:
    """Convergence tolerance on |grad Pi|: 1e-13 of its natural scale."""
    scale = m.stiffness * m.size**2 + float(np.abs(tau).sum() + np.abs(load[:2]).sum()) * m.size
    return 1e-13 * (scale + abs(float(load[2])))


def zero_length(m: StackModel, ev: Eval, rel: float = 1e-9) -> Failure | None:
    """Why the smooth model fails here, if a cable piece has (nearly) zero length."""
    if np.all(np.isfinite(ev.drho)) and ev.rho.min() > rel * m.size:
        return None
    i, j = (int(v) for v in np.unravel_index(int(np.argmin(ev.rho)), ev.rho.shape))
    return Failure(Reason.ZERO_LENGTH, f"zero-length cable piece (loop {i + 1} of segment "
                   f"{segment_names(m.n)[j]}): rho' is singular there")


def kkt_matrix(hess: FloatArray, rows: FloatArray) -> FloatArray:
    """[[H, A^T], [A, 0]] for the constraint gradients ``rows`` (A)."""
    n, k = hess.shape[0], rows.shape[0]
    kkt = np.zeros((n + k, n + k))
    kkt[:n, :n] = hess
    kkt[:n, n:] = rows.T
    kkt[n:, :n] = rows
    return kkt


def kkt_step(hess: FloatArray, rows: FloatArray, rhs: FloatArray,
             max_step: float) -> FloatArray | Failure:
    """The Newton step d of [[H, A^T], [A, 0]] d = rhs (A: the constraint gradients
    ``rows``), scaled as a whole so that its alpha part moves at most ``max_step``;
    a failure where the matrix is singular (no step, or not a finite one)."""
    n = hess.shape[0]
    singular = Failure(Reason.SINGULAR_HESSIAN,
                       "singular KKT matrix" if len(rows) else "singular Hessian")
    try:
        d = np.linalg.solve(kkt_matrix(hess, rows), rhs)
    except np.linalg.LinAlgError:
        return singular
    if not np.all(np.isfinite(d)):
        return singular
    big = float(np.abs(d[:n]).max())
    if big > max_step:
        d *= max_step / big
    return np.asarray(d)


def newton_tension(m: StackModel, a: FloatArray, tau: FloatArray, load: FloatArray,
                   maxit: int = NEWTON_MAXIT, max_step: float = NEWTON_MAX_STEP) -> Solved:
    """Newton on grad Pi = 0 (finds any stationary point; stability is checked apart)."""
    tol = gradient_tolerance(m, tau, load)
    for _ in range(maxit):
        ev = evaluate(m, a, tau, load)
        bad = zero_length(m, ev)
        if bad:
            return bad
        gn = float(np.abs(ev.grad).max())
        if gn <= tol:
            return State(a, tau, (), ev)
        da = kkt_step(ev.hess, np.zeros((0, m.n)), ev.grad, max_step)
        if isinstance(da, Failure):
            return da
        if float(np.abs(da).max()) < 1e-15 and gn <= 1e3 * tol:  # stalled at rounding level
            return State(a, tau, (), ev)
        a = a - da
    return Failure(Reason.NOT_CONVERGED, "Newton did not converge")


def newton_kkt(m: StackModel, a: FloatArray, lam: FloatArray, active: tuple[int, ...],
               cmd: FloatArray, load: FloatArray, maxit: int = NEWTON_MAXIT,
               max_step: float = NEWTON_MAX_STEP) -> Solved:
    """Newton on the KKT system of length control for a fixed active set."""
    act = list(active)
    k = len(act)
    lam = np.where(np.isin(np.arange(2), act), lam, 0.0)
    tol = gradient_tolerance(m, lam, load)
    ltol = 1e-13 * m.size
    for _ in range(maxit):
        ev = evaluate(m, a, lam, load)
        bad = zero_length(m, ev)
        if bad:
            return bad
        rc = ev.lengths[act] - cmd[act]
        gn = float(np.abs(ev.grad).max())
        if gn <= tol and (k == 0 or float(np.abs(rc).max()) <= ltol):
            return State(a, lam, active, ev)
        # rows: grad L_j for active j
        d = kkt_step(ev.hess, ev.drho[act], np.concatenate([ev.grad, rc]), max_step)
        if isinstance(d, Failure):
            return d
        a = a - d[:m.n]
        lam = lam.copy()
        lam[act] -= d[m.n:]
        tol = gradient_tolerance(m, lam, load)
    return Failure(Reason.NOT_CONVERGED, "Newton did not converge")


def solve_active_set(m: StackModel, a: FloatArray, lam: FloatArray, active: tuple[int, ...],
                     cmd: FloatArray, load: FloatArray, maxit: int = NEWTON_MAXIT) -> Solved:
    """Active-set Newton: add violated cables, drop cables that would push."""
    act = tuple(sorted(active))
    seen: set[tuple[int, ...]] = set()
    for _ in range(ACTIVE_SET_ROUNDS):
        seen.add(act)
        res = newton_kkt(m, a, lam, act, cmd, load, maxit=maxit)
        if isinstance(res, Failure):
            if len(act) < 2:  # maybe both cables must be taut: try adding the other
                other = tuple(sorted({0, 1} - set(act)))[:1]
                nxt = tuple(sorted(act + other))
                if nxt not in seen:
                    act = nxt
                    continue
            return res
        st = res
        ltol = 1e-10 * m.size
        lt = 1e-12 * (m.stiffness * m.size + float(np.abs(st.lam).sum()))
        neg = [j for j in act if st.lam[j] < -lt]
        over = [j for j in range(2) if j not in act and st.ev.lengths[j] > cmd[j] + ltol]
        if not neg and not over:
            lam_c = np.where(st.lam < 0, 0.0, st.lam)  # clip rounding-level negatives
            return State(st.a, lam_c, act, st.ev)
        if neg:
            j = min(neg, key=lambda i: st.lam[i])
            act = tuple(i for i in act if i != j)
        else:
            j = max(over, key=lambda i: st.ev.lengths[i] - cmd[i])
            act = tuple(sorted((*act, j)))
        if act in seen:
            return Failure(Reason.DEGENERATE, "active set cycles (degenerate command)")
        a, lam = st.a, st.lam
    return Failure(Reason.DEGENERATE, "no consistent set of taut cables")


def length_starts(m: StackModel, a0: FloatArray, load: FloatArray,
                  far: bool) -> list[FloatArray]:
    """a0, then a0 moved a little along the cables' null space (and home if ``far``).

    From a pose where the taut set turns back (a fold of the constraint
    manifold) SLSQP's linearised constraints are incompatible; a small step
    finds the basin the mechanism falls into. A quasi-static motion never
    jumps to a far start: where no nearby pose holds the commanded lengths,
    the cables cannot be reeled in further (the motors stall).
    """
    ev = evaluate(m, a0, np.zeros(2), load)
    starts = [a0]
    # along the motions that keep the cables at their lengths to first order
    q, _r = np.linalg.qr(ev.drho.T, mode="complete")
    for v in q.T[2:] if m.n > 2 else q.T:
        starts += [a0 + 0.05 * v, a0 - 0.05 * v]
    if far:
        starts.append(np.zeros(m.n))
    return starts


def minimise_length(m: StackModel, a0: FloatArray, cmd: FloatArray, load: FloatArray,
                    bound: FloatArray | None = None) -> Solved:
    """The local minimum of E - F.p - M theta with L_j <= c_j from a0 (SLSQP, then KKT).
    ``bound`` (default: the joint range) bounds the start and SLSQP's descent,
    |alpha_i| <= bound; the active-set Newton that finishes the point is not
    bounded, so the answer can lie beyond it (the caller, length control's
    fallback, judges it by whether bodies pass through each other)."""
    zero = np.zeros(2)

    def fun_l(x: FloatArray) -> tuple[float, FloatArray]:
        ev = evaluate(m, x, zero, load)
        return ev.pi, ev.grad

    cons = [{"type": "ineq",
             "fun": lambda x, j=j: cmd[j] - evaluate(m, x, zero, load).lengths[j],
             "jac": lambda x, j=j: -evaluate(m, x, zero, load).drho[j]} for j in (0, 1)]
    from scipy import optimize  # here: scipy.optimize costs 0.2 s at start-up

    with np.errstate(all="ignore"):
        hi = np.full(m.n, ALPHA_LIMIT) if bound is None else np.asarray(bound, dtype=float)
        res = optimize.minimize(fun_l, np.clip(a0, -hi, hi), jac=True,
                                constraints=cons, method="SLSQP",
                                bounds=list(zip(-hi, hi, strict=True)),
                                options={"ftol": 1e-14, "maxiter": 200})
    x = np.asarray(res.x)
    if not in_range(x):
        return _unreachable(res)
    act, lam = kkt_guess(m, x, cmd, load)
    st = solve_active_set(m, x, lam, act, cmd, load)
    if isinstance(st, State) and not in_range(st.a):
        return _FOLDS_FLAT
    return st


#: A cable this close to its command (relative to the design's size) is taken as taut
#: where SLSQP stops: SLSQP meets its constraints to about ftol, not to rounding.
TAUT_RTOL = 1e-7


def kkt_guess(m: StackModel, x: FloatArray, cmd: FloatArray,
              load: FloatArray) -> tuple[tuple[int, ...], FloatArray]:
    """The active set and tensions the active-set Newton starts from at SLSQP's answer
    ``x``: the cables within :data:`TAUT_RTOL` of the design's size of their commands,
    their tensions the least-squares multipliers of stationarity,
    grad Pi + sum_j T_j grad rho_j = 0 (the others 0). Exact at a solution."""
    ev = evaluate(m, x, np.zeros(2), load)
    act = tuple(j for j in (0, 1) if ev.lengths[j] > cmd[j] - TAUT_RTOL * m.size)
    lam = np.zeros(2)
    if act:
        lam[list(act)] = np.linalg.lstsq(ev.drho[list(act)].T, -ev.grad, rcond=None)[0]
    return act, lam


#: SLSQP's exit modes that say no pose meets the cables' constraints: 4, its linearised
#: constraints are incompatible; 8, its line search finds no descent of the merit
#: function (where the constraints cannot be met near the start).
_NO_POSE = (4, 8)


def _unreachable(res: OptimizeResult) -> Failure:
    """Why SLSQP's answer left the joint range: no pose has both cables that short, or
    (any other exit) the answer needs some |alpha| >= pi, with SLSQP's message."""
    if res.status in _NO_POSE:
        return Failure(Reason.UNREACHABLE, "the commanded lengths cannot be reached: no pose "
                       "has both cables at most that long (they would have to stretch)")
    return Failure(Reason.UNREACHABLE, "the commanded lengths cannot be reached with every "
                   f"|alpha| <= pi ({res.message})")
