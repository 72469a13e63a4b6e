"""Tests that kill statics mutants the other tests let live (``tools/mutation.sh statics``).

Each states a property of the statics core (statics/model.py, solvers.py,
equilibria.py, loads.py) that a mutant breaks; finite differences and the
segment model are the independent routes.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tenstack import statics
from tenstack.analysis.energy import energy
from tenstack.analysis.singularity import singularities
from tenstack.kinematics.chain import cable_lengths, tip_pose
from tenstack.model.segment import Segment, drho, rho
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.model import evaluate, model, piece, potential

#: a segment whose two loops differ at every alpha != 0 (h1 != h3)
SKEW = Segment(0.2, 0.5, 0.1, 0.8, 0.6)


def _fd(f, x: float, h: float) -> tuple[float, float]:
    """Central differences: (f', f'') at x."""
    return (f(x + h) - f(x - h)) / (2 * h), (f(x + h) - 2 * f(x) + f(x - h)) / (h * h)


@pytest.mark.parametrize("loop", [1, 2])
@pytest.mark.parametrize("alpha", [-0.9, -0.2, 0.35, 1.1])
def test_piece_is_rho_and_its_derivatives_of_its_own_loop(alpha, loop):
    r, d1, d2 = piece(SKEW, alpha, loop, sum(SKEW.params))
    assert r == pytest.approx(float(rho(*SKEW.params, alpha, loop)), rel=1e-14)
    fd1, fd2 = _fd(lambda a: float(rho(*SKEW.params, a, loop)), alpha, 1e-4)
    assert d1 == pytest.approx(fd1, rel=1e-7, abs=1e-9)
    assert d2 == pytest.approx(fd2, rel=1e-6, abs=1e-7)


@pytest.mark.parametrize("alpha", [-0.7, 0.4])
def test_local_vertex_is_the_segments_point_and_its_derivatives(alpha):
    from tenstack.model.segment import points
    from tenstack.statics.model import local_vertex

    def xy(z: complex) -> list[float]:
        return [z.real, z.imag]

    pts = points(*SKEW.params, alpha)
    for name in ("a1", "a2", "b0", "c0", "d0", "d1", "d2"):
        z, dz, d2z = local_vertex(SKEW, name, alpha)
        np.testing.assert_allclose(xy(z), pts[name], atol=1e-15)
        fd1, fd2 = (np.array(v) for v in zip(*(
            _fd(lambda a, k=k, name=name: points(*SKEW.params, a)[name][k], alpha, 1e-4)
            for k in (0, 1)), strict=True))
        np.testing.assert_allclose(xy(dz), fd1, atol=1e-8)
        np.testing.assert_allclose(xy(d2z), fd2, atol=1e-6)
    # the free ends of the neighbours' links: none by default, else h3 below the base
    # plate and h1 standing on the moving plate (perpendicular to it)
    assert local_vertex(SKEW, "f", alpha) == (0j, 0j, 0j)
    np.testing.assert_allclose(xy(local_vertex(SKEW, "e", alpha)[0]), pts["d0"], atol=1e-15)
    assert local_vertex(SKEW, "f", alpha, below=0.3)[0] == pytest.approx(-0.3j, abs=1e-16)
    e = local_vertex(SKEW, "e", alpha, above=0.4)[0]
    np.testing.assert_allclose(xy(e), pts["d0"] + 0.4 * np.array([-math.sin(2 * alpha),
                                                                  math.cos(2 * alpha)]),
                               atol=1e-15)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_piece_at_a_zero_length_piece_is_one_sided_from_the_feasible_side(side):
    """At alpha = +-alpha_contact (pi/6 here) a piece has zero length (loop 1 at
    +, loop 2 at -); its derivatives are those of the side towards alpha = 0.
    Scaled by 0.3 so that |V'| is not 1."""
    seg = Segment(0.0, 0.3, 0.0, 0.3, 0.3)
    loop = 1 if side > 0 else 2
    a0 = side * math.pi / 6
    r, d1, d2 = piece(seg, a0, loop, sum(seg.params))
    assert r < 1e-15
    # rho(a0 - side t) = g1 t + g2 t^2/2 + g3 t^3/6 (t >= 0, the feasible side) fitted
    # through three points: rho' = -side g1, rho'' = g2
    t = 1e-4 * np.arange(1, 4)
    f = [float(rho(*seg.params, a0 - side * x, loop)) for x in t]
    g1, g2, _g3 = np.linalg.solve(np.stack([t, t**2 / 2, t**3 / 6], axis=1), f)
    assert d1 == pytest.approx(-side * g1, rel=1e-7)
    assert d2 == pytest.approx(g2, rel=1e-6)
    assert math.copysign(1.0, d1) == -side


@pytest.mark.parametrize("scale", [1e-4, 1e5])
def test_a_zero_length_piece_scales_with_the_design(scale):
    """rho is a length: scaling every length of a segment by s scales rho, rho' and
    rho'' by s, also at a zero-length piece, where the one-sided branch must be taken
    at every scale (its threshold is a fraction of the stack's size)."""
    seg = Segment(0.0, 0.3, 0.0, 0.3, 0.3)
    big = Segment(*(scale * v for v in seg.params))
    a0 = math.pi / 6
    want = piece(seg, a0, 1, sum(seg.params))
    got = piece(big, a0, 1, sum(big.params))
    assert got[0] <= 1e-8 * sum(big.params)
    np.testing.assert_allclose(got[1:], scale * np.array(want[1:]), rtol=1e-9)


# ------------------------------------------------------------ the kernel

#: three different segments, one linear spring pair and two tension-only ones
#: (free length 0.9 x home: a bent segment's short loop goes slack)
STACK = Stack((Segment(0.2, 0.9, 0.1, 1.0, 0.8), Segment(0.1, 0.6, 0.3, 0.8, 0.7),
               Segment(0.2, 0.5, 0.1, 0.7, 0.6)),
              (Springs(1.3, 0.7, 0.5), Springs(0.6, 1.8, 0.9, law="tension-only"),
               Springs(2.0, 0.4, 0.9, law="tension-only")))
LOAD = np.array([0.3, -0.5, 0.2])
PIECES = np.array([[0.9, 0.5, 0.3], [0.2, 0.4, 0.1]])


def _rho_of(stack: Stack, a: np.ndarray) -> np.ndarray:
    """rho (2, n) from the segment model."""
    return np.array([[float(rho(*s.params, a[i], j)) for i, s in enumerate(stack.segments)]
                     for j in (1, 2)])


def _rho(a: np.ndarray) -> np.ndarray:
    return _rho_of(STACK, a)


def _pi(a: np.ndarray, tau: np.ndarray) -> float:
    """Pi from the public geometry and eq. (11), independently of the kernel."""
    E = sum(float(energy(s, sp, x)) for s, sp, x in zip(STACK.segments, STACK.springs, a,
                                                        strict=True))
    work = float((tau * _rho(a)).sum()) if tau.ndim == 2 else float(tau @ cable_lengths(STACK, a))
    x, y, th = tip_pose(STACK, a)
    return E + work - LOAD[0] * x - LOAD[1] * y - LOAD[2] * th


def test_stack_model_precomputes_the_stacks_values():
    soft = Stack(STACK.segments, tuple(sp.replaced(k1=0.01 * sp.k1, k2=0.02 * sp.k2)
                                       for sp in STACK.springs))
    for stack in (STACK, soft):
        m = model(stack)
        segs, springs = stack.segments, stack.springs
        assert m.n == 3 and m.size == pytest.approx(sum(sum(s.params) for s in segs), rel=1e-15)
        # the stiffest spring sets the scale, also when every spring is soft (k < 1)
        assert m.stiffness == max(max(sp.k1, sp.k2) for sp in springs)
        np.testing.assert_array_equal(m.k, [[sp.k1 for sp in springs], [sp.k2 for sp in springs]])
        np.testing.assert_allclose(m.home_lengths, [float(rho(*s.params, 0.0)) for s in segs],
                                   rtol=1e-15)
        np.testing.assert_array_equal(m.l0, [sp.l0(s) for s, sp in zip(segs, springs,
                                                                       strict=True)])
        np.testing.assert_array_equal(m.alpha_sing, [singularities(s).alpha_sing for s in segs])
        assert m.tension_only.tolist() == [False, True, True]


@pytest.mark.parametrize("tau", [np.array([0.7, 0.2]), PIECES], ids=["cables", "pieces"])
@pytest.mark.parametrize("a", [[0.4, -0.5, 0.6], [-0.7, 0.45, -0.3]])
def test_kernel_is_the_potential_of_the_geometry_at_every_order(a, tau):
    a = np.array(a)
    m = model(STACK)
    assert (np.abs(a) < m.stops).all()                  # a pose the mechanism can take
    r = _rho(a)
    slack = (r <= m.l0) & m.tension_only
    assert slack.any() and not slack.all()              # both branches of eq. (11)'s law
    assert np.abs(r - m.l0).min() > 1e-3                # no kink within the differences
    ev = evaluate(m, a, tau, LOAD)
    np.testing.assert_allclose(ev.rho, r, rtol=1e-13)
    np.testing.assert_allclose(ev.drho, [[float(drho(*s.params, a[i], j))
                                          for i, s in enumerate(STACK.segments)] for j in (1, 2)],
                               rtol=1e-12, atol=1e-14)
    h = 1e-5
    d2 = np.array([[(float(drho(*s.params, a[i] + h, j)) - float(drho(*s.params, a[i] - h, j)))
                    / (2 * h) for i, s in enumerate(STACK.segments)] for j in (1, 2)])
    np.testing.assert_allclose(ev.d2rho, d2, rtol=1e-7, atol=1e-8)
    E = sum(float(energy(s, sp, x)) for s, sp, x in zip(STACK.segments, STACK.springs, a,
                                                        strict=True))
    assert ev.energy == pytest.approx(E, rel=1e-13)
    np.testing.assert_allclose(ev.lengths, cable_lengths(STACK, a), rtol=1e-14)
    np.testing.assert_allclose(ev.tip, tip_pose(STACK, a), rtol=1e-13, atol=1e-14)
    assert ev.pi == pytest.approx(_pi(a, tau), rel=1e-13)
    eye = np.eye(3)
    jac = np.stack([(tip_pose(STACK, a + h * e) - tip_pose(STACK, a - h * e)) / (2 * h)
                    for e in eye], axis=1)
    np.testing.assert_allclose(ev.jac, jac, rtol=1e-7, atol=1e-8)
    grad = np.array([(_pi(a + h * e, tau) - _pi(a - h * e, tau)) / (2 * h) for e in eye])
    np.testing.assert_allclose(ev.grad, grad, rtol=1e-7, atol=1e-8)
    # Hess: differences of the gradient just checked against the geometry's Pi
    hess = np.array([(evaluate(m, a + h * e, tau, LOAD).grad
                      - evaluate(m, a - h * e, tau, LOAD).grad) / (2 * h) for e in eye])
    np.testing.assert_allclose(ev.hess, hess, rtol=1e-7, atol=1e-8)
    # the public route: potential() takes the same tensions, (2,) or (2, n)
    pi, g, H = potential(STACK, a, tau, LOAD[:2], LOAD[2])
    assert pi == ev.pi
    np.testing.assert_array_equal(g, ev.grad)
    np.testing.assert_array_equal(H, ev.hess)


# ------------------------------------------------------------ equilibria

#: a design with a stop at |alpha| = 0.99 and equilibria on both sides of its
#: singular angle (tests/test_statics.py's SNAPPY)
SNAPPY = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 2, Springs(free_length_ratio=0.65))


