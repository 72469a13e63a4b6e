"""Statics results against routes written here, independent of the library's algorithms.

* the stack's radius of curvature (:func:`tenstack.statics.curvature`) on
  tapered and random stacks, whose plate centres do not lie on one circle,
  against a geometric circle fit by scipy's least squares on plate centres
  chained here from the segments' points (eqs. 2-6);
* the critical tip load (:func:`tenstack.statics.critical_load`, continuation
  and bisection) against the fold solved directly: grad Pi = 0, Hess Pi v = 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import optimize

from tenstack import statics
from tenstack.kinematics.chain import plate_centres
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack


def chained_centres(stack: Stack, alphas) -> np.ndarray:
    """Base centre and every d0: each segment's d0 turned by the joint angles below it.

    A segment's moving plate is turned by 2 alpha (eq. 1's plate angle), so the
    next segment's frame is the previous one moved to d0 and turned by 2 alpha.
    """
    pts, origin, theta = [np.zeros(2)], np.zeros(2), 0.0
    for seg, a in zip(stack.segments, alphas, strict=True):
        d0 = seg.points(float(a))["d0"]
        c, s = math.cos(theta), math.sin(theta)
        origin = origin + np.array([c * d0[0] - s * d0[1], s * d0[0] + c * d0[1]])
        theta += 2 * float(a)
        pts.append(origin)
    return np.array(pts)


def geometric_circle(p: np.ndarray) -> tuple[np.ndarray, float]:
    """argmin_c,R sum (|p_i - c| - R)^2, R eliminated (R = mean |p_i - c|).

    Started from the circle through the first, middle and last points, brought
    near the minimum by scipy's least squares, then the gradient's root.
    """
    a, b, c = p[0], p[len(p) // 2], p[-1]
    # circumcentre of a, b, c: |x - a| = |x - b| = |x - c|, two linear equations
    m = np.array([b - a, c - a])
    rhs = 0.5 * np.array([b @ b - a @ a, c @ c - a @ a])
    start = np.linalg.solve(m, rhs)

    def residuals(x):
        d = np.hypot(*(p - x).T)
        return d - d.mean()

    def stationarity(x):
        # d/dc of sum (d_i - mean)^2 / 2 = sum (d_i - mean) (c - p_i) / d_i
        # (the mean's own derivative drops out: sum (d_i - mean) = 0)
        d = np.hypot(*(p - x).T)
        return ((d - d.mean()) / d) @ (x - p)

    # least squares gets near the minimum, whose valley is flat; the root of the
    # gradient pins it down to rounding
    near = optimize.least_squares(residuals, start, method="lm").x
    centre = optimize.root(stationarity, near, method="hybr", options={"xtol": 1e-15}).x
    assert np.abs(stationarity(centre)).max() <= 1e-13 * np.hypot(*(p - centre).T).max()
    return centre, float(np.hypot(*(p - centre).T).mean())


def tapered_stack(lam: float, n: int) -> Stack:
    return Stack.regular(Segment(0.2, 1.0, 0.3, 1.0, lam), n)


def random_stack(rng: np.random.Generator, n: int) -> Stack:
    segs, l1 = [], rng.uniform(0.5, 2.0)
    for _ in range(n):
        l2 = l1 * rng.uniform(0.6, 1.1)
        segs.append(Segment(*rng.uniform(0.0, 0.5, 1), rng.uniform(0.3, 1.5),
                            *rng.uniform(0.0, 0.5, 1), l1, l2))
        l1 = l2
    return Stack(tuple(segs), (Springs(),) * n)


def _check_curvature(stack: Stack, alphas) -> float:
    pts = chained_centres(stack, alphas)
    np.testing.assert_allclose(plate_centres(stack, np.asarray(alphas)), pts, atol=1e-13)
    centre, radius = geometric_circle(pts)
    got = statics.curvature(stack, alphas)
    assert float(got.radius) == pytest.approx(radius, rel=1e-9)
    np.testing.assert_allclose(np.asarray(got.centre), centre, atol=1e-9 * radius)
    rms = math.sqrt(np.mean((np.hypot(*(pts - centre).T) - radius) ** 2))
    assert float(got.rms) == pytest.approx(rms, rel=1e-6, abs=1e-13 * radius)
    # left (counter-clockwise) bend: the centre is on the left of the base's +y axis
    assert float(got.curvature) == pytest.approx(math.copysign(1 / radius, -centre[0]),
                                                 rel=1e-9)
    return rms / radius


@pytest.mark.parametrize("lam", [0.5, 0.8, 1.25])
@pytest.mark.parametrize("n", [3, 5])
def test_curvature_of_a_tapered_stack_is_its_geometric_circle(lam, n):
    stack = tapered_stack(lam, n)
    off_circle = 0.0
    for a in (0.05, 0.3, -0.6):
        off_circle = max(off_circle, _check_curvature(stack, [a] * n))
    # tapered: the plate centres are not on one circle, so the fit has work to do
    # (the algebraic fit alone differs from the geometric one here)
    assert off_circle > 1e-4


def test_curvature_of_random_stacks_and_poses_is_their_geometric_circle():
    rng = np.random.default_rng(14)
    for _ in range(30):
        n = int(rng.integers(3, 7))
        stack = random_stack(rng, n)
        # a curl one way, each joint its own angle (a zig-zag has no circle to speak of)
        alphas = rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.7, n)
        _check_curvature(stack, alphas)


def test_curvature_batch_is_the_pose_by_pose_fit():
    stack = tapered_stack(0.7, 4)
    rng = np.random.default_rng(3)
    poses = rng.uniform(-0.6, 0.6, (3, 2, 4))
    got = statics.curvature(stack, poses)
    assert got.radius.shape == (3, 2) and got.centre.shape == (3, 2, 2)
    for idx in np.ndindex(3, 2):
        centre, radius = geometric_circle(chained_centres(stack, poses[idx]))
        assert float(got.radius[idx]) == pytest.approx(radius, rel=1e-9)
        np.testing.assert_allclose(got.centre[idx], centre, atol=1e-9 * radius)


# ------------------------------------------------------------------ critical load

def fold_load(stack: Stack, tensions, direction, guess) -> float:
    """The load of the fold: grad Pi(alpha, lam) = 0, Hess Pi v = 0, |v| = 1.

    Newton-like root finding (MINPACK hybrid) on the extended system, so the
    load is found to rounding, not to a bisection tolerance.
    """
    d = np.asarray(direction, dtype=float)

    def F(z):
        a, lam, v = z[:3], z[3], z[3 + 1:]
        _, g, H = statics.potential(stack, a, tensions, lam * d[:2], lam * d[2])
        return np.concatenate([g, H @ v, [v @ v - 1.0]])

    a0, lam0 = guess
    H = statics.potential(stack, a0, tensions, lam0 * d[:2], lam0 * d[2])[2]
    z0 = np.concatenate([a0, [lam0], np.linalg.eigh(H)[1][:, 0]])
    sol = optimize.root(F, z0, method="hybr", options={"xtol": 1e-15})
    assert np.abs(F(sol.x)).max() <= 1e-13
    return float(sol.x[3])


@pytest.mark.parametrize("tensions, direction", [((0.3, 0.0), (0.0, -1.0, 0.0)),
                                                 ((0.2, 0.1), (0.6, -0.8, 0.0))])
def test_critical_load_is_the_fold_to_its_tolerance(tensions, direction):
    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
    crit = statics.critical_load(stack, tensions=tensions, direction=direction)
    assert crit.success, crit.reason
    m = statics.model(stack)
    lmax = 100.0 * m.stiffness * m.size
    # started off the answer: the fold does not depend on where Newton starts
    star = fold_load(stack, tensions, direction, (crit.equilibrium.alphas + 0.01,
                                                 1.01 * crit.load))
    # the bisection brackets the fold to rtol x max_load (1e-12 by default);
    # the load reported is the last stable one, below the fold
    assert star - 1e-12 * lmax <= crit.load <= star + 1e-14 * lmax


# ------------------------------------------------------------------ the stability test

def test_stability_tolerance_is_the_hessians_natural_scale():
    from tenstack.statics.stability import STABILITY_RTOL, tolerance

    # the scale of Hess Pi: k rho'^2 ~ k size^2 (springs), tau rho'' ~ tau size (cables)
    stack = Stack((Segment(0.2, 1.0, 0.2, 1.0, 0.8), Segment(0.1, 0.7, 0.1, 0.8, 0.6)),
                  (Springs(2.0, 1.0), Springs(3.0, 0.5)))
    size = 0.2 + 1.0 + 0.2 + 1.0 + 0.8 + 0.1 + 0.7 + 0.1 + 0.8 + 0.6
    m = statics.model(stack)
    for tau in ((0.0, 0.0), (0.4, -0.1), (2.5, 1.5)):
        want = STABILITY_RTOL * (3.0 * size**2 + (abs(tau[0]) + abs(tau[1])) * size)
        assert tolerance(m, np.array(tau)) == pytest.approx(want, rel=1e-14)
    assert STABILITY_RTOL == 1e-12


def test_a_segment_its_taut_cable_locks_is_rigid_and_stable():
    stack = Stack((Segment(0.2, 1.0, 0.2, 1.0, 0.8),), (Springs(),))
    et = statics.equilibrium(stack, tensions=(0.5, 0.0))
    el = statics.equilibrium(stack, lengths=et.lengths)
    assert el.success and len(el.active) == 1  # one taut cable, one joint: no motion left
    assert el.stable and el.min_eigenvalue == math.inf
