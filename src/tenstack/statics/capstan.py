"""The capstan law along a cable: wrap angles, piece tensions and their derivatives.

Cable j (0 left, 1 right) of an n-segment stack has n pieces, piece k in
segment k from a_j to d_j (eqs. 2-6), and n eyelets (:mod:`tenstack.model.cables`):
eyelet 0 at A's a_j, eyelet e >= 1 at the end of plate e - 1. In segment k's
frame piece k points along V = d_j - a_j at the angle psi_k(alpha_k), and that
frame is turned by theta_k = 2 sum_{i<k} alpha_i (eq. 3), so the cable turns at
eyelet e by the signed angle

    sigma_0 = psi_0(alpha_0) - psi_in,        (psi_in: the entry direction)
    sigma_e = 2 alpha_{e-1} + psi_e(alpha_e) - psi_{e-1}(alpha_{e-1}),   e >= 1,

(wrapped to (-pi, pi]); the wrap angle is phi_e = |sigma_e|, and
psi' = (V x V') / |V|^2. At phi = 0 (a straight cable, e.g. every plate eyelet
of a regular stack at home) |sigma| has a kink: its derivative is taken as 0
there (the middle of its subgradient). A piece of zero length points along
-sgn(alpha) V' (the feasible side, as :func:`tenstack.statics.model.piece`),
with psi' = 0.

Piece tensions (the capstan law, Euler-Eytelwein): across an eyelet that
slips, T_e = T_{e-1} e^(-s mu_e phi_e) with s = +1 when the cable slides
towards the actuator (loading: the higher tension on the actuator's side) and
s = -1 towards the tip (unloading); T_{-1} is the actuator's tension. An eyelet
that *holds* the cable (sticks) sets the tension of the piece after it to a
multiplier lambda_e, and the chain goes on from there. So every piece tension
is T_k = B_g(k) c_k(alpha): its governor B (the actuator tension, or the
multiplier of the last holding eyelet at or before k) times the product c_k
of the capstan factors of the slipping eyelets in between, and

    dT_k/dalpha = T_k sum_e (-s_e mu_e dphi_e/dalpha)   (slipping e in the chain).

A compliant cable (axial stiffness EA, :class:`~tenstack.model.cables.Cables`;
``compliance`` c = 1/EA) stretches: piece k of unstretched length m_k carrying
T_k is rho_k = m_k (1 + c T_k) long, so what a holding eyelet (or a winch)
keeps is the unstretched length beyond it, sum_{k >= e} rho_k / (1 + c T_k)
(:func:`material`); c = 0 (inextensible, the default) is the length itself.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from tenstack.model.cables import FIRST_PIECE, Cables
from tenstack.model.stack import Stack
from tenstack.statics.model import ONE_SIDED, FloatArray

IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

#: The governor of a piece whose tension comes from the actuator.
ACTUATOR = -1


@dataclass(frozen=True, eq=False)
class Eyelets:
    """The eyelets of both cables of a stack, compiled once.

    ``params`` (n, 5) the segments' (h1, h2, h3, l1, l2); ``psi_in`` (2,) the
    angle of each cable's entry direction in the base frame; ``mu`` (2, n) the
    friction coefficient of every eyelet, base first; ``compliance`` 1/EA of
    the cables (0: inextensible).
    """

    n: int
    params: FloatArray
    psi_in: FloatArray
    mu: FloatArray
    size: float
    compliance: float = 0.0

    @classmethod
    def build(cls, stack: Stack, cables: Cables) -> Eyelets:
        n = stack.n
        params = np.array([s.params for s in stack.segments], float)
        mus = np.array(cables.per_eyelet(n), float)
        size = float(sum(sum(s.params) for s in stack.segments))
        if cables.entry == FIRST_PIECE:
            psi, _ = _directions(np.zeros(n), params, size)
            psi_in = psi[:, 0].copy()
        else:
            beta = float(cables.entry)
            # +y, tilted by beta towards the spine: the right cable is the mirror image
            psi_in = np.array([math.pi / 2 - beta, math.pi / 2 + beta])
        c = 0.0 if cables.stiffness is None else 1.0 / cables.stiffness
        return cls(n, params, psi_in, np.vstack([mus, mus]), size, c)

    @property
    def frictionless(self) -> bool:
        return not bool(np.any(self.mu != 0))


@dataclass(frozen=True)
class Chain:
    """The capstan law evaluated at one pose for one set of eyelet states.

    ``sigma``/``phi`` (2, n) signed and absolute wrap angles; ``tensions``
    (2, n) the piece tensions; ``factor`` (2, n) c_k = T_k / B_g(k);
    ``governor`` (2, n) the holding eyelet whose multiplier B sets piece k
    (:data:`ACTUATOR`: the actuator); ``dtension`` (2, n, n) dT_jk/dalpha.
    """

    sigma: FloatArray
    phi: FloatArray
    tensions: FloatArray
    factor: FloatArray
    governor: IntArray
    dtension: FloatArray


@numba.njit(cache=True, nogil=True)
def _directions(a: FloatArray, params: FloatArray,
                size: float) -> tuple[FloatArray, FloatArray]:  # pragma: no cover
    """psi (2, n): the angle of each piece in its segment's frame, and psi' (2, n)."""
    n = a.shape[0]
    psi = np.empty((2, n))
    dpsi = np.empty((2, n))
    for i in range(n):
        h1, h2, h3, l1, l2 = params[i, 0], params[i, 1], params[i, 2], params[i, 3], params[i, 4]
        s1, c1 = np.sin(a[i]), np.cos(a[i])
        s2, c2 = np.sin(2.0 * a[i]), np.cos(2.0 * a[i])
        xd, yd = -h2 * s1 - h3 * s2, h1 + h2 * c1 + h3 * c2
        dxd, dyd = -h2 * c1 - 2.0 * h3 * c2, -h2 * s1 - 2.0 * h3 * s2
        for j in range(2):
            sg = -1.0 if j == 0 else 1.0       # d1 = d0 - l2 e^{2ia}, d2 = d0 + l2 e^{2ia}
            vx = xd + sg * l2 * c2 - sg * l1
            vy = yd + sg * l2 * s2
            dvx = dxd - sg * 2.0 * l2 * s2
            dvy = dyd + sg * 2.0 * l2 * c2
            r2 = vx * vx + vy * vy
            if math.sqrt(r2) <= ONE_SIDED * size:
                # zero length: the direction from the feasible side, |alpha| < alpha_contact
                sd = -1.0 if a[i] > 0 else 1.0
                psi[j, i] = math.atan2(sd * dvy, sd * dvx)
                dpsi[j, i] = 0.0
            else:
                psi[j, i] = math.atan2(vy, vx)
                dpsi[j, i] = (vx * dvy - vy * dvx) / r2
    return psi, dpsi


@numba.njit(cache=True, nogil=True)
def _wrap(x: float) -> float:  # pragma: no cover
    return x - 2.0 * math.pi * math.floor((x + math.pi) / (2.0 * math.pi))


@numba.njit(cache=True, nogil=True)
def _wraps(a: FloatArray, psi: FloatArray, dpsi: FloatArray,
           psi_in: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover
    """sigma (2, n) and its derivatives: d sigma_e / d alpha_{e-1} and / d alpha_e."""
    n = a.shape[0]
    sigma = np.empty((2, n))
    dprev = np.zeros((2, n))
    down = np.empty((2, n))
    for j in range(2):
        sigma[j, 0] = _wrap(psi[j, 0] - psi_in[j])
        down[j, 0] = dpsi[j, 0]
        for e in range(1, n):
            sigma[j, e] = _wrap(2.0 * a[e - 1] + psi[j, e] - psi[j, e - 1])
            dprev[j, e] = 2.0 - dpsi[j, e - 1]
            down[j, e] = dpsi[j, e]
    return sigma, dprev, down


@numba.njit(cache=True, nogil=True)
def _chain(sigma: FloatArray, dprev: FloatArray, down: FloatArray, mu: FloatArray,
           held: BoolArray, sign: IntArray, actuator: FloatArray, lam: FloatArray,
           slack: BoolArray) -> tuple[FloatArray, FloatArray, IntArray,
                                      FloatArray]:  # pragma: no cover
    """Piece tensions, chain factors, governors and dT/dalpha (module docstring)."""
    n = sigma.shape[1]
    T = np.zeros((2, n))
    fac = np.zeros((2, n))
    gov = np.full((2, n), -1, np.int64)
    dT = np.zeros((2, n, n))
    dlog = np.zeros(n)
    for j in range(2):
        if slack[j]:
            continue
        base = actuator[j]
        c = 1.0
        g = -1
        dlog[:] = 0.0
        for e in range(n):
            if held[j, e]:
                base = lam[j, e]
                c = 1.0
                g = e
                dlog[:] = 0.0
            elif mu[j, e] != 0.0:
                s = float(sign[j, e])
                phi = abs(sigma[j, e])
                c *= math.exp(-s * mu[j, e] * phi)
                sg = 1.0 if sigma[j, e] > 0 else (-1.0 if sigma[j, e] < 0 else 0.0)
                if e > 0:
                    dlog[e - 1] -= s * mu[j, e] * sg * dprev[j, e]
                dlog[e] -= s * mu[j, e] * sg * down[j, e]
            T[j, e] = base * c
            fac[j, e] = c
            gov[j, e] = g
            for q in range(n):
                dT[j, e, q] = T[j, e] * dlog[q]
    return T, fac, gov, dT


def wrap_angles(ey: Eyelets, a: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(sigma, phi): the signed and absolute wrap angles (2, n) at pose ``a``."""
    psi, dpsi = _directions(np.ascontiguousarray(a, np.float64), ey.params, ey.size)
    sigma, _, _ = _wraps(a, psi, dpsi, ey.psi_in)
    return sigma, np.abs(sigma)