# no module-scoped fixtures here: mutmut does not see the code a fixture runs, and
# under it every test starts with empty caches (tests/conftest.py)
def _symmetric() -> statics.EquilibriumSet:
    return statics.equilibria(SNAPPY, tensions=(0.4, 0.4), starts=64)


def test_every_equilibrium_found_is_one_with_its_true_pose_values():
    symmetric = _symmetric()
    m = model(SNAPPY)
    assert len(symmetric) == len(symmetric.equilibria) >= 5
    assert list(symmetric[1:3]) == list(symmetric.equilibria[1:3])
    a_sing = np.array([singularities(s).alpha_sing for s in SNAPPY.segments])
    for eq in symmetric:
        a = eq.alphas
        assert eq.success and eq.feasible and statics.kkt_residual(SNAPPY, eq) <= 1e-9
        np.testing.assert_allclose(eq.tip, tip_pose(SNAPPY, a), atol=1e-13)
        np.testing.assert_allclose(eq.lengths, cable_lengths(SNAPPY, a), rtol=1e-13)
        assert eq.potential == pytest.approx(statics.potential(SNAPPY, a, (0.4, 0.4))[0],
                                             rel=1e-13)
        assert eq.beyond_singularity == tuple(bool(v) for v in np.abs(a) > a_sing)
        r = _rho_of(SNAPPY, a)
        assert eq.short_springs == tuple(tuple(bool(v) for v in row) for row in r < m.l0)
        assert eq.tip_force == (0.0, 0.0) and eq.tip_moment == 0.0
        assert eq.reason == ("stable equilibrium" if eq.stable else "equilibrium (unstable)")
        if not eq.contacts:   # away from contact: stable iff Hess Pi is positive definite
            assert eq.stable == bool(np.linalg.eigvalsh(
                statics.potential(SNAPPY, a, (0.4, 0.4))[2])[0] > 0)
    assert any(any(e.beyond_singularity) for e in symmetric)
    assert any(any(any(row) for row in e.short_springs) for e in symmetric)


