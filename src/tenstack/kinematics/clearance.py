"""How far apart the bodies of a stack are: gaps, crossings, contact features.

Inside one segment the bodies can only touch as its own alpha moves them, so
that part of feasibility is the exact bound |alpha_i| <= alpha_contact_i of
:mod:`tenstack.analysis.contact`. What remains are the bodies of different
segments (a curled stack whose upper plates reach a lower one): this module
measures them, for one pose or a whole batch.

For two bodies that are not joined the gap is the smallest distance between
their edges -- the smallest of the vertex-to-edge distances -- or, where two
edges cross (the bodies pass through each other), minus the penetration: the
smallest distance an edge end would have to move to undo the crossing. A pose
is feasible where every gap is >= the clearance c.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from tenstack.kinematics.bodies import StackBodies, segment_triples

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True, eq=False)
class PairChecks:
    """What to measure between the body pairs that only several alphas move apart.

    ``pairs`` (K, 2) body indices; per check row a pair index and either a
    (vertex, edge) or an (edge, edge) index pair.
    """

    bodies: StackBodies
    pairs: IntArray
    ve_pair: IntArray
    ve: IntArray        # (vertex, edge)
    ee_pair: IntArray
    ee: IntArray        # (edge, edge)

    @cached_property
    def names(self) -> tuple[tuple[str, str], ...]:
        b = self.bodies.bodies
        return tuple((b[i].name, b[j].name) for i, j in self.pairs)


def inter_segment_checks(sb: StackBodies) -> PairChecks:
    """Vertex-edge and edge-edge checks of every pair of bodies in different segments."""
    triples = segment_triples(sb.n)
    nb = len(sb.bodies)
    return pair_checks(sb, [(i, j) for i in range(nb) for j in range(i + 1, nb)
                            if not any(i in t and j in t for t in triples)])


def separation_checks(sb: StackBodies) -> PairChecks:
    """Checks of every pair of bodies that are not joined: those that may not touch.

    These are the inter-segment pairs and, inside a segment, the base and the
    plate when a spine (h2 > 0) separates them.
    """
    nb = len(sb.bodies)
    joined = {frozenset((j.first, j.second)) for j in sb.joints}
    return pair_checks(sb, [(i, j) for i in range(nb) for j in range(i + 1, nb)
                            if frozenset((i, j)) not in joined])


def pair_checks(sb: StackBodies, pairs: list[tuple[int, int]]) -> PairChecks:
    """Vertex-edge and edge-edge checks of the body ``pairs`` (rows of a pair contiguous)."""
    nb = len(sb.bodies)
    vidx = {v: k for k, v in enumerate(sb.vertices)}
    body_vertices = [[vidx[v] for v in b.vertices] for b in sb.bodies]
    body_edges = [[int(e) for e in np.flatnonzero(sb.edge_body == b)] for b in range(nb)]
    ve_pair, ve, ee_pair, ee = [], [], [], []
    for k, (i, j) in enumerate(pairs):
        for x, y in ((i, j), (j, i)):
            for v in body_vertices[x]:
                for e in body_edges[y]:
                    ve_pair.append(k)
                    ve.append((v, e))
        for e in body_edges[i]:
            for f in body_edges[j]:
                ee_pair.append(k)
                ee.append((e, f))

    def arr(x: list[tuple[int, int]]) -> IntArray:
        return np.array(x, np.int64).reshape(-1, 2)

    return PairChecks(sb, np.array(pairs, np.int64).reshape(-1, 2), np.array(ve_pair, np.int64),
                      arr(ve), np.array(ee_pair, np.int64), arr(ee))


def point_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(distance, parameter t in [0, 1] of the closest point) from p to segment ab."""
    ab = b - a
    den = np.maximum(np.sum(ab * ab, axis=-1), 1e-300)
    t = np.clip(np.sum((p - a) * ab, axis=-1) / den, 0.0, 1.0)
    q = a + t[..., None] * ab
    return np.hypot(*np.moveaxis(p - q, -1, 0)), t


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    return np.asarray(u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0])


