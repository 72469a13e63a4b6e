"""The total energy E_t of many designs at once (numba, parallel; section 4).

The batch route of :func:`tenstack.analysis.energy.total_energy` (the scalar
reference, adaptive quadrature), beside :mod:`tenstack.batch.alpha_sing`:

    E_t = int_{-a}^{a} E d alpha,   a = alpha_sing,
        = 1/2 (k1 + k2) (int rho1^2 - 2 l0 int rho1 + 2 a l0^2),

because int rho1^2 = int rho2^2 (closed form,
:func:`tenstack.analysis.energy.closed_integral_rho_squared`) and int rho1 = int rho2
over the symmetric interval (rho2(alpha) = rho1(-alpha)). Only int rho1 needs
quadrature. With t = tan(alpha/2), rho1^2 = Q(t) / (1 + t^2)^2 where Q is
:func:`tenstack.roots.certified.half_angle_quartic` of rho1^2's coefficients
(:func:`tenstack.model.segment.rho_squared_coefficients`), and d alpha =
2 dt / (1 + t^2), so

    int_{-a}^{a} rho1 d alpha = int_0^T 2 (sqrt Q(t) + sqrt Q(-t)) / (1 + t^2)^2 dt,
    T = tan(a/2) <= 1:

no trigonometric function inside the integral, one square root per node.

Accuracy where it is hard: inside (-a, a) rho1 is monotone (its critical
points are the singular angles), so a near-kink (rho1 -> 0, a near-double
zero of Q) can only sit at an end, t = T after folding. The kernel grades its
mesh towards t = T by the distance to the nearest zero of Q (estimated from
the local quadratic model at each end): panels [0, 1/2], [1/2, 3/4], ... of T,
the last no longer than that distance, 10-point Gauss on each. Tests compare
with mpmath's tanh-sinh quadrature on random and near-kink designs.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.analysis.energy import closed_integral_rho_squared
from tenstack.analysis.energy import total_energy as scalar_total_energy
from tenstack.batch.parallel import flat_inputs, launch
from tenstack.batch.validity import valid_design
from tenstack.model.segment import Segment, check_design, home_length, rho_squared_coefficients
from tenstack.model.springs import PAPER_FREE_LENGTH_RATIO, Springs
from tenstack.roots import fast

FloatArray = NDArray[np.float64]

#: 10-point Gauss-Legendre rule on [-1, 1] (exact to degree 19): the rule of
#: every panel of the graded mesh.
G10_NODES, G10_WEIGHTS = np.polynomial.legendre.leggauss(10)
#: Most panels of the graded mesh (the last one is T 2^-(n-1) long).
_MAX_PANELS = 50
#: Designs per block of the lock-step quadrature.
_BLOCK = 1024

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")
_coefficients = _jit(rho_squared_coefficients)
_closed = _jit(closed_integral_rho_squared)
_home_length = _jit(home_length)
#: alpha_sing <= pi/2 always (section 3); a hair more is allowed for rounding.
_A_MAX = math.pi / 2 + 1e-12


@_jit
def _folded(c0: float, c1: float, c2: float, c3: float, c4: float, t: float) -> float:
    """(sqrt Q(t) + sqrt Q(-t)) / (1 + t^2)^2: 1/2 the integrand of int rho1 in t.

    Q is split into its even and odd parts so both signs share the work;
    rounding can make Q a hair negative at a kink, where rho = 0: clamp.
    """
    t2 = t * t
    even = (c4 * t2 + c2) * t2 + c0
    odd = t * (c3 * t2 + c1)
    s = 1.0 + t2
    return (math.sqrt(max(even + odd, 0.0)) + math.sqrt(max(even - odd, 0.0))) / (s * s)


@_jit
def _kink_distance(c0: float, c1: float, c2: float, c3: float, c4: float, T: float) -> float:
    """Distance from t = T to the nearest zero of Q(t) or of Q(-t), from the
    local quadratic model q0 + q1 d + q2 d^2 of each at the end (the only
    place rho can come near zero, see the module docstring)."""
    best = math.inf
    for sgn in (1.0, -1.0):
        t = sgn * T
        q0 = (((c4 * t + c3) * t + c2) * t + c1) * t + c0
        q1 = abs(((4.0 * c4 * t + 3.0 * c3) * t + 2.0 * c2) * t + c1)
        q2 = (6.0 * c4 * t + 3.0 * c3) * t + c2
        q0 = max(q0, 0.0)
        disc = q1 * q1 - 4.0 * q0 * q2
        if disc < 0.0:
            d = math.sqrt(q0 / q2)  # a complex pair: |d|^2 = q0 / q2
        else:
            d = 2.0 * q0 / (q1 + math.sqrt(disc)) if q1 + math.sqrt(disc) > 0.0 else math.inf
        best = min(best, d)
    return best


@_jit
def _panel_sums(C: FloatArray, idx: NDArray[np.int64], na: int, lo: float, hi_inner: float,
                panels: NDArray[np.int64], p: int, xs: FloatArray, ws: FloatArray,
                acc: FloatArray, work: FloatArray) -> None:
    """Add panel p's Gauss sum to acc[j] for the na designs j = idx[:na].

    Gathers the active designs into ``work`` first, so the node loop runs
    over contiguous designs and vectorizes (no reduction inside it). A
    design's last panel ends at 1 instead of ``hi_inner``.
    """
    for k in range(na):
        j = idx[k]
        T = C[5, j]
        hi = 1.0 if panels[j] == p + 1 else hi_inner
        work[0, k], work[1, k], work[2, k] = C[0, j], C[1, j], C[2, j]
        work[3, k], work[4, k] = C[3, j], C[4, j]
        work[5, k] = 0.5 * (hi - lo) * T  # half-width
        work[6, k] = 0.5 * (hi + lo) * T  # midpoint
        work[7, k] = 0.0
    for q in range(xs.size):
        x = xs[q]
        w = ws[q]
        for k in range(na):
            half = work[5, k]
            work[7, k] += w * half * _folded(work[0, k], work[1, k], work[2, k], work[3, k],
                                             work[4, k], work[6, k] + half * x)
    for k in range(na):
        acc[idx[k]] += work[7, k]


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _total_energy_kernel(h1: FloatArray, h2: FloatArray, h3: FloatArray, l1: FloatArray,
                         l2: FloatArray, a: FloatArray, k1: FloatArray, k2: FloatArray,
                         free: FloatArray, is_ratio: bool, xs: FloatArray, ws: FloatArray,
                         out: FloatArray) -> None:
    """E_t of every design into ``out``.

    int_0^T 2 F dt on a mesh graded towards t = T: panels [0, 1/2], [1/2, 3/4],
    ..., [1 - 2^-(k-1), 1] (in units of T), 10-point Gauss on each, with k
    chosen so the last panel is no longer than the distance to the nearest
    zero of Q: every panel then sees its nearest singularity at least one
    panel length away (Gauss-10 error ~ 4.6^-20 of the panel's share).
    Each design sums its panels in order and each panel's nodes in order,
    so the result does not depend on the block or thread it ran in.
    ``free`` is l0, or the ratio l0 / home length when ``is_ratio``. An
    invalid input gives NaN (the caller then says which).
    """
    n = out.size
    for blk in numba.prange((n + _BLOCK - 1) // _BLOCK):
        s0 = blk * _BLOCK
        m = min(n, s0 + _BLOCK) - s0
        C = np.empty((7, _BLOCK))
        work = np.empty((8, _BLOCK))
        acc = np.zeros(_BLOCK)
        panels = np.zeros(_BLOCK, np.int64)
        idx = np.empty(_BLOCK, np.int64)
        l0 = np.empty(_BLOCK)
        most = 0
        for j in range(m):
            i = s0 + j
            home = _home_length(h1[i], h2[i], h3[i], l1[i], l2[i])
            l0[j] = free[i] * home if is_ratio else free[i]
            ok = (valid_design(h1[i], h2[i], h3[i], l1[i], l2[i])
                  and 0.0 <= a[i] <= _A_MAX and 0.0 <= k1[i] < math.inf
                  and 0.0 <= k2[i] < math.inf and 0.0 <= l0[j] < math.inf
                  and (not is_ratio or free[i] <= 1.0))
            if not ok:
                C[6, j] = math.nan
                continue
            K, P, Q, R, S = _coefficients(h1[i], h2[i], h3[i], l1[i], l2[i])
            c0, c1, c2, c3, c4 = fast._half_angle_quartic(K, P, Q, R, S, False)
            T = math.tan(0.5 * a[i])
            C[0, j], C[1, j], C[2, j], C[3, j], C[4, j], C[5, j] = c0, c1, c2, c3, c4, T
            # sin a and sin 2a from t = tan(a/2): rational, no further libm call
            u = 1.0 + T * T
            sin_a = 2.0 * T / u
            C[6, j] = _closed(home * home, P, R, a[i], sin_a, 2.0 * sin_a * (1.0 - T * T) / u)
            if T > 0.0 and l0[j] != 0.0:
                dist = _kink_distance(c0, c1, c2, c3, c4, T)
                k = 1
                last = T  # length of the last panel, T 2^-(k-1) (halving is exact)
                while k < _MAX_PANELS and last > dist:
                    last *= 0.5
                    k += 1
                panels[j] = k
                most = max(most, k)
        lo = 0.0
        gap = 0.5  # 1 - hi of the inner panel p: 2^-(p+1), exact
        na = 0
        for j in range(m):
            if panels[j] > 0:
                idx[na] = j
                na += 1
        for p in range(most):
            hi = 1.0 - gap
            _panel_sums(C, idx, na, lo, hi, panels, p, xs, ws, acc, work)
            # the designs with a further panel: filter the active list in place
            # (cost ~ panels in all, not levels x block)
            keep = 0
            for k in range(na):
                if panels[idx[k]] > p + 1:
                    idx[keep] = idx[k]
                    keep += 1
            na = keep
            lo = hi
            gap *= 0.5
        for j in range(m):
            i = s0 + j
            irho = 2.0 * acc[j]
            out[i] = 0.5 * (k1[i] + k2[i]) * (C[6, j] - 2.0 * l0[j] * irho
                                              + 2.0 * a[i] * l0[j] * l0[j])


def total_energy(h1: ArrayLike, h2: ArrayLike, h3: ArrayLike, l1: ArrayLike, l2: ArrayLike,
                 *, alpha_sing: ArrayLike | None = None, k1: ArrayLike = 1.0,
                 k2: ArrayLike = 1.0, free_length_ratio: ArrayLike | None = None,
                 free_length: ArrayLike | None = None) -> FloatArray:
    """E_t = int_{-alpha_sing}^{alpha_sing} E d alpha (section 4, eq. 11) for a batch.

    Broadcasts like numpy. ``alpha_sing`` defaults to
    :func:`tenstack.batch.alpha_sing.alpha_sing` of the designs; the free length is
    ``free_length`` or ``free_length_ratio`` (default the paper's 0.4) times
    the home length. Agrees with :func:`tenstack.analysis.energy.total_energy` to
    about 1e-12 relative (tests check 1e-10 against mpmath).
    """
    from tenstack.batch.alpha_sing import alpha_sing as _alpha_sing

    if free_length is not None and free_length_ratio is not None:
        raise ValueError("give free_length or free_length_ratio, not both")
    params = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64)
                                   for v in (h1, h2, h3, l1, l2)))
    a = _alpha_sing(*params) if alpha_sing is None else np.asarray(alpha_sing, np.float64)
    is_ratio = free_length is None
    free = np.asarray(free_length if free_length is not None else PAPER_FREE_LENGTH_RATIO
                      if free_length_ratio is None else free_length_ratio, np.float64)
    shape, flat = flat_inputs(*params, a, k1, k2, free)
    out = np.empty(flat[0].size)
    if out.size:
        launch(_total_energy_kernel, *flat, is_ratio, G10_NODES, G10_WEIGHTS, out)
    bad = np.flatnonzero(~np.isfinite(out))
    if bad.size:
        _validate(flat, is_ratio)
    for i in bad:  # valid but unsettled (never seen): QUADPACK decides
        seg = Segment(*(float(x[i]) for x in flat[:5]))
        l0i = float(flat[8][i]) * (seg.home_length if is_ratio else 1.0)
        springs = Springs(float(flat[6][i]), float(flat[7][i]), free_length=l0i)
        out[i] = scalar_total_energy(seg, springs, float(flat[5][i]))
    return out.reshape(shape)


def check_linear_law(springs: Springs) -> None:
    """Refuse a spring law the kernel does not integrate (it integrates eq. 11 as written).

    Every batch entry point (sweeps, the energy and Pareto searches) calls it
    before computing, so a ``tension-only`` request is never answered with the
    linear law's numbers.
    """
    if springs.law != "linear":
        raise ValueError(f"spring law {springs.law!r} is not supported by the batch E_t kernel, "
                         "which integrates eq. (11) as written: use the linear law "
                         "(--spring-law linear), or analysis.energy.total_energy per design")


def total_energy_for(params: Sequence[ArrayLike], alpha_sing: ArrayLike,
                     springs: Springs | None = None) -> FloatArray:
    """:func:`total_energy` of the designs ``params`` = (h1, h2, h3, l1, l2) with ``springs``.

    The one adapter from a :class:`~tenstack.model.springs.Springs` (default: the
    paper's) to the kernel's keyword arguments, for the design searches and sweeps.
    Raises ``ValueError`` for a law other than ``linear`` (:func:`check_linear_law`).
    """
    springs = Springs() if springs is None else springs
    check_linear_law(springs)
    a = np.asarray(alpha_sing, dtype=np.float64)
    if a.size == 0:
        return np.empty(a.shape)
    return total_energy(*params, alpha_sing=a, k1=springs.k1, k2=springs.k2,
                        free_length_ratio=springs.free_length_ratio,
                        free_length=springs.free_length)


def _validate(flat: list[FloatArray], is_ratio: bool) -> None:
    """Raise ValueError naming the first invalid input (the kernel gave NaN)."""
    check_design(*flat[:5])
    a, ka, kb, free = flat[5:]
    if np.any(~np.isfinite(a) | (a < 0) | (a > _A_MAX)):
        raise ValueError("alpha_sing must lie in [0, pi/2]")
    for name, k in (("k1", ka), ("k2", kb)):
        if np.any(~np.isfinite(k) | (k < 0)):
            raise ValueError(f"{name} must be finite and >= 0")
    if is_ratio and np.any(~np.isfinite(free) | (free < 0) | (free > 1)):
        raise ValueError("free_length_ratio must lie in [0, 1]")
    if not is_ratio and np.any(~np.isfinite(free) | (free < 0)):
        raise ValueError("free_length must be finite and >= 0")


__all__ = ["G10_NODES", "G10_WEIGHTS", "check_linear_law", "total_energy", "total_energy_for"]