def test_equilibria_of_a_symmetric_command_come_in_mirror_pairs_sorted():
    symmetric = _symmetric()
    assert symmetric.mirrored
    poses = [e.alphas for e in symmetric]
    for i, a in enumerate(poses):
        assert any(np.abs(b + a).max() < 1e-9 for b in poses)
        assert all(np.abs(b - a).max() > 1e-7 for b in poses[:i])   # no repeats
    # feasible first, then stable first, then by potential (to rounding: a mirror pair ties)
    for e, f in itertools.pairwise(symmetric):
        assert (not e.feasible, not e.stable) <= (not f.feasible, not f.stable)
        if (e.feasible, e.stable) == (f.feasible, f.stable):
            assert e.potential <= f.potential + 1e-12
    assert any(e.stable for e in symmetric) and not all(e.stable for e in symmetric)
    tracked = statics.equilibrium(SNAPPY, tensions=(0.4, 0.4))
    assert any(np.abs(a - tracked.alphas).max() < 1e-9 for a in poses)
    assert not symmetric.budget_reached
    assert symmetric.starts == 64 and 0 < symmetric.last_new <= 0.75 * 64
    assert symmetric.reason == f"64 starts; the last new equilibrium at start {symmetric.last_new}"


def test_equilibria_of_an_asymmetric_command_report_a_late_find():
    es = statics.equilibria(SNAPPY, tensions=(0.5, 0.1), starts=64)
    assert not es.mirrored and es.budget_reached and es.last_new > 48
    assert es.reason == (f"budget reached: 64 starts, new equilibria still found at start "
                         f"{es.last_new} (more may exist; raise starts)")
    assert all(statics.kkt_residual(SNAPPY, e) <= 1e-9 for e in es)



def test_a_bound_keeps_every_equilibrium_inside_it():
    symmetric = _symmetric()
    inner = statics.equilibria(SNAPPY, tensions=(0.4, 0.4), starts=64, bound=0.9)
    assert len(inner) >= 1 and all(np.abs(e.alphas).max() <= 0.9 for e in inner)
    # and loses none inside it
    assert len(inner) == sum(np.abs(e.alphas).max() <= 0.9 for e in symmetric)


