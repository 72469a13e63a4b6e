"""alpha_sing for whole batches of designs (numba, parallel; section 3).

The fast route of :mod:`tenstack.analysis.singularity`: a rounding-error test
sends every design the kernel cannot decide to the certified route.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from tenstack.analysis.singularity import alpha_sing_certified
from tenstack.batch.parallel import flat_inputs, launch
from tenstack.batch.validity import valid_design
from tenstack.model.segment import (
    Segment,
    check_design,
    rho_squared_coefficients,
)
from tenstack.roots import fast

_coefficients = numba.njit(cache=True, nogil=True)(rho_squared_coefficients)
#: Designs per block of the batch kernel: small enough to stay in L1 cache.
_BLOCK = 512
#: Halley steps in lock-step; 7 converge for ~99 % of the paper's designs.
_HALLEY_STEPS = 7


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _singularity_block(h1: NDArray[np.float64], h2: NDArray[np.float64], h3: NDArray[np.float64],
                l1: NDArray[np.float64], l2: NDArray[np.float64], s0: int, m: int,
                A: NDArray[np.float64]) -> None:
    """Quartic of eq. (9) for designs s0 .. s0+m-1 into the rows of A.

    Rows 0-4: p's coefficients (sign chosen so that p(0) <= 0), 5: their error
    bound v, 6: t (0, Halley's start), 7: last step, 8: answer, 9-13: the
    coefficient magnitudes.
    """
    for j in range(m):
        i = s0 + j
        _K, P, Q, R, S = _coefficients(h1[i], h2[i], h3[i], l1[i], l2[i])
        size = h1[i] + h2[i] + h3[i] + l1[i] + l2[i]
        c0, c1, c2, c3, c4 = fast._half_angle_quartic(0.0, Q, -P, 2.0 * S, -2.0 * R,
                                                             False)
        m0, m1, m2, m3, m4 = fast._half_angle_quartic(0.0, abs(Q), abs(P), abs(2.0 * S),
                                                             abs(2.0 * R), True)
        sg = -1.0 if c0 > 0.0 else 1.0
        A[0, j], A[1, j], A[2, j], A[3, j], A[4, j] = sg * c0, sg * c1, sg * c2, sg * c3, sg * c4
        A[5, j] = 16.0 * fast._EPS * (max(m0, m1, m2, m3, m4) + 16.0 * size * size)
        A[6, j], A[7, j] = 0.0, 1.0
        A[9, j], A[10, j], A[11, j], A[12, j], A[13, j] = m0, m1, m2, m3, m4


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _certify_block(A: NDArray[np.float64], m: int) -> None:
    for j in range(m):
        A[8, j] = fast.certify_nearest(A[0, j], A[1, j], A[2, j], A[3, j], A[4, j],
                                              A[9, j], A[10, j], A[11, j], A[12, j], A[13, j],
                                              A[5, j], A[6, j], A[7, j])


@numba.njit(cache=True, parallel=True, error_model="numpy")
def _alpha_sing_kernel(h1: NDArray[np.float64], h2: NDArray[np.float64],
                       h3: NDArray[np.float64], l1: NDArray[np.float64],
                       l2: NDArray[np.float64], out: NDArray[np.float64]) -> None:
    """alpha_sing of every design into ``out``; -1 where only the certified
    route can decide. Per block of designs, four routes, each proving its
    answer to ROOT_TOL or declining:

    1. Halley from t = 0 in lock-step, :func:`fast.certify_nearest`;
    2. the same from -t/2 for the designs that failed (Halley from 0 misses
       mostly when the nearest root lies on the other side of t = 0);
    3. :func:`fast.smallest_root_fast` (Descartes isolation);
    4. :func:`fast.smallest_root_kernel` (derivative cascade).
    """
    n = out.size
    for blk in numba.prange((n + _BLOCK - 1) // _BLOCK):
        s0 = blk * _BLOCK
        m = min(n, s0 + _BLOCK) - s0
        A = np.empty((14, _BLOCK))
        B = np.empty((14, _BLOCK))
        idx = np.empty(_BLOCK, np.int64)
        _singularity_block(h1, h2, h3, l1, l2, s0, m, A)
        fast.halley_steps(A[0], A[1], A[2], A[3], A[4], A[6], A[7], m, _HALLEY_STEPS)
        _certify_block(A, m)
        nf = 0
        for j in range(m):
            if A[8, j] < 0.0:
                idx[nf] = j
                nf += 1
        if nf:
            for k in range(nf):
                B[:, k] = A[:, idx[k]]
                B[6, k] = -0.5 * A[6, idx[k]]
                B[7, k] = 1.0
            fast.halley_steps(B[0], B[1], B[2], B[3], B[4], B[6], B[7], nf,
                                     _HALLEY_STEPS)
            _certify_block(B, nf)
            for k in range(nf):
                A[8, idx[k]] = B[8, k]
        work = np.empty(25)
        for j in range(m):
            i = s0 + j
            # an invalid design gives NaN, so the caller validates only when one is there
            if not valid_design(h1[i], h2[i], h3[i], l1[i], l2[i]):
                out[i] = math.nan
                continue
            # p(0) must be decided for the lock-step certificate (it assumes c0 < 0)
            r = A[8, j] if abs(A[0, j]) > A[5, j] + 16.0 * fast._EPS * A[9, j] else -1.0
            if r < 0.0:
                _K, P, Q, R, S = _coefficients(h1[i], h2[i], h3[i], l1[i], l2[i])
                size = h1[i] + h2[i] + h3[i] + l1[i] + l2[i]
                # d(rho1^2)/d alpha, eq. (9)
                r = fast.smallest_root_fast(0.0, Q, -P, 2.0 * S, -2.0 * R, size * size)
                if r < 0.0:
                    r = fast.smallest_root_kernel(0.0, Q, -P, 2.0 * S, -2.0 * R,
                                                         size * size, work)
            out[s0 + j] = r


def alpha_sing(h1: ArrayLike, h2: ArrayLike, h3: ArrayLike, l1: ArrayLike,
               l2: ArrayLike) -> NDArray[np.float64]:
    """alpha_sing for a whole batch of designs (numpy broadcasting), radians.

    Error <= 1e-9 rad against :func:`tenstack.analysis.singularity.singularities`:
    the kernel bounds its own rounding error and hands every design it cannot
    decide (double or triple roots, near-double roots) to the certified route. Raises ``ValueError``
    naming the parameter if any design is invalid.
    """
    shape, flat = flat_inputs(h1, h2, h3, l1, l2)
    out = np.empty(flat[0].size)
    if out.size:
        launch(_alpha_sing_kernel, *flat, out)
    # one pass finds both the invalid designs (NaN) and the undecided ones (-1)
    rest = np.flatnonzero(~(out >= 0))
    if rest.size and np.isnan(out[rest]).any():
        check_design(*flat)  # raises, naming the parameter
    for i in rest:
        out[i] = alpha_sing_certified(Segment(*(float(a[i]) for a in flat)))
    return out.reshape(shape)


def fallback_fraction(h1: ArrayLike, h2: ArrayLike, h3: ArrayLike, l1: ArrayLike,
                      l2: ArrayLike) -> float:
    """Share of designs the fast kernel hands to the certified route (diagnostics)."""
    _shape, flat = flat_inputs(h1, h2, h3, l1, l2)
    out = np.empty(flat[0].size)
    launch(_alpha_sing_kernel, *flat, out)
    return float(np.mean(out < 0)) if out.size else 0.0