def chain(ey: Eyelets, a: FloatArray, held: BoolArray, sign: IntArray, actuator: FloatArray,
          lam: FloatArray, slack: BoolArray) -> Chain:
    """The capstan law at pose ``a`` for the eyelet states ``held``/``sign`` (2, n).

    ``actuator`` (2,): the actuators' tensions (the governor of the pieces
    before the first holding eyelet); ``lam`` (2, n): the multipliers of the
    holding eyelets (read where ``held``); a ``slack`` cable carries nothing.
    """
    a = np.ascontiguousarray(a, np.float64)
    psi, dpsi = _directions(a, ey.params, ey.size)
    sigma, dprev, down = _wraps(a, psi, dpsi, ey.psi_in)
    T, fac, gov, dT = _chain(sigma, dprev, down, ey.mu, held, sign, actuator, lam, slack)
    return Chain(sigma, np.abs(sigma), T, fac, gov, dT)


def wrap_rates(ey: Eyelets, a: FloatArray, da: FloatArray) -> FloatArray:
    """d phi / ds (2, n): the rates of the wrap angles at pose ``a`` moving at ``da``
    (0 where phi = 0, the kink of |sigma|: module docstring)."""
    a = np.ascontiguousarray(a, np.float64)
    psi, dpsi = _directions(a, ey.params, ey.size)
    sigma, dprev, down = _wraps(a, psi, dpsi, ey.psi_in)
    before = np.zeros_like(down)
    before[:, 1:] = dprev[:, 1:] * da[:-1]
    return np.asarray(np.sign(sigma) * (down * da + before))


def beyond(rho: FloatArray) -> FloatArray:
    """l (2, n): the length of each cable beyond each eyelet, sum_{k >= e} rho_k."""
    return np.asarray(np.cumsum(rho[:, ::-1], axis=1)[:, ::-1])


def material(ey: Eyelets, rho: FloatArray, tensions: FloatArray) -> FloatArray:
    """(2, n): the unstretched length rho_k / (1 + c T_k) of every piece (module
    docstring); ``rho`` itself for an inextensible cable."""
    if ey.compliance == 0.0:
        return rho
    return np.asarray(rho / (1.0 + ey.compliance * tensions))


def stretch_rates(ey: Eyelets, rho: FloatArray,
                  tensions: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(dm/drho, dm/dT) (2, n) of :func:`material` per piece."""
    w = 1.0 / (1.0 + ey.compliance * tensions)
    return w, -ey.compliance * rho * w * w