@pytest.mark.parametrize("starts", [0, 2.5, True])
def test_equilibria_refuse_a_start_count_that_is_not_a_whole_number(starts):
    with pytest.raises(ValueError, match=r"^starts must be a whole number >= 1, got "):
        statics.equilibria(SNAPPY, tensions=(0.4, 0.4), starts=starts)


@pytest.mark.parametrize("bound", [0.0, math.pi + 1e-9, math.nan])
def test_equilibria_refuse_a_bound_outside_the_joint_range(bound):
    with pytest.raises(ValueError, match=r"^bound must lie in \(0, pi\], got "):
        statics.equilibria(SNAPPY, tensions=(0.4, 0.4), bound=bound)
    statics.equilibria(SNAPPY, tensions=(0.4, 0.4), bound=math.pi, starts=1)


def test_a_failed_equilibrium_reports_no_pose_values():
    eq = statics.equilibrium(Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3),
                             lengths=(1.5, 1.5), tip_force=(0.1, -0.2), tip_moment=0.3)
    assert not eq.success and not eq.stable and eq.failure is not None
    assert eq.reason == eq.failure.message
    for v in (eq.lengths, eq.tip, [eq.energy, eq.potential]):
        assert np.isnan(v).all()
    assert eq.tip_force == (0.1, -0.2) and eq.tip_moment == 0.3
    np.testing.assert_array_equal(eq.commanded, (1.5, 1.5))
    comp = statics.compliance(Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3), eq)
    assert not comp.success and comp.reason == "no equilibrium" and comp.rank == 0
    assert np.isnan(comp.compliance).all() and np.isnan(comp.stiffness).all()
    assert comp.compliance.shape == comp.stiffness.shape == (3, 3)


# ------------------------------------------------------------ inputs and range

def test_joint_range_is_open_below_pi_and_refuses_non_finite_angles():
    from tenstack.statics.model import in_range

    assert in_range(np.array([3.14, -3.14, 0.0]))
    # pi itself folds a segment flat onto itself; a margin of 1e-6 keeps clear of it
    for bad in (math.pi - 1e-7, -(math.pi - 1e-7), math.nan, math.inf):
        assert not in_range(np.array([0.0, bad]))


@pytest.mark.parametrize("kwargs, message", [
    ({"alphas": [0.1, 0.2]}, r"^expected 3 finite joint angles, got \[0.1, 0.2\]$"),
    ({"alphas": [0.1, 0.2, math.nan]}, r"^expected 3 finite joint angles, got "),
    ({"tip_force": (1.0,)}, r"^tip force must be two finite numbers \(Fx, Fy\), got \(1.0,\)$"),
    ({"tip_force": (1.0, math.inf)}, r"^tip force must be two finite numbers \(Fx, Fy\)"),
    ({"tip_moment": math.nan}, r"^tip moment must be finite, got nan$"),
])
def test_potential_refuses_bad_input_with_one_line_naming_it(kwargs, message):
    args = {"alphas": [0.1, 0.2, 0.3], "tensions": (0.1, 0.2), **kwargs}
    with pytest.raises(ValueError, match=message):
        potential(STACK, **args)


# ------------------------------------------------------------ critical load

GOOD3 = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)


def _critical() -> statics.CriticalLoad:
    return statics.critical_load(GOOD3, tensions=(0.3, 0.0), direction=(0.0, -1.0, 0.0))


def test_critical_load_direction_is_normalised_and_two_numbers_are_a_force():
    critical = _critical()
    assert critical.success and critical.load > 0
    assert critical.reason == "stability lost (Hessian no longer positive definite)"
    assert critical.direction == (0.0, -1.0, 0.0)
    assert critical.wrench == (0.0, -critical.load, 0.0)
    assert critical.equilibrium.tip_force == pytest.approx((0.0, -critical.load), rel=1e-12)
    assert critical.equilibrium.stable and critical.equilibrium.success
    # a step past the critical load the tracked equilibrium is gone: the mechanism
    # has moved away from it (snapped) or sits on an unstable branch
    after = critical.after
    assert after is not None and after.success
    assert -after.tip_force[1] > critical.load
    moved = np.abs(after.alphas - critical.equilibrium.alphas).max()
    assert moved > 1e-3 or not after.stable
    other = statics.critical_load(GOOD3, tensions=(0.3, 0.0), direction=(0.0, -2.5))
    assert other.direction == (0.0, -1.0, 0.0)
    assert other.load == pytest.approx(critical.load, rel=1e-9)


def test_critical_load_beyond_max_load_is_not_found():
    critical = _critical()
    crit = statics.critical_load(GOOD3, tensions=(0.3, 0.0), max_load=0.05)
    assert not crit.success and math.isnan(crit.load) and crit.after is None
    assert crit.reason == "stable up to max_load = 0.05"
    assert crit.equilibrium.stable and crit.equilibrium.tip_force == pytest.approx((0, -0.05))
    # the default max_load is 100 k_max x the stack's size: the ramp (and the bisection
    # to rtol x max_load) is the same as with that value given
    m = model(GOOD3)
    given = statics.critical_load(GOOD3, tensions=(0.3, 0.0), direction=(0.0, -1.0, 0.0),
                                  max_load=100.0 * m.stiffness * m.size)
    assert given.load == critical.load


