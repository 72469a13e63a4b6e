"""Compiled gap checks for one pose (numba): the continuation's test at every step.

The same distances as :func:`tenstack.kinematics.clearance.gaps` (which the
tests hold it to), without numpy's per-call overhead on a few dozen rows.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@numba.njit(cache=True, nogil=True)
def gap_kernel(P: FloatArray, ve: IntArray, ve_pair: IntArray, ee: IntArray,
                ee_pair: IntArray, edges: IntArray, K: int,
                ) -> tuple[FloatArray, IntArray, FloatArray]:  # pragma: no cover - compiled
    """:func:`~tenstack.kinematics.clearance.point_segment` and
    :func:`~tenstack.kinematics.clearance.penetration` per check row, reduced per pair."""
    gap = np.full(K, np.inf)
    best = np.zeros(K, np.int64)
    tb = np.zeros(K)
    for r in range(ve.shape[0]):
        v, e = ve[r, 0], ve[r, 1]
        ax, ay = P[edges[e, 0], 0], P[edges[e, 0], 1]
        abx, aby = P[edges[e, 1], 0] - ax, P[edges[e, 1], 1] - ay
        den = max(abx * abx + aby * aby, 1e-300)
        t = min(max(((P[v, 0] - ax) * abx + (P[v, 1] - ay) * aby) / den, 0.0), 1.0)
        d = np.hypot(P[v, 0] - (ax + t * abx), P[v, 1] - (ay + t * aby))
        k = ve_pair[r]
        if d < gap[k]:
            gap[k], best[k], tb[k] = d, r, t
    deep = np.zeros(K)
    for r in range(ee.shape[0]):
        a, b = edges[ee[r, 0]], edges[ee[r, 1]]
        s = np.empty(4)
        for q, (p, u0, u1) in enumerate(((a[0], b[0], b[1]), (a[1], b[0], b[1]),
                                         (b[0], a[0], a[1]), (b[1], a[0], a[1]))):
            ux, uy = P[u1, 0] - P[u0, 0], P[u1, 1] - P[u0, 1]
            nrm = max(np.hypot(ux, uy), 1e-300)
            s[q] = (ux * (P[p, 1] - P[u0, 1]) - uy * (P[p, 0] - P[u0, 0])) / nrm
        if s[0] * s[1] < 0 and s[2] * s[3] < 0:
            depth = min(min(abs(s[0]), abs(s[1])), min(abs(s[2]), abs(s[3])))
            k = ee_pair[r]
            deep[k] = max(deep[k], depth)
    for k in range(K):
        if deep[k] > 0:
            gap[k] = -deep[k]
    return gap, best, tb


@numba.njit(cache=True, nogil=True)
def positions_kernel(length: FloatArray, ure: FloatArray, uim: FloatArray, w: FloatArray,
                      a: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """:meth:`StackBodies.positions` for one pose, compiled (the phasor sums)."""
    V, M, n = w.shape
    P = np.zeros((V, 2))
    for v in range(V):
        for q in range(M):
            if length[v, q] == 0.0:
                continue
            phi = 0.0
            for i in range(n):
                phi += w[v, q, i] * a[i]
            c, s = np.cos(phi), np.sin(phi)
            P[v, 0] += length[v, q] * (ure[v, q] * c - uim[v, q] * s)
            P[v, 1] += length[v, q] * (ure[v, q] * s + uim[v, q] * c)
    return P
