"""Stick and slip at the eyelets: the friction state, its Newton solve and its tangent.

Every eyelet of a taut cable either *slips* -- the cable slides through it
towards the actuator (``slip-in``, loading) or towards the tip (``slip-out``,
unloading), the tensions on its two sides in the capstan ratio e^(mu phi),
the higher on the side it slides towards -- or *sticks*: the cable does not
slide through it, so the length of cable beyond it,
l_e = sum_{k >= e} rho_k, keeps the value it had when it stuck, while the
tension ratio moves inside the friction cone
T_{e-1} e^(-mu phi) <= T_e <= T_{e-1} e^(mu phi). A sticking eyelet is a
constraint l_e(alpha) = l_e^ref whose multiplier is the tension of the piece
after it (:mod:`tenstack.statics.capstan`). In length control the base eyelet
of a taut cable is held by the winch: l_0 = L = the commanded length, its
multiplier the first piece's tension; the actuator's tension is that times
e^(+-mu_0 phi_0), by the way the winch turns. A cable without tension (zero
command, or paid out beyond its length) is ``slack``; an eyelet with mu = 0
is ``free`` (its two sides carry one tension).

Equilibrium (virtual work, the package docstring with per-piece tensions):

    r(alpha) = dE/dalpha + sum_k T_k drho_k/dalpha - F.dp/dalpha - 2M - sum mu_c dg_c/dalpha = 0,

with the constraints of the sticking eyelets, the taut cables and the
contacts. Its Jacobian J = Hess(E + sum T_k rho_k - load) + sum_k
drho_k/dalpha (x) dT_k/dalpha is not symmetric: the capstan factors depend on
alpha through the wrap angles. **Stability** (:meth:`FrictionState.hessian`,
judged by :func:`tenstack.statics.stability.stability`, the one test): the
smallest eigenvalue of the symmetric part of J on the tangent space of the
active constraints (sticking eyelets' lengths beyond them, taut cables,
contacts) above the tolerance. It is Hill's condition of positive second-order
work, delta alpha . J delta alpha > 0 for every admissible perturbation with
the eyelet states held; it holds exactly when a perturbation released under
those states returns for *every* damping D of the motion D alpha' = -r
(Bendixson: every eigenvalue of D^-1 J then has a positive real part; where
it fails some damping makes the release run away), so a pose called stable
does not depend on the unknown damping of the mechanism. The tests check both
directions by releasing perturbations. Where Hill's condition fails, the
eigenvalues of the reduced J decide under the model's uniform damping
(:mod:`tenstack.statics.stability`: such a pose is stable, labelled so, and
not a snap-through).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from tenstack.io.jsonio import json_ready
from tenstack.model.stack import segment_names
from tenstack.statics.capstan import Chain, Eyelets, beyond, chain, material
from tenstack.statics.command import Command
from tenstack.statics.compliance import stretch_rows, stretched
from tenstack.statics.contacts import (
    Constraint,
    ConstraintEval,
    evaluate_constraints,
    stops_crossed,
)
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import Eval, FloatArray, StackModel, evaluate, in_range
from tenstack.statics.solvers import NEWTON_MAX_STEP, State, gradient_tolerance

#: Eyelet state codes in ``sign``: the direction the cable slides through a slipping eyelet.
SLIP_IN, SLIP_OUT = 1, -1
#: The reported states, per eyelet.
STATES = ("slip-in", "slip-out", "stick", "free", "slack")

_EMPTY = np.zeros((0, 0))


@dataclass(frozen=True)
class EyeletEvent:
    """Eyelet ``eyelet`` (0: the base) of cable ``cable`` went from ``before`` to ``after``
    at command ``command`` (c_left, c_right, Fx, Fy, M) and pose ``alphas``; ``ratio``
    is the tension ratio T_e / T_{e-1} across it there."""

    cable: str
    eyelet: int
    where: str
    before: str
    after: str
    command: tuple[float, ...]
    alphas: tuple[float, ...]
    ratio: float

    @property
    def label(self) -> str:
        """The event in a few words: "left base slip-in->stick" (a CSV cell's entry)."""
        return f"{self.cable} {self.where} {self.before}->{self.after}"

    def to_dict(self) -> dict[str, object]:
        return {k: (list(v) if isinstance(v, tuple) else json_ready(v) if isinstance(v, float)
                    else v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class EyeletReport:
    """The friction side of an equilibrium, per cable (left, right), base to tip.

    ``actuator`` (2,): the actuators' tensions; ``pieces`` (2, n): the tension
    of every piece; ``wrap`` (2, n): the wrap angle phi >= 0 of every eyelet
    and ``turn`` its signed angle sigma; ``states`` the state of every eyelet
    (:data:`STATES`); ``ratio`` (2, n) T_e / T_{e-1} (T_{-1} the actuator's;
    NaN on a slack cable); ``events`` the eyelet events on the way here.
    """

    actuator: FloatArray
    pieces: FloatArray
    wrap: FloatArray
    turn: FloatArray
    states: tuple[tuple[str, ...], tuple[str, ...]]
    ratio: FloatArray
    events: tuple[EyeletEvent, ...] = ()
    #: a compliant cable's unstretched lengths (2,) (what a winch holds); None: inextensible
    unstretched: FloatArray | None = None
    #: the stability verdict's label (:attr:`tenstack.statics.stability.Stability.label`):
    #: whether Hill's criterion holds or only the model's damping makes the pose stable
    stability: str = "stable"
    #: the smallest real part of the reduced Jacobian's eigenvalues
    #: (:func:`tenstack.statics.stability.smallest_real_part`; NaN: no free motion)
    min_real: float = float("nan")

    def to_dict(self) -> dict[str, object]:
        """The JSON keys: ``piece_tensions``, ``wrap_angles``, ``eyelets`` per cable, the
        ``stability`` label and ``min_real`` (null where no free motion is left)."""
        def rows(v: FloatArray) -> dict[str, list[float | None]]:
            return {side: [None if not np.isfinite(x) else float(x) for x in v[j]]
                    for j, side in enumerate(("left", "right"))}

        out: dict[str, object] = {
            "actuator_tensions": [float(v) for v in self.actuator],
            "piece_tensions": rows(self.pieces), "wrap_angles": rows(self.wrap),
            "tension_ratios": rows(self.ratio),
            "eyelets": {"left": list(self.states[0]), "right": list(self.states[1])},
            "eyelet_events": [e.to_dict() for e in self.events],
            "stability": self.stability, "min_real": json_ready(self.min_real)}
        if self.unstretched is not None:
            out["unstretched_lengths"] = [float(v) for v in self.unstretched]
        return out


@dataclass(frozen=True)
class FrictionState(State):
    """A :class:`~tenstack.statics.solvers.State` with eyelet friction.

    ``lam`` are the actuators' tensions, ``active`` the taut cables (length
    control). ``held`` (2, n): the eyelets that hold the cable (sticking, and
    the base of a taut cable in length control), with ``sign`` (2, n) the
    slip direction of the others (:data:`SLIP_IN`, :data:`SLIP_OUT`) and
    ``winch`` (2,) that of the base in length control; ``slack`` (2,) cables
    without tension, ``free`` (2, n) the eyelets with mu = 0. ``chain`` is the
    capstan law at ``a``, ``pieces`` its piece tensions; ``jac`` the Jacobian J
    of the equilibrium (contact curvature included), ``grows`` the gradients of the holding eyelets'
    lengths, ``kkt`` the Newton matrix at ``a``; ``command`` the cable values
    (and ``load`` the tip load) it was solved for; ``history`` every eyelet event on the way here.
    """

    held: np.ndarray = field(default_factory=lambda: np.zeros((2, 0), bool))
    sign: np.ndarray = field(default_factory=lambda: np.zeros((2, 0), np.int64))
    winch: np.ndarray = field(default_factory=lambda: np.ones(2, np.int64))
    slack: np.ndarray = field(default_factory=lambda: np.ones(2, bool))
    free: np.ndarray = field(default_factory=lambda: np.zeros((2, 0), bool))
    chain: Chain | None = None
    jac: FloatArray = field(default_factory=lambda: _EMPTY)
    grows: FloatArray = field(default_factory=lambda: _EMPTY)
    kkt: FloatArray = field(default_factory=lambda: _EMPTY)
    command: FloatArray = field(default_factory=lambda: np.zeros(2))
    load: FloatArray = field(default_factory=lambda: np.zeros(3))
    history: tuple[EyeletEvent, ...] = ()

    @property
    def pieces(self) -> FloatArray:
        assert self.chain is not None
        return self.chain.tensions

    @property
    def touching(self) -> frozenset[tuple[object, ...]]:
        """The active contacts and the sticking eyelets: the continuation locates a
        change of either (an eyelet event) by halving its step, like a contact onset."""
        # what is located is where an eyelet starts or stops sticking; a slack cable
        # pulled again slips (in or out) from the step's start, nothing to locate
        eyes = {("eyelet", int(j), int(e)) for j, e in zip(*np.nonzero(_sticking(self)),
                                                          strict=True)}
        return frozenset({*(c.key for c in self.contacts), *eyes})

    def rows(self) -> FloatArray:
        """Gradients of the active constraints: holding eyelets' lengths, then contacts."""
        if self.cev is None or not self.contacts:
            return self.grows
        return np.vstack([self.grows, self.cev.grad])

    def hessian(self) -> FloatArray:
        """The symmetric part of the (non-symmetric) Jacobian J: the stability test's matrix."""
        return np.asarray(0.5 * (self.jac + self.jac.T))

    def jacobian(self) -> FloatArray:
        """J itself: its eigenvalues decide stability under the model's damping where
        Hill's test fails (:func:`tenstack.statics.stability.stability`)."""
        return self.jac


def _sticking(st: FrictionState) -> NDArray[np.bool_]:
    """(2, n): the eyelets that stick (held, not by a winch, on a taut cable, mu > 0)."""
    stick = st.held & ~st.slack[:, None] & ~st.free
    if st.active and stick.shape[1]:
        stick[list(st.active), 0] = False  # the winch holds the base in length control
    return np.asarray(stick)


def eyelet_states(st: FrictionState) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The state of every eyelet, per cable, base first (names of :data:`STATES`)."""
    out = []
    for j in (0, 1):
        row = []
        for e in range(st.held.shape[1]):
            winch = e == 0 and j in st.active
            if st.slack[j]:
                row.append("slack")
            elif st.free[j, e]:
                row.append("free")
            elif st.held[j, e] and not winch:
                row.append("stick")
            else:
                s = int(st.winch[j]) if winch else int(st.sign[j, e])
                row.append("slip-in" if s == SLIP_IN else "slip-out")
        out.append(tuple(row))
    return out[0], out[1]


def eyelet_events(m: StackModel, prev: FrictionState, new: FrictionState, winch: np.ndarray,
            u: Command) -> tuple[EyeletEvent, ...]:
    """The eyelets whose state differs between ``prev`` and ``new``."""
    before = eyelet_states(prev)
    after = eyelet_states(replace(new, winch=np.asarray(winch, np.int64)))
    names = segment_names(m.n)
    out = []
    for j, side in enumerate(("left", "right")):
        for e in range(m.n):
            if before[j][e] != after[j][e]:
                t_low = new.lam[j] if e == 0 else new.pieces[j, e - 1]
                ratio = float(new.pieces[j, e] / t_low) if t_low != 0 else float("nan")
                out.append(EyeletEvent(side, e, "base" if e == 0 else f"{names[e - 1]} plate",
                                       before[j][e], after[j][e], u.values(),
                                       tuple(float(v) for v in new.a), ratio))
    return tuple(out)


@dataclass(frozen=True)
class Setting:
    """What one friction solve holds fixed: the eyelet states and their references.

    ``refs`` (2, n): the length beyond every holding eyelet it must keep (the
    commanded length at the base of a taut cable in length control);
    ``actuator`` (2,): the actuators' tensions (tension control; governors of
    the pieces before the first holding eyelet).
    """

    ey: Eyelets
    held: np.ndarray
    sign: np.ndarray
    slack: np.ndarray
    refs: FloatArray
    actuator: FloatArray
    load: FloatArray


def system(m: StackModel, s: Setting, a: FloatArray, lam: FloatArray,
            cons: list[Constraint], mus: FloatArray
            ) -> tuple[Chain, Eval, FloatArray, FloatArray, FloatArray, FloatArray,
                       tuple[FloatArray, ConstraintEval]]:
    """Residual, Jacobian J, constraint rows and the Newton matrix at one iterate."""
    ch = chain(s.ey, a, s.held, s.sign, s.actuator, lam, s.slack)
    ev = evaluate(m, a, ch.tensions, s.load)
    ce = evaluate_constraints(m, cons, a)
    n = m.n
    hj, he = np.nonzero(s.held)
    ell = beyond(material(s.ey, ev.rho, ch.tensions))
    r = ev.grad - ce.grad.T @ mus if cons else ev.grad
    h = np.concatenate([ell[hj, he] - s.refs[hj, he], ce.g])
    # N = sum_k drho_k/dalpha (x) dT_k/dalpha: piece k lives in segment k only
    jac = ev.hess + np.einsum("ji,jim->im", ev.drho, ch.dtension)
    if cons:
        jac = jac - np.einsum("k,kij->ij", mus, ce.hess)
    idx = np.arange(n)
    G = np.array([ev.drho[j] * (idx >= e) for j, e in zip(hj, he, strict=True)]).reshape(-1, n)
    C = np.array([ev.drho[j] * ch.factor[j] * (ch.governor[j] == e)
                  for j, e in zip(hj, he, strict=True)]).reshape(-1, n).T
    k, q = len(hj), len(cons)
    K = np.zeros((n + k + q, n + k + q))
    if s.ey.compliance and k:
        G, K[n:n + k, n:n + k] = stretch_rows(s.ey, ev, ch, hj, he)
    K[:n, :n] = jac
    K[:n, n:n + k] = C
    K[:n, n + k:] = -ce.grad.T
    K[n:n + k, :n] = G
    K[n + k:, :n] = ce.grad
    return ch, ev, r, h, jac, G, (K, ce)


def _onto_stops(m: StackModel, a: FloatArray, con: list[Constraint],
                mus: FloatArray) -> tuple[FloatArray, FloatArray]:
    """An iterate that crosses a stop lands on it and the stop joins ``con`` (in place)
    with force 0: Newton must not step through a zero-length piece."""
    for sc in stops_crossed(m, a, con, 0.0):
        a[sc.segment] = sc.side * m.stops[sc.segment]
        con.append(sc)
        mus = np.append(mus, 0.0)
    return a, mus


def newton_friction(m: StackModel, s: Setting, a: FloatArray, lam: FloatArray,
                    cons: tuple[Constraint, ...], mu: FloatArray, active: tuple[int, ...],
                    maxit: int) -> FrictionState | Failure:
    """Newton on the friction equilibrium for fixed eyelet states (module docstring).

    Unknowns: alpha, the multipliers of the holding eyelets (``lam`` (2, n),
    read where held) and the contact forces. A stop crossed on the way joins
    the contacts (as in :func:`tenstack.statics.contact_newton.newton_contact`).
    The result's ``lam`` is ``s.actuator`` (set by the caller in length
    control), ``active`` the taut cables.
    """
    lam = lam.copy()
    con = list(cons)
    a, mus = _onto_stops(m, a.copy(), con, np.asarray(mu, dtype=float).copy())
    hj, he = np.nonzero(s.held)
    ltol = 1e-13 * m.size
    n = m.n
    for _ in range(maxit):
        ch, ev, r, h, jac, G, (K, ce) = system(m, s, a, lam, con, mus)
        scale = np.concatenate([s.actuator, ch.tensions.reshape(-1)])
        if not float(np.abs(scale).max(initial=0.0)) < 1e150:
            # capstan factors of a diverged pose: no tolerance to test against
            return Failure(Reason.NOT_CONVERGED, "Newton diverged (eyelet friction)")
        tol = gradient_tolerance(m, scale, s.load) + 1e-13 * float(np.abs(mus).sum()) * m.size
        if float(np.abs(r).max()) <= tol and (h.size == 0 or float(np.abs(h).max()) <= ltol):
            jac, G = stretched(s.ey, K, jac, G)
            return FrictionState(a, s.actuator, active, ev, tuple(con), mus,
                                 ce if con else None, held=s.held, sign=s.sign, slack=s.slack,
                                 free=s.ey.mu == 0, chain=ch, jac=jac, grows=G, kkt=K)
        try:
            d = np.linalg.solve(K, np.concatenate([r, h]))
        except np.linalg.LinAlgError:
            return Failure(Reason.SINGULAR_HESSIAN, "singular Jacobian (eyelet friction)")
        if not np.all(np.isfinite(d)):
            return Failure(Reason.SINGULAR_HESSIAN, "singular Jacobian (eyelet friction)")
        big = float(np.abs(d[:n]).max())
        if big > NEWTON_MAX_STEP:
            d *= NEWTON_MAX_STEP / big
        a = a - d[:n]
        lam[hj, he] -= d[n:n + len(hj)]
        a, mus = _onto_stops(m, a, con, mus - d[n + len(hj):])
        if not in_range(a):
            return Failure(Reason.LEFT_RANGE, "left the joint range |alpha| < pi")
    return Failure(Reason.NOT_CONVERGED, "Newton did not converge (eyelet friction)")


def residual_of(st: FrictionState, s: Setting) -> float:
    """max |r| and |constraint| at a friction state (the equilibrium residual)."""
    ev = st.ev
    r = ev.grad - st.cev.grad.T @ st.mu if st.contacts and st.cev is not None else ev.grad
    ell = beyond(material(s.ey, ev.rho, st.pieces))
    hj, he = np.nonzero(s.held)
    h = ell[hj, he] - s.refs[hj, he]
    out = float(np.abs(r).max())
    if h.size:
        out = max(out, float(np.abs(h).max()))
    if st.contacts and st.cev is not None:
        out = max(out, float(np.abs(st.cev.g).max()))
    return out