def test_critical_load_of_no_equilibrium_is_its_failure():
    crit = statics.critical_load(GOOD3, lengths=(1.5, 1.5))
    assert not crit.success and math.isnan(crit.load) and crit.after is None
    assert crit.reason == crit.equilibrium.reason and not crit.equilibrium.success
    assert all(math.isnan(v) for v in crit.wrench)


@pytest.mark.parametrize("kwargs, message", [
    ({"direction": (0.0, 0.0, 0.0)}, r"^direction must be 2 or 3 finite numbers, not all 0"),
    ({"direction": (1.0, 0.0, 0.0, 0.0)}, r"^direction must be 2 or 3 finite numbers"),
    ({"direction": (math.nan, 1.0)}, r"^direction must be 2 or 3 finite numbers"),
    ({"max_load": 0.0}, r"^max_load must be finite and > 0, got 0.0$"),
    ({"max_load": math.inf}, r"^max_load must be finite and > 0, got inf$"),
])
def test_critical_load_refuses_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        statics.critical_load(GOOD3, tensions=(0.3, 0.0), **kwargs)


# ------------------------------------------------------------ solvers

def test_zero_length_names_the_piece_and_passes_every_other_pose():
    from tenstack.statics.solvers import zero_length

    stack = Stack.regular(Segment(0.0, 1.0, 0.0, 1.0, 1.0), 3)   # rho1 = 0 at alpha = pi/6
    m = model(stack)
    assert zero_length(m, evaluate(m, np.array([0.1, 0.5, -0.3]), np.zeros(2), np.zeros(3))) \
        is None
    bad = zero_length(m, evaluate(m, np.array([0.1, math.pi / 6, -0.3]), np.zeros(2),
                                  np.zeros(3)))
    assert bad is not None and bad.reason == statics.Reason.ZERO_LENGTH
    assert bad.message == "zero-length cable piece (loop 1 of segment B): rho' is singular there"
    bad = zero_length(m, evaluate(m, np.array([-math.pi / 6, 0.2, 0.0]), np.zeros(2),
                                  np.zeros(3)))
    assert bad.message == "zero-length cable piece (loop 2 of segment A): rho' is singular there"


def test_kkt_step_solves_the_kkt_system_within_its_step_bound():
    from tenstack.statics.solvers import kkt_step

    H = np.array([[2.0, 0.5, 0.0], [0.5, 1.0, 0.2], [0.0, 0.2, 3.0]])
    A = np.array([[1.0, -1.0, 0.5]])
    rhs = np.array([0.1, -0.2, 0.05, 0.02])
    d = kkt_step(H, A, rhs, max_step=10.0)
    np.testing.assert_allclose(np.block([[H, A.T], [A, np.zeros((1, 1))]]) @ d, rhs,
                               atol=1e-15)
    # a long step is scaled as a whole (its direction kept) to move alpha by max_step
    big = kkt_step(H, A, 100 * rhs, max_step=0.5)
    np.testing.assert_allclose(big, d * 0.5 / np.abs(d[:3]).max(), rtol=1e-12)
    assert np.abs(big[:3]).max() == pytest.approx(0.5, rel=1e-15)
    free = kkt_step(H, np.zeros((0, 3)), rhs[:3], max_step=10.0)
    np.testing.assert_allclose(H @ free, rhs[:3], atol=1e-15)
    for rows, what in ((A, "singular KKT matrix"), (np.zeros((0, 3)), "singular Hessian")):
        fail = kkt_step(np.zeros((3, 3)), rows, rhs[:3 + len(rows)], max_step=0.5)
        assert isinstance(fail, statics.Failure) and fail.message == what
        assert fail.reason == statics.Reason.SINGULAR_HESSIAN
    nan = kkt_step(np.full((3, 3), np.nan), np.zeros((0, 3)), rhs[:3], max_step=0.5)
    assert isinstance(nan, statics.Failure) and nan.reason == statics.Reason.SINGULAR_HESSIAN


def test_newton_on_grad_pi_stops_at_its_tolerance_or_says_it_did_not_converge():
    from tenstack.statics.solvers import State, gradient_tolerance, newton_tension

    m = model(GOOD3)
    tau, load = np.array([0.4, 0.1]), np.array([0.05, -0.1, 0.02])
    st = newton_tension(m, np.zeros(3), tau, load)
    assert isinstance(st, State) and st.active == ()
    np.testing.assert_array_equal(st.lam, tau)
    assert np.abs(st.ev.grad).max() <= gradient_tolerance(m, tau, load)
    np.testing.assert_array_equal(st.ev.grad, evaluate(m, st.a, tau, load).grad)
    one = newton_tension(m, np.zeros(3), tau, load, maxit=1)
    assert isinstance(one, statics.Failure) and one.reason == statics.Reason.NOT_CONVERGED
    assert one.message == "Newton did not converge"


# ------------------------------------------------------------ compliance

def test_compliance_in_tension_control_is_j_hinv_jt_and_its_inverse():
    tau = (0.4, 0.1)
    eq = statics.equilibrium(GOOD3, tensions=tau)
    comp = statics.compliance(GOOD3, eq)
    assert comp.success and comp.reason == "stable equilibrium" and comp.rank == 3
    H = statics.potential(GOOD3, eq.alphas, tau)[2]
    J = statics.tip_derivatives(GOOD3, eq.alphas)[1]
    np.testing.assert_allclose(comp.compliance, J @ np.linalg.solve(H, J.T), rtol=1e-10,
                               atol=1e-13)
    np.testing.assert_allclose(comp.stiffness @ comp.compliance, np.eye(3), atol=1e-9)


