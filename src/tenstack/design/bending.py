"""How far a designed stack bends, and whether it stays in its lumen (issue 12).

:func:`lumen_excess`: the body against the tube around the bent centreline;
:func:`bend_of`: the bend a requirement measures (the tip angle theta_tip =
2 sum alpha, or the curvature of :func:`~tenstack.statics.curvature`), used by
:mod:`tenstack.design.synthesis` to locate and judge tau*.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from tenstack.io.requirements import Requirements
from tenstack.kinematics.bodies import stack_bodies
from tenstack.model.stack import Stack
from tenstack.statics import curvature, model


def lumen_excess(stack: Stack, alphas: ArrayLike, tip: ArrayLike, diameter: float) -> float:
    """How far the body leaves the lumen (<= 0: inside, exactly).

    The lumen is the tube of ``diameter`` around the circular arc tangent to the
    base axis at the base centre through the tip position (straight when the tip
    is on the axis). The distance to the arc's circle is convex along a straight
    edge, so its largest excess over an edge is at an end and the inner one at
    the edge's point nearest the centre: both exact.
    """
    bodies = stack_bodies(stack)
    pos = bodies.positions(np.asarray(alphas, dtype=float))
    p, q = pos[bodies.edges[:, 0]], pos[bodies.edges[:, 1]]
    r = 0.5 * diameter
    px, py = (float(v) for v in np.asarray(tip, dtype=float)[:2])
    size = model(stack).size
    if abs(px) <= 1e-12 * size:  # straight: the tube is |x| <= r
        return float(max(np.abs(p[:, 0]).max(), np.abs(q[:, 0]).max()) - r)
    cx = (px * px + py * py) / (2.0 * px)
    c, R = np.array([cx, 0.0]), abs(cx)
    far = np.maximum(np.linalg.norm(p - c, axis=1), np.linalg.norm(q - c, axis=1))
    d = q - p
    t = np.clip(np.einsum("ij,ij->i", c - p, d) / np.maximum(np.einsum("ij,ij->i", d, d),
                                                             1e-300), 0.0, 1.0)
    near = np.linalg.norm(p + t[:, None] * d - c, axis=1)
    return float(max((far - R).max(), (R - near).max()) - r)


def bend_of(req: Requirements, stack: Stack, alphas: ArrayLike, tips: ArrayLike,
            ok: ArrayLike | None = None) -> np.ndarray:
    """The bend ``req`` measures at poses (batch): the tip angle |theta_tip| or, with a
    required radius, the curvature |kappa| of :func:`~tenstack.statics.curvature`;
    NaN where ``ok`` is False (no equilibrium there)."""
    a = np.atleast_2d(np.asarray(alphas, dtype=float))
    t = np.atleast_2d(np.asarray(tips, dtype=float))
    keep = np.ones(len(a), bool) if ok is None else np.asarray(ok, bool).reshape(-1)
    keep = keep & np.isfinite(a).all(axis=1) & np.isfinite(t).all(axis=1)
    out = np.full(len(a), np.nan)
    if req.tip_angle is not None:
        out[keep] = np.abs(t[keep, 2])
    elif keep.any():
        out[keep] = np.abs(curvature(stack, a[keep]).curvature)
    return out


def radius_of(stack: Stack, alphas: ArrayLike) -> float:
    return float(curvature(stack, np.asarray(alphas, dtype=float)).radius)


def bent_enough(req: Requirements, angle: float, radius: float) -> bool:
    if req.tip_angle is not None:
        return angle >= req.tip_angle - 1e-9
    return req.radius is not None and radius <= req.radius * (1.0 + 1e-9)
