"""Tip compliance with eyelet friction: the incremental response to a further tip force.

At an equilibrium with eyelet friction (tension control, :mod:`tenstack.statics.friction`)
a small further tip force dF moves the tip by a response that depends on the
direction of dF, as in plasticity: an eyelet that slips (on the cone,
T_e = T_{e-1} e^(-s mu phi_e)) keeps slipping where dF drives its cable further
the way it slides (s dl_e <= 0, l_e the length beyond it), and sticks where
dF would make it slide back: it then holds l_e while its tension ratio moves
into the cone. An eyelet that sticks strictly inside the cone keeps sticking,
the actuator tensions are held, active contacts hold. For every set S of
slipping eyelets that stick, the response is linear, d(x, y) = T_S dF, from the
Newton matrix of :func:`~tenstack.statics.eyelets.newton_friction` with those
eyelets holding (the rate of the equilibrium's residual and constraints
balanced, as :func:`~tenstack.statics.friction_rates.friction_tangent` does for a
command); S is consistent for the directions where every eyelet kept slipping
slides its way and every eyelet of S moves into the cone -- linear
inequalities c . u >= 0 in the direction u of dF, so each S holds on an arc
of directions. The response is continuous and positively homogeneous
(d(x, y) of lambda u is lambda times that of u).

:func:`friction_compliance` gives the worst direction: the largest tip
displacement per unit force, max over |u| = 1 of |T_S(u) u| -- exact: on an
arc |T u|^2 is a quadratic form, largest at an arc's end (a direction where a
condition changes sign) or at an eigenvector of T^T T inside it. Frictionless
(every eyelet free) it is the 2-norm of the force block of
:func:`~tenstack.statics.compliance`'s C.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from tenstack.model.cables import Cables
from tenstack.model.stack import Stack
from tenstack.statics.capstan import beyond, chain
from tenstack.statics.command import Command, load_rate
from tenstack.statics.control import TensionControl
from tenstack.statics.equilibria import state_of
from tenstack.statics.eyelets import FrictionState, Setting, system
from tenstack.statics.friction import FrictionControl, friction_mode
from tenstack.statics.model import FloatArray, model
from tenstack.statics.results import Equilibrium

#: A direction satisfies a condition c . u >= 0 to this x |c| (an arc's end itself).
ARC_TOL = 1e-9


@dataclass(frozen=True)
class Branch:
    """The response with the eyelets ``stuck`` (cable, eyelet) holding besides those that
    held: ``response`` (3, 2) d(x, y, theta) per unit (Fx, Fy); ``conditions`` (m, 2),
    the rows c with c . u >= 0 where this branch is the one the eyelets take."""

    stuck: tuple[tuple[int, int], ...]
    response: FloatArray
    conditions: FloatArray

    def holds(self, u: FloatArray) -> bool:
        if not len(self.conditions):
            return True
        c = self.conditions
        return bool(np.all(c @ u >= -ARC_TOL * np.linalg.norm(c, axis=1)))


@dataclass(frozen=True)
class FrictionCompliance:
    """The incremental tip response at a friction equilibrium (module doc).

    ``worst``: the largest |d(x, y)| per unit tip force over the directions,
    at ``direction`` (a unit (Fx, Fy)); ``branches`` the linear responses.
    """

    branches: tuple[Branch, ...]
    worst: float
    direction: tuple[float, float]
    success: bool
    reason: str

    def deflection(self, force: tuple[float, float]) -> FloatArray:
        """d(x, y, theta) for a small tip force increment (Fx, Fy) (first consistent branch)."""
        u = np.asarray(force, dtype=float)
        for b in self.branches:
            if b.holds(u):
                return np.asarray(b.response @ u)
        raise ValueError(f"no consistent eyelet states for the force increment {force!r}")


def _failed(reason: str) -> FrictionCompliance:
    return FrictionCompliance((), math.inf, (math.nan, math.nan), False, reason)


def friction_compliance(stack: Stack, eq: Equilibrium, cables: Cables) -> FrictionCompliance:
    """The incremental tip response at ``eq`` (tension control, eyelet friction ``cables``),
    and its worst direction (module doc)."""
    if not eq.success:
        return _failed("no equilibrium")
    if eq.mode != "tension":
        raise ValueError("the friction compliance is for tension control")
    m = model(stack)
    mode = friction_mode(TensionControl(), stack, cables, force=True)
    assert isinstance(mode, FrictionControl)
    u0 = Command(np.asarray(eq.tensions, float), np.asarray(eq.tip_force, float),
                 float(eq.tip_moment))
    fs = mode.resume(m, state_of(m, eq), eq.friction, u0)
    assert isinstance(fs, FrictionState)
    slipping = [(int(j), int(e)) for j, e in zip(*np.nonzero(
        ~fs.held & ~fs.slack[:, None] & (mode.ey.mu > 0)), strict=True)]
    branches = []
    for r in range(len(slipping) + 1):
        for stuck in itertools.combinations(slipping, r):
            b = _branch(mode, fs, stuck, slipping)
            if b is not None:
                branches.append(b)
    if not branches:
        return _failed("singular Newton matrix for every set of eyelet states")
    best, at = -1.0, np.array([math.nan, math.nan])
    for u in _candidates(branches):
        for b in branches:
            if b.holds(u):
                size = float(np.linalg.norm(b.response[:2] @ u))
                if size > best:
                    best, at = size, u
    gaps = _uncovered(branches)
    if gaps is not None:
        return FrictionCompliance(tuple(branches), math.inf, (float(gaps[0]), float(gaps[1])),
                                  False, "no consistent eyelet states for a force direction")
    ok = bool(eq.stable)
    return FrictionCompliance(tuple(branches), best, (float(at[0]), float(at[1])), ok,
                              "stable equilibrium" if ok else
                              "the equilibrium is unstable: compliance is not physical")


def _branch(mode: FrictionControl, fs: FrictionState,
            stuck: tuple[tuple[int, int], ...], slipping: list[tuple[int, int]]
            ) -> Branch | None:
    """The linear response with ``stuck`` holding too, and where it is consistent."""
    assert fs.chain is not None
    held = fs.held.copy()
    for j, e in stuck:
        held[j, e] = True
    refs = beyond(fs.ev.rho)
    s = Setting(mode.ey, held, fs.sign, fs.slack, refs, fs.lam, fs.load)
    lam = fs.pieces.copy()
    ch, ev, _r, _h, _jac, _G, (K, _ce) = system(mode.m, s, fs.a, lam, list(fs.contacts),
                                                fs.mu)
    n = fs.a.shape[0]
    rates = np.column_stack([load_rate(ev, Command(np.zeros(2), np.array(f), 0.0))
                             for f in ((1.0, 0.0), (0.0, 1.0))])
    rhs = -np.vstack([rates, np.zeros((K.shape[0] - n, 2))])
    try:
        sol = np.linalg.solve(K, rhs)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(sol)):
        return None
    da = sol[:n]
    index = {(int(j), int(e)): n + k for k, (j, e) in enumerate(zip(*np.nonzero(held),
                                                                   strict=True))}
    conds = []
    for j, e in slipping:
        sign = int(fs.sign[j, e])
        if (j, e) in stuck:
            # into the cone: s d(T_e - T_{e-1} e^(-s mu phi_e)) >= 0, the bound being the
            # tension piece e would have slipping (the chain with e released)
            free = held.copy()
            free[j, e] = False
            alt = chain(mode.ey, fs.a, free, fs.sign, fs.lam, ch.tensions, fs.slack)
            g = int(alt.governor[j, e])
            dbound = alt.dtension[j, e] @ da
            if g >= 0:
                dbound = dbound + alt.factor[j, e] * sol[index[(j, g)]]
            conds.append(sign * (sol[index[(j, e)]] - dbound))
        else:
            # sliding its way: the length beyond it shrinks slipping in, grows slipping out
            dl = np.sum(ev.drho[j, e:, None] * da[e:], axis=0)
            conds.append(-sign * dl)
    return Branch(stuck, np.asarray(ev.jac @ da), np.array(conds).reshape(-1, 2))


def _perp(c: FloatArray) -> list[FloatArray]:
    norm = float(np.linalg.norm(c))
    if norm == 0:
        return []
    p = np.array([-c[1], c[0]]) / norm
    return [p, -p]


def _candidates(branches: list[Branch]) -> list[FloatArray]:
    """The arcs' ends and the eigenvectors of every T^T T: where |T u| peaks on an arc."""
    out: list[FloatArray] = []
    for b in branches:
        for c in b.conditions:
            out.extend(_perp(c))
        t = b.response[:2]
        _, vecs = np.linalg.eigh(t.T @ t)
        for k in range(2):
            out.extend([vecs[:, k], -vecs[:, k]])
    return out


def _uncovered(branches: list[Branch]) -> FloatArray | None:
    """A direction no branch holds at (None: every direction has one), tested at the arcs'
    ends and between them."""
    ends = [c for b in branches for row in b.conditions for c in _perp(row)]
    angles = sorted({math.atan2(float(u[1]), float(u[0])) for u in ends} | {math.pi})
    tests = [np.array([math.cos(a), math.sin(a)]) for a in angles]
    for a0, a1 in zip(angles, [*angles[1:], angles[0] + 2 * math.pi], strict=True):
        mid = 0.5 * (a0 + a1)
        tests.append(np.array([math.cos(mid), math.sin(mid)]))
    for u in tests:
        if not any(b.holds(u) for b in branches):
            return u
    return None