def test_compliance_with_a_taut_cable_is_singular_and_its_stiffness_the_pseudo_inverse():
    et = statics.equilibrium(GOOD3, tensions=(0.5, 0.0))
    el = statics.equilibrium(GOOD3, lengths=et.lengths)
    assert el.success and el.active == (0,)
    comp = statics.compliance(GOOD3, el)
    assert comp.success and comp.rank == 2
    C, K = comp.compliance, comp.stiffness
    np.testing.assert_allclose(C, C.T, atol=1e-15)
    np.testing.assert_allclose(C @ K @ C, C, atol=1e-10)
    np.testing.assert_allclose(K @ C @ K, K, rtol=1e-8, atol=1e-8)
    # the taut cable holds its length: a tip motion C dF never lengthens it to first order
    J = statics.tip_derivatives(GOOD3, el.alphas)[1]
    drho = np.linalg.lstsq(J, C, rcond=None)[0]       # joint motions of the tip motions
    np.testing.assert_allclose(el_cable_rows(el) @ drho, 0, atol=1e-9)


def el_cable_rows(eq) -> np.ndarray:
    """d L_left / d alpha at ``eq`` (the taut cable's row), from the segment model."""
    return np.array([[float(drho(*s.params, a, 1)) for s, a in zip(GOOD3.segments, eq.alphas,
                                                                    strict=True)]])


def test_compliance_of_a_locked_segment_is_rigid_and_of_an_unstable_one_not_physical():
    symmetric = _symmetric()
    stack = Stack((Segment(0.2, 1.0, 0.2, 1.0, 0.8),), (Springs(),))
    el = statics.equilibrium(stack, lengths=statics.equilibrium(stack, tensions=(0.5, 0.0))
                             .lengths)
    comp = statics.compliance(stack, el)
    assert comp.success and comp.rank == 0
    assert comp.reason == "rigid: cables and contacts lock every joint"
    np.testing.assert_array_equal(comp.compliance, np.zeros((3, 3)))
    assert np.isinf(comp.stiffness).all()
    unstable = next(e for e in symmetric if not e.stable and not e.contacts)
    comp = statics.compliance(SNAPPY, unstable)
    assert not comp.success and np.isfinite(comp.compliance).all()
    assert comp.reason == "the equilibrium is unstable: compliance is not physical"


def test_potential_takes_angles_and_tensions_of_any_shape_holding_their_values():
    a, tau, force = [0.1, -0.2, 0.3], (0.4, 0.1), (0.3, -0.5)
    want = potential(STACK, a, tau, force)
    for got in (potential(STACK, [a], tau, force),
                potential(STACK, np.array(a)[:, None], [[0.4], [0.1]], force),
                potential(STACK, a, [tau], [force])):
        assert got[0] == want[0]
        np.testing.assert_array_equal(got[1], want[1])


def test_critical_load_reports_its_command_and_the_default_max_load_scales_with_k():
    """The equilibria a critical load reports hold the command it was given (the
    tensions, not a multiple of them: the ramp moves the load only; their residual
    is taken at that command), just before
    and just past the critical load; the default max_load is 100 k_max x size for
    any k (a stack with k = 2: the ramp and its bisection are those of that value)."""
    critical = _critical()
    after = critical.after
    assert after is not None
    # each is an equilibrium of the command it reports: the tensions given, its load
    for eq in (critical.equilibrium, after):
        assert eq.residual < 1e-9
        assert eq.tensions == pytest.approx((0.3, 0.0), abs=0.0)
    # one bisection tolerance past it: STEP_PAST x rtol x max_load beyond, no more
    m = model(GOOD3)
    past = -after.tip_force[1] - critical.load
    assert 0.0 < past <= 10 * 1e-12 * 100.0 * m.stiffness * m.size
    # in length control the reported equilibria say the lengths they hold
    bent = statics.equilibrium(GOOD3, tensions=(0.3, 0.0))
    lengths = (float(bent.lengths[0]), float(bent.lengths[1]) + 0.5)  # right slack
    held = statics.critical_load(GOOD3, lengths=lengths)
    assert held.success and held.after is not None
    for eq in (held.equilibrium, held.after):
        assert tuple(eq.commanded) == lengths
    stiff = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3, Springs(2.0, 2.0))
    ms = model(stiff)
    default = statics.critical_load(stiff, tensions=(0.6, 0.0))
    given = statics.critical_load(stiff, tensions=(0.6, 0.0),
                                  max_load=100.0 * ms.stiffness * ms.size)
    assert default.success and given.load == default.load


def test_critical_load_failures_keep_their_shape():
    """Without an equilibrium, or stable up to max_load: success is False (a bool),
    the wrench three NaNs, the direction the normalised one asked for."""
    none = statics.critical_load(GOOD3, lengths=(1.5, 1.5), direction=(0.0, -3.0))
    held = statics.critical_load(GOOD3, tensions=(0.3, 0.0), max_load=0.05,
                                 direction=(0.0, -3.0))
    for crit in (none, held):
        assert crit.success is False
        assert len(crit.wrench) == 3 and all(math.isnan(v) for v in crit.wrench)
        assert crit.direction == (0.0, -1.0, 0.0)


