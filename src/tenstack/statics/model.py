"""The stack's potential and its derivatives: the model, compiled once (paper, sec. 6).

:class:`StackModel` holds what the closed forms of the package docstring need,
precomputed from a :class:`~tenstack.model.stack.Stack`; :func:`evaluate`
returns Pi, grad Pi and Hess Pi (and the cable lengths, the tip and its
Jacobian) at one pose, from a small compiled kernel. This is the only module
that imports numba.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.analysis.contact import ContactAngle, alpha_contact
from tenstack.analysis.singularity import singularities
from tenstack.kinematics.bodies import StackBodies, segment_points, stack_bodies
from tenstack.kinematics.clearance import PairChecks, inter_segment_checks, separation_checks
from tenstack.model.segment import Segment, loop_coefficients, rho
from tenstack.model.stack import Stack

FloatArray = NDArray[np.float64]

#: Joint range: equilibria are sought with every |alpha_i| < pi. At alpha = pi a
#: segment is folded flat onto itself (links through each other, the plate
#: turned a full turn): a stationary point by symmetry, never a real pose.
ALPHA_LIMIT = math.pi
_RANGE = ALPHA_LIMIT - 1e-6


def in_range(a: FloatArray) -> bool:
    """Every joint angle finite and inside the joint range (a margin below pi)."""
    return bool(np.all(np.isfinite(a))) and float(np.abs(a).max()) < _RANGE


@dataclass(frozen=True, eq=False)
class StackModel:
    """Everything the evaluation needs, precomputed once from a :class:`Stack`.

    ``coef`` holds (K, P, Q, R, S) of rho1^2 per segment (rows), from
    :func:`tenstack.model.segment.loop_coefficients`; loop 2 is loop 1 mirrored.
    ``k`` is (2, n): k1 and k2 of every segment; ``l0`` the free lengths;
    ``W`` (3n, n) and ``c`` (3n,) the phasor form of the tip. ``tension_only``
    (n,) marks the segments whose springs follow the tension-only law.

    Contact (:mod:`tenstack.statics.contacts`): ``stops`` (n,) are the certified
    alpha_contact of each segment with its neighbours' links (``stop_info`` the
    :class:`~tenstack.analysis.contact.ContactAngle`), computed once here;
    ``bodies`` the stack's rigid bodies, ``checks`` the vertex-edge checks of
    the bodies of different segments (contacts of a curled stack) and
    ``separation`` those of every pair that is not joined (``min_clearance``).
    """

    stack: Stack
    n: int
    coef: FloatArray
    k: FloatArray
    l0: FloatArray
    W: FloatArray
    c: FloatArray
    alpha_sing: FloatArray
    size: float
    stiffness: float
    home_lengths: FloatArray
    tension_only: NDArray[np.bool_]
    clearance: float

    @functools.cached_property
    def stop_info(self) -> tuple[ContactAngle, ...]:
        """alpha_contact of each segment with its neighbours' links (certified, once;
        computed when first needed: the smooth model alone does not need it)."""
        segs, n = self.stack.segments, self.n
        return tuple(_alpha_contact(seg, self.clearance, segs[i - 1].h3 if i > 0 else 0.0,
                                    segs[i + 1].h1 if i + 1 < n else 0.0)
                     for i, seg in enumerate(segs))

    @functools.cached_property
    def stops(self) -> FloatArray:
        return np.array([c.alpha for c in self.stop_info])

    @functools.cached_property
    def bodies(self) -> StackBodies:
        return stack_bodies(self.stack)

    @functools.cached_property
    def checks(self) -> PairChecks:
        return inter_segment_checks(self.bodies)

    @functools.cached_property
    def separation(self) -> PairChecks:
        return separation_checks(self.bodies)

    @classmethod
    def build(cls, stack: Stack) -> StackModel:
        n = stack.n
        coef = np.array([loop_coefficients(*s.params, loop=1) for s in stack.segments], float)
        k = np.array([[sp.k1 for sp in stack.springs], [sp.k2 for sp in stack.springs]], float)
        W = np.zeros((3 * n, n))
        c = np.zeros(3 * n)
        for i, seg in enumerate(stack.segments):
            for j, h in enumerate((seg.h1, seg.h2, seg.h3)):
                # link j of segment i is turned by 2 alpha of every segment below
                # and j alpha_i inside its own segment (eq. 3)
                W[3 * i + j, :i] = 2.0
                W[3 * i + j, i] = float(j)
                c[3 * i + j] = h
        size = float(sum(sum(s.params) for s in stack.segments))
        return cls(stack=stack, n=n, coef=coef, k=k, l0=stack.free_lengths(), W=W, c=c,
                   alpha_sing=np.array([singularities(s).alpha_sing for s in stack.segments]),
                   size=size, stiffness=float(max(k.max(), 1e-300)),
                   home_lengths=np.array([s.home_length for s in stack.segments]),
                   tension_only=np.array([sp.law == "tension-only" for sp in stack.springs]),
                   clearance=stack.clearance)


@functools.lru_cache(maxsize=256)
def _alpha_contact(segment: Segment, clearance: float, below: float,
                   above: float) -> ContactAngle:
    """alpha_contact, cached: the segments of a regular stack repeat one shape."""
    return alpha_contact(segment, clearance, below, above)


@functools.lru_cache(maxsize=64)
def model(stack: Stack) -> StackModel:
    """The (cached) :class:`StackModel` of a stack."""
    return StackModel.build(stack)


@dataclass(frozen=True)
class Eval:
    """One evaluation at (alpha, tau, F, M). Arrays (2, n) are (loop, segment)."""

    rho: FloatArray
    drho: FloatArray
    d2rho: FloatArray
    energy: float
    pi: float
    grad: FloatArray
    hess: FloatArray
    tip: FloatArray
    jac: FloatArray      # (3, n): d(x, y, theta)/d alpha
    lengths: FloatArray  # (2,)


#: What the kernel returns: (g, rho, rho', rho'', E, Pi, grad, Hess, tip, Jacobian, L).
KernelOut = tuple[FloatArray, FloatArray, FloatArray, FloatArray, float, float, FloatArray,
                  FloatArray, FloatArray, FloatArray, FloatArray]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _kernel(a: FloatArray, tau: FloatArray, pieces: FloatArray, per_piece: bool,
            load: FloatArray, coef: FloatArray, k: FloatArray, l0: FloatArray, W: FloatArray,
            c: FloatArray, slack_law: NDArray[np.bool_], fix: NDArray[np.bool_],
            r_given: FloatArray) -> KernelOut:  # pragma: no cover
    """The closed forms of the package docstring, one pass over the segments.

    Returns (g, rho, rho', rho'', E, Pi, grad, Hess, tip, Jacobian, L); arrays
    (2, n) are (loop, segment). Loop 2 is loop 1 mirrored (alpha -> -alpha):
    the even part of rho^2 is shared and the odd part changes sign. Where
    ``fix`` is set, (rho, rho', rho'') come from ``r_given`` (3, 2, n) instead.
    A tension-only spring (``slack_law``) has no force, energy or stiffness
    at or below its free length (rho <= l0 counts as slack). The cable
    tension of piece (j, i) is ``tau[j]`` (frictionless eyelets: one tension
    per cable), or ``pieces[j, i]`` where ``per_piece`` (eyelet friction,
    :mod:`tenstack.statics.capstan`); then Pi holds sum T_ji rho_ji, the
    potential of the piece tensions held fixed.
    """
    n = a.shape[0]
    g = np.empty((2, n))
    r = np.empty((2, n))
    r1 = np.empty((2, n))
    r2 = np.empty((2, n))
    grad = np.zeros(n)
    hess = np.zeros((n, n))
    lengths = np.zeros(2)
    energy = 0.0
    work = 0.0
    for i in range(n):
        K, P, Q, R, S = coef[i, 0], coef[i, 1], coef[i, 2], coef[i, 3], coef[i, 4]
        c1, s1 = np.cos(a[i]), np.sin(a[i])
        c2, s2 = np.cos(2.0 * a[i]), np.sin(2.0 * a[i])
        even, odd = K + P * c1 + R * c2, Q * s1 + S * s2
        de, do = -P * s1 - 2.0 * R * s2, Q * c1 + 2.0 * S * c2
        d2e, d2o = -P * c1 - 4.0 * R * c2, -Q * s1 - 4.0 * S * s2
        for j in range(2):
            sg = 1.0 if j == 0 else -1.0
            gj = even + sg * odd
            g[j, i] = gj
            if fix[j, i]:
                rj, d1, d2 = r_given[0, j, i], r_given[1, j, i], r_given[2, j, i]
            else:
                rj = np.sqrt(max(gj, 0.0))
                d1 = (de + sg * do) / (2.0 * rj)
                d2 = ((d2e + sg * d2o) - 2.0 * d1 * d1) / (2.0 * rj)
            r[j, i] = rj
            r1[j, i], r2[j, i] = d1, d2
            ext = rj - l0[i]
            kj = 0.0 if slack_law[i] and ext <= 0.0 else k[j, i]
            tj = pieces[j, i] if per_piece else tau[j]
            f = kj * ext + tj           # spring and cable act along the same line
            energy += 0.5 * kj * ext * ext
            lengths[j] += rj
            work += tj * rj
            grad[i] += f * d1
            hess[i, i] += f * d2 + kj * d1 * d1
    fx, fy, mom = load[0], load[1], load[2]
    jac = np.zeros((3, n))
    x = 0.0
    y = 0.0
    th = 0.0
    for i in range(n):
        th += 2.0 * a[i]
        jac[2, i] = 2.0
    for q in range(W.shape[0]):
        phi = 0.0
        for i in range(n):
            phi += W[q, i] * a[i]
        csp, ccp = c[q] * np.sin(phi), c[q] * np.cos(phi)
        x -= csp
        y += ccp
        w = -fx * csp + fy * ccp
        for i in range(n):
            jac[0, i] -= ccp * W[q, i]
            jac[1, i] -= csp * W[q, i]
            for l in range(n):
                hess[i, l] += w * W[q, i] * W[q, l]
    for i in range(n):
        grad[i] += -fx * jac[0, i] - fy * jac[1, i] - 2.0 * mom
    if per_piece:
        pi = energy + work - fx * x - fy * y - mom * th
    else:  # the frictionless sum in its own order: the same bits as without friction
        pi = energy + tau[0] * lengths[0] + tau[1] * lengths[1] - fx * x - fy * y - mom * th
    tip = np.array([x, y, th])
    return g, r, r1, r2, energy, pi, grad, hess, tip, jac, lengths


@functools.lru_cache(maxsize=64)
def _no_fix(n: int) -> tuple[NDArray[np.bool_], FloatArray, FloatArray]:
    return np.zeros((2, n), bool), np.zeros((3, 2, n)), np.zeros((2, n))


_NO_TAU = np.zeros(2)


#: Below this fraction of the stack's size a piece's rho' is taken one-sided (see
#: :func:`piece`): the direction of a d_j - a_j this short is lost in rounding.
ONE_SIDED = 1e-8


def local_vertex(seg: Segment, name: str, alpha: float, below: float = 0.0,
                 above: float = 0.0) -> tuple[complex, complex, complex]:
    """A vertex of one segment in its base frame and its first two alpha-derivatives,
    as complex numbers: z = sum L i^q e^(i k alpha), z' = sum i k z_m, z'' = -sum k^2 z_m
    (the phasors of :func:`tenstack.kinematics.bodies.segment_points`)."""
    z, dz, d2z = 0j, 0j, 0j
    for t in segment_points(*seg.params, below=below, above=above)[name]:
        zm = t.length * (1j ** t.quarter) * complex(math.cos(t.k * alpha), math.sin(t.k * alpha))
        z += zm
        dz += 1j * t.k * zm
        d2z -= t.k * t.k * zm
    return z, dz, d2z


def piece(seg: Segment, alpha: float, loop: int, size: float) -> tuple[float, float, float]:
    """(rho, rho', rho'') of one cable piece from the vector V = d_j - a_j (eqs. 2-6).

    rho = |V|, rho' = V.V'/rho, rho'' = (V.V'' + (V x V')^2/rho^2)/rho (the
    square root of rho^2 would lose half the digits near zero). A piece of zero
    length is a contact of the eyelets d_j and a_j (the box stop alpha_contact,
    :mod:`tenstack.statics.contacts`); rho = |V| is not differentiable there,
    and the derivatives are those from the feasible side |alpha| < alpha_contact,
    i.e. towards alpha = 0: rho' = -sgn(alpha) |V'|, rho'' = -sgn(alpha) V'.V''/|V'|
    (rho = |V'| |da| + sgn(da) V'.V'' da^2/(2|V'|) + ...). So the equilibrium
    pressed against that contact is found and its KKT residual is exact.
    """
    z1, dz1, d2z1 = local_vertex(seg, f"d{loop}", alpha)
    z0, dz0, d2z0 = local_vertex(seg, f"a{loop}", alpha)
    v = (z1 - z0, dz1 - dz0, d2z1 - d2z0)
    V, dV, d2V = v
    r = float(rho(*seg.params, alpha, loop))
    if r <= ONE_SIDED * size:
        sgn = -1.0 if alpha > 0 else 1.0
        sp = abs(dV)
        return r, sgn * sp, sgn * (dV.real * d2V.real + dV.imag * d2V.imag) / max(sp, 1e-300)
    d1 = (V.real * dV.real + V.imag * dV.imag) / r
    cross = V.real * dV.imag - V.imag * dV.real
    return r, d1, ((V.real * d2V.real + V.imag * d2V.imag) + (cross / r) ** 2) / r


def evaluate(m: StackModel, a: FloatArray, tau: FloatArray, load: FloatArray) -> Eval:
    """Pi, grad Pi, Hess Pi at alpha for tensions tau and load (Fx, Fy, M).

    ``tau`` is (2,): one tension per cable (frictionless eyelets), or (2, n):
    the tension of every piece, per cable, base to tip (eyelet friction); Pi
    is then the potential of those piece tensions held fixed.

    The trigonometric polynomial of rho^2 is evaluated by a small compiled
    kernel on the model's coefficients (from
    :func:`tenstack.model.segment.loop_coefficients`) for speed; the tests check it
    against :func:`tenstack.model.segment.rho_squared` and
    :func:`tenstack.analysis.energy.energy` at every order. Near a zero-length piece
    sqrt(rho^2) loses half the digits, so that piece then comes from its
    vector (:func:`piece`).
    """
    a = np.ascontiguousarray(a, dtype=np.float64)
    tau = np.ascontiguousarray(tau, dtype=np.float64)
    load = np.ascontiguousarray(load, dtype=np.float64)
    fix, given, pieces = _no_fix(m.n)
    per_piece = tau.ndim == 2
    if per_piece:
        tau, pieces = _NO_TAU, tau
    out = _kernel(a, tau, pieces, per_piece, load, m.coef, m.k, m.l0, m.W, m.c, m.tension_only,
                  fix, given)
    small = out[0] < 1e-6 * m.coef[:, 0].min()
    if small.any():
        given = np.zeros((3, 2, m.n))
        for j, i in zip(*np.nonzero(small), strict=True):
            given[:, j, i] = piece(m.stack.segments[i], float(a[i]), int(j) + 1, m.size)
        out = _kernel(a, tau, pieces, per_piece, load, m.coef, m.k, m.l0, m.W, m.c,
                      m.tension_only, small, given)
    _g, r, r1, r2, energy, pi, grad, hess, tip, jac, lengths = out
    return Eval(r, r1, r2, float(energy), float(pi), grad, hess, tip, jac, lengths)


def load_vector(tip_force: ArrayLike, tip_moment: float) -> FloatArray:
    """(Fx, Fy, M), validated: a tip force of two finite numbers and a finite moment."""
    fvec = np.asarray(tip_force, dtype=float).reshape(-1)
    if fvec.shape != (2,) or not np.all(np.isfinite(fvec)):
        raise ValueError(f"tip force must be two finite numbers (Fx, Fy), got {tip_force!r}")
    mom = float(tip_moment)
    if not math.isfinite(mom):
        raise ValueError(f"tip moment must be finite, got {tip_moment!r}")
    return np.array([fvec[0], fvec[1], mom])


def joint_angles(m: StackModel, alphas: ArrayLike) -> FloatArray:
    """n finite joint angles, validated."""
    a = np.asarray(alphas, dtype=float).reshape(-1)
    if a.shape != (m.n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"expected {m.n} finite joint angles, got {alphas!r}")
    return a


def potential(stack: Stack, alphas: ArrayLike, tensions: ArrayLike = (0.0, 0.0),
              tip_force: ArrayLike = (0.0, 0.0),
              tip_moment: float = 0.0) -> tuple[float, FloatArray, FloatArray]:
    """(Pi, grad Pi, Hess Pi) at ``alphas`` for tension control (analytic).

    With tensions = the KKT multipliers this is also the Lagrangian of length
    control, so its gradient is the KKT stationarity residual. ``tensions``
    (2, n) are piece tensions (eyelet friction): grad Pi is then the
    equilibrium residual of virtual work, dE/dalpha + sum_k T_k drho_k/dalpha
    - load terms (Hess Pi lacks the derivatives of the T_k).
    """
    m = model(stack)
    tau = np.asarray(tensions, dtype=float)
    tau = tau.reshape(2, m.n) if tau.size == 2 * m.n and tau.ndim == 2 else tau.reshape(2)
    ev = evaluate(m, joint_angles(m, alphas), tau, load_vector(tip_force, tip_moment))
    return ev.pi, ev.grad, ev.hess


def tip_derivatives(stack: Stack, alphas: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Tip pose (x, y, theta), its Jacobian (3, n) and Hessian (3, n, n), analytic.

    From the phasor form p = i sum_m c_m exp(i w_m . alpha): dp/dalpha_k =
    sum c_m w_mk (-cos, -sin)(phi_m), d2p/dalpha_k dalpha_l =
    sum c_m w_mk w_ml (sin, -cos)(phi_m); theta = 2 sum alpha is linear.
    """
    m = model(stack)
    a = joint_angles(m, alphas)
    phi = m.W @ a
    sp, cp = m.c * np.sin(phi), m.c * np.cos(phi)
    tip = np.array([-sp.sum(), cp.sum(), 2 * a.sum()])
    jac = np.vstack([-(cp @ m.W), -(sp @ m.W), np.full(m.n, 2.0)])
    hess = np.stack([(m.W.T * sp) @ m.W, -(m.W.T * cp) @ m.W, np.zeros((m.n, m.n))])
    return tip, jac, hess