def penetration(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> FloatArray:
    """Depth of the proper crossing of segments ab and cd (0 where they do not cross).

    They cross where a, b lie strictly on opposite sides of line cd and c, d
    of line ab; the depth is the smallest distance of an end to the other line.
    """
    def side(p: FloatArray, q: FloatArray, r: FloatArray) -> tuple[FloatArray, FloatArray]:
        u = r - q
        n = np.maximum(np.hypot(u[..., 0], u[..., 1]), 1e-300)
        return _cross(u, p - q) / n, n

    sa, _ = side(a, c, d)
    sb, _ = side(b, c, d)
    sc, _ = side(c, a, b)
    sd, _ = side(d, a, b)
    crossing = (sa * sb < 0) & (sc * sd < 0)
    depth = np.minimum(np.minimum(np.abs(sa), np.abs(sb)), np.minimum(np.abs(sc), np.abs(sd)))
    return np.where(crossing, depth, 0.0)


@dataclass(frozen=True)
class Gaps:
    """Per body pair (last axis K) and pose (leading axes): the gap and its feature.

    ``gap`` is the distance, or minus the penetration where edges cross;
    ``vertex``/``edge`` the closest vertex-edge feature (row of the checks) and
    ``t`` where on the edge it falls.
    """

    gap: FloatArray
    vertex: IntArray
    edge: IntArray
    t: FloatArray


@functools.lru_cache(maxsize=64)
def _unit_parts(sb: StackBodies) -> tuple[FloatArray, FloatArray]:
    return np.ascontiguousarray(sb.unit.real), np.ascontiguousarray(sb.unit.imag)


def smallest_gap(checks: PairChecks, alphas: FloatArray,
                 skip: IntArray | None = None) -> float:
    """min over the checked pairs (but ``skip``) of the gap at one pose: the fast test
    a continuation runs at every step (inf: no pair)."""
    sb = checks.bodies
    K = len(checks.pairs)
    if K == 0:
        return float("inf")
    # compiled kernels, imported here: only a continuation that checks gaps needs numba
    from tenstack.kinematics.gap_kernel import gap_kernel, positions_kernel

    ure, uim = _unit_parts(sb)
    P = positions_kernel(sb.length, ure, uim, sb.w, np.ascontiguousarray(alphas, np.float64))
    g = gap_kernel(P, checks.ve, checks.ve_pair, checks.ee, checks.ee_pair, sb.edges, K)[0]
    if skip is not None and skip.size:
        g[skip] = np.inf
    return float(g.min())


def gaps(checks: PairChecks, positions: FloatArray) -> Gaps:
    """Gaps of every checked pair at world vertex positions (..., V, 2).

    One compiled pass per pose (:func:`point_segment` and :func:`penetration`
    written out), fast enough to check every step of a continuation.
    """
    from tenstack.kinematics.gap_kernel import gap_kernel

    P = np.asarray(positions, dtype=float)
    lead = P.shape[:-2]
    K = len(checks.pairs)
    flat = np.ascontiguousarray(P.reshape(-1, *P.shape[-2:]))
    gap = np.empty((len(flat), K))
    best = np.empty((len(flat), K), np.int64)
    t = np.empty((len(flat), K))
    for q in range(len(flat)):
        gap[q], best[q], t[q] = gap_kernel(flat[q], checks.ve, checks.ve_pair, checks.ee,
                                           checks.ee_pair, checks.bodies.edges, K)
    vertex = checks.ve[best, 0] if K else best
    edge = checks.ve[best, 1] if K else best
    return Gaps(gap.reshape(*lead, K), vertex.reshape(*lead, K), edge.reshape(*lead, K),
                t.reshape(*lead, K))


# ------------------------------------------------- contact features as constraints

@dataclass(frozen=True)
class Feature:
    """What touches what between the bodies of check pair ``pair``.

    Vertex-edge (``q`` >= 0): the signed normal distance of ``vertex`` from the
    line of the edge ``p``-``q``, kept on ``side`` (+-1, the side the vertex was
    on when the contact was detected); vertex-vertex (``q`` = -1): the distance
    between ``vertex`` and ``p``. Indices are world vertices of the bodies.
    """

    pair: int
    vertex: int
    p: int
    q: int = -1
    side: int = 0

    @property
    def edge(self) -> bool:
        return self.q >= 0


def feature_distance(f: Feature, P: FloatArray, J: FloatArray,
                     H: FloatArray) -> tuple[float, FloatArray, FloatArray]:
    """(distance, gradient (n,), Hessian (n, n)) of a feature, exact, from the
    vertices' positions P (V, 2), Jacobians J (V, 2, n) and Hessians H (V, 2, n, n)
    (:meth:`~tenstack.kinematics.bodies.StackBodies.derivatives`).

    Vertex-edge: n = side (e x r)/|e| with e = B - A, r = P - A, so by the
    product rule with c = e x r and q = e.e, n = c q^(-1/2) and
    dn = dc q^(-1/2) - c dq q^(-3/2)/2,
    d2n = d2c q^(-1/2) - (dc dq^T + dq dc^T) q^(-3/2)/2 - c d2q q^(-3/2)/2
    + 3 c dq dq^T q^(-5/2)/4. Vertex-vertex: d = |u|, u = P - Q,
    dd = u.du/d, d2d = (du^T du + u.d2u)/d - dd dd^T/d.
    """
    if f.edge:
        e, Je, He = P[f.q] - P[f.p], J[f.q] - J[f.p], H[f.q] - H[f.p]
        r, Jr, Hr = P[f.vertex] - P[f.p], J[f.vertex] - J[f.p], H[f.vertex] - H[f.p]
        c = float(_cross(e, r))
        dc = Je[0] * r[1] - Je[1] * r[0] + e[0] * Jr[1] - e[1] * Jr[0]
        d2c = (He[0] * r[1] - He[1] * r[0] + np.outer(Je[0], Jr[1]) - np.outer(Je[1], Jr[0])
               + np.outer(Jr[1], Je[0]) - np.outer(Jr[0], Je[1]) + e[0] * Hr[1] - e[1] * Hr[0])
        q = float(e @ e)
        dq = 2.0 * (e @ Je)
        d2q = 2.0 * (Je.T @ Je + np.einsum("i,ikl->kl", e, He))
        sq = math.sqrt(q)
        n = c / sq
        dn = dc / sq - 0.5 * c * dq / (q * sq)
        d2n = (d2c / sq - 0.5 * (np.outer(dc, dq) + np.outer(dq, dc)) / (q * sq)
               - 0.5 * c * d2q / (q * sq) + 0.75 * c * np.outer(dq, dq) / (q * q * sq))
        return f.side * n, f.side * dn, f.side * d2n
    u, Ju, Hu = P[f.vertex] - P[f.p], J[f.vertex] - J[f.p], H[f.vertex] - H[f.p]
    d = max(float(math.hypot(u[0], u[1])), 1e-300)
    dd = (u @ Ju) / d
    d2d = (Ju.T @ Ju + np.einsum("i,ikl->kl", u, Hu)) / d - np.outer(dd, dd) / d
    return d, dd, d2d


def feature_point(f: Feature, P: FloatArray) -> FloatArray:
    """Where the feature touches: midway between the vertex and its foot on the other body."""
    if f.edge:
        _d, t = point_segment(P[f.vertex], P[f.p], P[f.q])
        foot = P[f.p] + float(t) * (P[f.q] - P[f.p])
    else:
        foot = P[f.p]
    return np.asarray(0.5 * (P[f.vertex] + foot))


def feature_valid(f: Feature, P: FloatArray, tol: float = 1e-9) -> Feature:
    """The feature itself while a vertex-edge contact's foot stays on the edge, else the
    vertex-vertex contact with the edge end it slid past."""
    if not f.edge:
        return f
    ab = P[f.q] - P[f.p]
    t = float((P[f.vertex] - P[f.p]) @ ab / max(float(ab @ ab), 1e-300))
    if t < -tol:
        return Feature(f.pair, f.vertex, f.p)
    if t > 1 + tol:
        return Feature(f.pair, f.vertex, f.q)
    return f


def touching(checks: PairChecks, P0: FloatArray, P1: FloatArray, clearance: float,
             tol: float) -> list[Feature]:
    """The features that bring each pair closer than ``clearance`` - ``tol`` at P1,
    coming from P0 (where they were apart): per pair the one that crossed first,
    each feature once (a vertex where two bodies join is in both their pairs).

    Linear in between: a vertex-edge row crosses where its signed normal distance,
    on the side it had at P0, reaches c with its foot on the edge; for c > 0 a
    vertex-vertex row (a vertex and an edge end) where their distance reaches c.
    """
    g1 = gaps(checks, P1)
    edges = checks.bodies.edges
    out: list[Feature] = []
    for k in np.flatnonzero(g1.gap < clearance - tol):
        best: tuple[float, Feature] | None = None
        for r in np.flatnonzero(checks.ve_pair == k):
            v, e = int(checks.ve[r, 0]), int(checks.ve[r, 1])
            a, b = int(edges[e, 0]), int(edges[e, 1])
            n0, t0 = _normal(P0, v, a, b)
            n1, t1 = _normal(P1, v, a, b)
            side = _side(n0, n1, tol)
            if side * n1 < clearance - tol <= side * n0 + tol:
                frac = (side * n0 - clearance) / max(side * (n0 - n1), 1e-300)
                tf = t0 + frac * (t1 - t0)
                if -tol <= tf <= 1 + tol and (best is None or frac < best[0]):
                    best = (frac, Feature(int(k), v, a, b, side))
            if clearance > 0:
                for w in (a, b):
                    d0 = float(np.hypot(*(P0[v] - P0[w])))
                    d1 = float(np.hypot(*(P1[v] - P1[w])))
                    if d1 < clearance - tol <= d0 + tol:
                        frac = (d0 - clearance) / max(d0 - d1, 1e-300)
                        if best is None or frac < best[0]:
                            best = (frac, Feature(int(k), v, w))
        if best is None:  # no feature crossed on the straight line: the closest one now
            v, e = int(g1.vertex[k]), int(g1.edge[k])
            a, b = int(edges[e, 0]), int(edges[e, 1])
            n0, _t = _normal(P0, v, a, b)
            n1, _t = _normal(P1, v, a, b)
            best = (0.0, feature_valid(Feature(int(k), v, a, b, _side(n0, n1, tol)), P1))
        f = best[1]
        if not any((g.vertex, g.p, g.q) == (f.vertex, f.p, f.q) for g in out):
            out.append(f)  # a vertex shared by two joined bodies is in both their pairs
    return out


def _side(n0: float, n1: float, tol: float) -> int:
    """The side of the line a vertex comes from: that of its normal distance n0 at the
    start, or, where it starts on the line (a pose in contact), the one opposite to
    where it goes (n1): a sign of a rounding-level n0 would put it on either side."""
    if abs(n0) > tol or n1 == 0:
        return 1 if n0 >= 0 else -1
    return -1 if n1 > 0 else 1


def _normal(P: FloatArray, v: int, a: int, b: int) -> tuple[float, float]:
    """Signed normal distance of vertex v from the line ab, and its foot's parameter t."""
    ab = P[b] - P[a]
    L2 = max(float(ab @ ab), 1e-300)
    rel = P[v] - P[a]
    return float(_cross(ab, rel)) / math.sqrt(L2), float(rel @ ab) / L2