#: a bistable latching segment (free-length ratio 0.8): shortening one cable by 0.3
#: (the other paid out) has many constrained local minima, three of them far apart
LATCH = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3, springs=Springs(free_length_ratio=0.8))


def test_minimise_length_descends_from_far_starts_to_stable_constrained_minima():
    """SLSQP's descent (the fallback of length control) keeps the cable constraints
    and their derivatives: from starts far from any solution it reaches a stable
    constrained minimum (the shortened cable taut at its command with a positive
    tension, the other slack, Pi's gradient balanced, the reduced Hessian positive
    definite), and starts in different regions reach different minima (the active-set
    Newton alone, from a start it was not brought near, finds saddles or nothing)."""
    from tenstack.statics.solvers import State, minimise_length
    from tenstack.statics.stability import is_stable

    m = model(LATCH)
    zero3 = np.zeros(3)
    home = evaluate(m, zero3, np.zeros(2), zero3).lengths
    cmd = home + np.array([-0.3, 1.0])  # the second cable paid out: slack
    found = []
    for a0 in ((0.0, 0.0, 0.0), (-0.5, 0.5, 1.0), (1.0, 1.0, 1.0)):
        r = minimise_length(m, np.array(a0), cmd, zero3)
        assert isinstance(r, State), (a0, r)
        ev = evaluate(m, r.a, r.lam, zero3)
        assert r.active == (0,) and r.lam[0] > 0 and r.lam[1] == 0, (a0, r.active, r.lam)
        assert ev.lengths[0] == pytest.approx(cmd[0], abs=1e-10)
        assert ev.lengths[1] < cmd[1] - 1e-3
        assert np.abs(ev.grad).max() < 1e-9
        assert is_stable(m, r), a0
        found.append(r.a)
    assert min(np.abs(a - b).max() for a, b in itertools.combinations(found, 2)) > 0.5


def test_minimise_length_says_when_no_pose_has_both_cables_that_short():
    from tenstack.statics.failures import Failure, Reason
    from tenstack.statics.solvers import minimise_length

    m = model(LATCH)
    zero3 = np.zeros(3)
    home = evaluate(m, zero3, np.zeros(2), zero3).lengths
    r = minimise_length(m, zero3, home - 3.0, zero3)
    assert isinstance(r, Failure) and r.reason is Reason.UNREACHABLE
    assert r.message == ("the commanded lengths cannot be reached: no pose has both cables "
                         "at most that long (they would have to stretch)")


@pytest.mark.parametrize("last", [0.5, 1.0])
def test_minimise_length_descends_inside_its_bound(last):
    """A bound on the joints steers SLSQP's descent: from (1, 1, 1) with |alpha_3| <= 0.5
    (the start clipped to it) or <= 1 (the start inside it) it reaches the minimum with
    the last joint nearly straight, not the one the unbounded descent reaches
    (alpha_3 = 1.66)."""
    from tenstack.statics.solvers import State, minimise_length

    m = model(LATCH)
    zero3 = np.zeros(3)
    home = evaluate(m, zero3, np.zeros(2), zero3).lengths
    cmd = home + np.array([-0.3, 1.0])
    free = minimise_length(m, np.ones(3), cmd, zero3)
    bound = np.array([2.0, 2.0, last])
    held = minimise_length(m, np.ones(3), cmd, zero3, bound=bound)
    assert isinstance(free, State) and isinstance(held, State)
    assert free.a[2] > 1.5
    assert np.all(np.abs(held.a) <= bound) and abs(held.a[2]) < 0.3
    assert np.abs(evaluate(m, held.a, held.lam, zero3).grad).max() < 1e-9


@pytest.mark.parametrize("status, message, says", [
    (4, "Inequality constraints incompatible",
     "the commanded lengths cannot be reached: no pose has both cables at most that long "
     "(they would have to stretch)"),
    (8, "Positive directional derivative for linesearch",
     "the commanded lengths cannot be reached: no pose has both cables at most that long "
     "(they would have to stretch)"),
    (9, "Iteration limit reached",
     "the commanded lengths cannot be reached with every |alpha| <= pi "
     "(Iteration limit reached)"),
])
def test_unreachable_lengths_say_why_by_slsqp_exit(status, message, says):
    """Length control's fallback names why SLSQP's answer is out of range: no pose meets
    both cables' constraints (SLSQP's exits 4 and 8) or the answer folds past pi."""
    from scipy.optimize import OptimizeResult

    from tenstack.statics.failures import Reason
    from tenstack.statics.solvers import _unreachable

    r = _unreachable(OptimizeResult(status=status, message=message, x=np.zeros(3)))
    assert r.reason is Reason.UNREACHABLE and r.message == says


def test_reduced_jacobian_of_a_friction_state_keeps_the_eigenvalues_of_its_jacobian():
    """With eyelet friction the equilibrium residual's Jacobian is not symmetric; on a
    pose with no active constraint the reduced Jacobian Z^T J Z (Z an orthonormal basis
    of all motions) has J's eigenvalues, and the slowest return rate is their smallest
    real part. A gradient state has none."""
    from tenstack.model.cables import Cables
    from tenstack.statics.command import Command
    from tenstack.statics.control import TensionControl
    from tenstack.statics.friction import friction_mode
    from tenstack.statics.solvers import State
    from tenstack.statics.stability import reduced_jacobian, smallest_real_part

    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
    cables = Cables(0.1)
    eq = statics.equilibrium(stack, tensions=(2.0, 0.5), cables=cables)
    assert eq.success
    m = model(stack)
    u = Command.of(np.array([2.0, 0.5]), np.zeros(3))
    plain = State(eq.alphas.copy(), eq.tensions.copy(), eq.active,
                  evaluate(m, eq.alphas, np.zeros(2), u.load))
    assert reduced_jacobian(plain) is None and math.isnan(smallest_real_part(plain))
    fs = friction_mode(TensionControl(), stack, cables).resume(m, plain, eq.friction, u)
    J = fs.jacobian()
    assert J is not None and fs.rows().shape[0] == 0
    assert np.abs(J - J.T).max() > 1e-6  # not a gradient system
    jr = reduced_jacobian(fs)
    assert jr is not None and jr.shape == J.shape
    want, got = np.linalg.eigvals(J), np.linalg.eigvals(jr)
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), atol=1e-9)
    assert smallest_real_part(fs) == pytest.approx(want.real.min(), rel=1e-12)


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("far", [False, True])
def test_length_starts_step_along_the_motions_that_keep_the_cable_lengths(n, far):
    """Length control's fallback starts: a0 first, then a0 +- 0.05 along an orthonormal
    basis of the motions that keep both cables at their lengths to first order (with
    two joints there are none: every direction of a basis), home last if ``far``."""
    from tenstack.statics.solvers import length_starts

    stack = Stack.regular(Segment(0.2, 0.9, 0.1, 1.0, 0.8), n)
    m = model(stack)
    a0 = np.linspace(0.3, -0.2, n)
    starts = length_starts(m, a0, np.zeros(3), far)
    assert starts[0] is a0
    steps = np.array([s - a0 for s in starts[1:len(starts) - far]])
    assert len(steps) == (2 * (n - 2) if n > 2 else 2 * n)
    np.testing.assert_allclose(steps[0::2], -steps[1::2], atol=1e-15)
    basis = steps[0::2] / 0.05
    np.testing.assert_allclose(basis @ basis.T, np.eye(len(basis)), atol=1e-12)
    if n > 2:
        drho = evaluate(m, a0, np.zeros(2), np.zeros(3)).drho
        np.testing.assert_allclose(drho @ basis.T, 0.0, atol=1e-12)
    if far:
        np.testing.assert_array_equal(starts[-1], np.zeros(n))


class _Matrices:
    """A state reduced to what :func:`tenstack.statics.stability.stability` reads: the
    active constraints' gradients (none), the symmetric matrix of Hill's test, the
    Jacobian (None: a gradient system) and the tensions that scale the tolerance."""

    def __init__(self, hessian: np.ndarray, jacobian: np.ndarray | None):
        self.lam = np.array([0.3, 0.1])
        self._h, self._j = hessian, jacobian

    def rows(self) -> np.ndarray:
        return np.zeros((0, self._h.shape[0]))

    def hessian(self) -> np.ndarray:
        return self._h

    def jacobian(self) -> np.ndarray | None:
        return self._j


def test_an_eigenvalue_exactly_at_the_tolerance_counts_as_zero():
    """The stability module's contract: an eigenvalue *at* or below the tolerance counts
    as zero, for Hill's test and for the reduced Jacobian's real parts alike; the verdict
    carries the eigenvalue it rests on, and the real part where it was needed."""
    from tenstack.statics.stability import DAMPED, UNSTABLE, stability, tolerance

    m = model(Stack.regular(SKEW, 3))
    tol = tolerance(m, np.array([0.3, 0.1]))
    at = np.array([[tol]])
    plain = stability(m, _Matrices(at, None))  # type: ignore[arg-type]
    assert plain.stable is False and plain.min_eigenvalue == tol and plain.hill is True
    assert math.isnan(plain.min_real)
    both = stability(m, _Matrices(at, at))  # type: ignore[arg-type]
    assert both.stable is False and both.label == UNSTABLE
    assert both.min_eigenvalue == tol and both.hill is False and both.min_real == tol
    damped = stability(m, _Matrices(at, np.array([[2.0 * tol]])))  # type: ignore[arg-type]
    assert damped.stable is True and damped.label == DAMPED and damped.hill is False
    assert damped.min_eigenvalue == tol and damped.min_real == 2.0 * tol
    just_above = stability(m, _Matrices(np.array([[2.0 * tol]]), at))  # type: ignore[arg-type]
    assert just_above.stable is True and just_above.hill is True
    assert just_above.min_eigenvalue == 2.0 * tol and math.isnan(just_above.min_real)


def test_the_smallest_real_part_of_one_free_motion_is_its_eigenvalue():
    """With one free motion left the reduced Jacobian is 1 x 1: its one eigenvalue is the
    slowest return rate (NaN only where no free motion is left, or for a gradient state)."""
    from tenstack.statics.stability import smallest_real_part

    one = _Matrices(np.array([[1.5]]), np.array([[-0.25]]))
    assert smallest_real_part(one) == -0.25  # type: ignore[arg-type]
    none = _Matrices(np.zeros((0, 0)), np.zeros((0, 0)))
    assert math.isnan(smallest_real_part(none))  # type: ignore[arg-type]
    assert math.isnan(smallest_real_part(_Matrices(np.array([[1.0]]), None)))  # type: ignore[arg-type]
