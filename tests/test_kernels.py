"""Batch kernels (issue 6): every route of alpha_sing against the certified path,
E_t against mpmath's tanh-sinh quadrature, and reproducibility."""

import math

import mpmath
import numba
import numpy as np
import pytest
from hypothesis import given

from strategies import designs
from tenstack.analysis import energy
from tenstack.analysis.singularity import (
    singularities,
    singularity_coefficients,
)
from tenstack.batch import total_energy as kernels
from tenstack.batch.alpha_sing import _alpha_sing_kernel, alpha_sing
from tenstack.model.segment import Segment, home_length, rho_squared_coefficients
from tenstack.roots import certified, fast
from test_singularity import _tangency_designs


def paper_designs(n, seed):
    rng = np.random.default_rng(seed)
    lam = rng.uniform(1 / 20, 1, n)
    l1 = rng.uniform(1e-3, 4.5, n)
    h = rng.uniform(0, 1, n)
    return np.column_stack([h, rng.uniform(0, 2, n), h, l1, lam * l1])


def certified_error(d, value):
    """Distance of ``value`` from the certified enclosure of alpha_sing."""
    lo, hi = singularities(Segment(*d)).alpha_sing_interval
    return max(lo - value, value - hi, 0.0)


def singularity_quartic(d):
    k0, a1, b1, a2, b2 = singularity_coefficients(*d)
    c = np.array(certified.half_angle_quartic(k0, a1, b1, a2, b2))
    m = np.array(certified.half_angle_quartic(abs(k0), abs(a1), abs(b1), abs(a2), abs(b2),
                                                True))
    size = float(np.sum(d))
    return (k0, a1, b1, a2, b2), c, m, size * size


def route_lockstep(designs, start="zero"):
    """Route 1 (and 2) alone: Halley in lock-step, then certify_nearest."""
    out = []
    for d in designs:
        _trig, c, m, scale = singularity_quartic(d)
        v = 16 * fast._EPS * (m.max() + 16 * scale)
        if abs(c[0]) <= v + 16 * fast._EPS * m[0]:
            out.append(-1.0)
            continue
        c = -c if c[0] > 0 else c
        cols = [np.array([x]) for x in c]
        t, last = np.array([0.0]), np.array([1.0])
        fast.halley_steps(*cols, t, last, 1, 7)
        if start == "mirror":
            t, last = -0.5 * t, np.array([1.0])
            fast.halley_steps(*cols, t, last, 1, 7)
        out.append(fast.certify_nearest(*c, *m, v, t[0], last[0]))
    return np.array(out)


def route_isolation(designs):
    """Route 3 alone: Descartes isolation (smallest_root_fast)."""
    out = []
    for d in designs:
        trig, _c, _m, scale = singularity_quartic(d)
        out.append(fast.smallest_root_fast(*trig, scale))
    return np.array(out)


def adversarial_designs():
    rows = [tuple(r) for r in _tangency_designs()[::3]]
    for lam in (0.05, 0.5, 1.0):
        for l1 in (0.1, 1.0, 4.4):
            thr = 4 * lam * l1 / (1 + lam)
            for rel in (0, 1e-13, -1e-13, 1e-8, -1e-8, 1e-4, -1e-4):
                rows.append((0.0, thr * (1 + rel), 0.0, l1, lam * l1))
    rng = np.random.default_rng(5)
    for _ in range(30):  # tiny or zero leading coefficient: a root at or near alpha = pi
        x1, x3, y1, y2 = rng.uniform(0.05, 1.5, 4)
        hz = 2 * (x3 * y1 + x1 * y2) / (y1 + y2)
        for rel in (0, 1e-14, -1e-8):
            rows.append((x1, hz * (1 + rel), x3, y1, y2))
    for eps in (1e-12, 1e-9, 1e-6):  # a root next to alpha = 0
        rows += [(eps, eps, eps, 1.0, 1.0), (0.0, eps, 0.0, 2.0, 0.5), (eps, 0.0, 0.0, 1.0, 3.0)]
    return np.array(rows)


@pytest.mark.parametrize("route", ["lockstep", "mirror", "isolation"])
def test_each_alpha_sing_route_is_right_whenever_it_answers(route):
    rnd = paper_designs(400, 17)
    adv = adversarial_designs()
    fn = {"lockstep": route_lockstep, "mirror": lambda d: route_lockstep(d, "mirror"),
          "isolation": route_isolation}[route]
    for batch in (rnd, adv):
        got = fn(batch)
        for d, g in zip(batch, got, strict=True):
            if g >= 0:
                assert certified_error(d, g) <= 1e-9, (route, d, g)
    decided = np.mean(fn(rnd) >= 0)
    # the routes must do real work, or the test above would be vacuous
    assert decided >= {"lockstep": 0.85, "mirror": 0.0, "isolation": 0.95}[route]


def test_mirror_start_catches_what_halley_from_zero_misses():
    rnd = paper_designs(600, 23)
    first = route_lockstep(rnd)
    missed = rnd[first < 0]
    assert len(missed) > 5
    assert np.mean(route_lockstep(missed, "mirror") >= 0) > 0.5


def test_kernel_on_adversarial_designs_and_no_silent_fallback_loss():
    adv = adversarial_designs()
    fast = alpha_sing(*adv.T)
    for d, f in zip(adv, fast, strict=True):
        assert certified_error(d, f) <= 1e-9
    # the kernel alone (without the certified rescue) declines rather than errs
    raw = np.empty(len(adv))
    _alpha_sing_kernel(*(np.ascontiguousarray(c) for c in adv.T), raw)
    for d, r in zip(adv, raw, strict=True):
        if r >= 0:
            assert certified_error(d, r) <= 1e-9


def test_nearest_root_on_the_right_of_zero():
    # designs where Halley from t = 0 converges to the far root first
    rnd = paper_designs(3000, 29)
    first = route_lockstep(rnd[:600])
    picked = rnd[:600][first < 0][:40]
    fast = alpha_sing(*picked.T)
    for d, f in zip(picked, fast, strict=True):
        assert certified_error(d, f) <= 1e-9


def test_alpha_sing_does_not_depend_on_batch_or_threads():
    d = paper_designs(5000, 31)
    full = alpha_sing(*d.T)
    alone = np.array([alpha_sing(*row)[()] for row in d[:: 97]])
    assert np.array_equal(full[:: 97], alone)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = alpha_sing(*d.T)
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(full.view(np.int64), one.view(np.int64))


# ------------------------------------------------------------------ E_t


def test_gauss_rule_has_its_exactness_degree():
    for k in range(24):
        exact = 2.0 / (k + 1) if k % 2 == 0 else 0.0
        g10 = float(np.dot(kernels.G10_WEIGHTS, kernels.G10_NODES ** k))
        if k <= 19:
            assert g10 == pytest.approx(exact, abs=1e-15)
        elif k == 20:
            assert abs(g10 - exact) > 1e-8
    assert kernels.G10_NODES.size == 10


def mp_total_energy(d, a, k1=1.0, k2=1.0, ratio=0.4, free_length=None):
    """E_t by mpmath's tanh-sinh quadrature of eq. (11), from the points (eqs. 2-6):
    independent of the kernel's half-angle substitution and of the closed
    form of int rho^2 the kernel and the library share."""
    with mpmath.workdps(20):
        h1, h2, h3, l1, l2 = (mpmath.mpf(float(x)) for x in d)
        if free_length is None:
            l0 = mpmath.mpf(ratio) * mpmath.sqrt((l1 - l2) ** 2 + (h1 + h2 + h3) ** 2)
        else:
            l0 = mpmath.mpf(free_length)

        def rho(al, sign):
            al = sign * al
            xd = -h2 * mpmath.sin(al) - h3 * mpmath.sin(2 * al)
            yd = h1 + h2 * mpmath.cos(al) + h3 * mpmath.cos(2 * al)
            return mpmath.sqrt((xd - l2 * mpmath.cos(2 * al) + l1) ** 2
                               + (yd - l2 * mpmath.sin(2 * al)) ** 2)

        def e(al):
            return (k1 * (rho(al, 1) - l0) ** 2 + k2 * (rho(al, -1) - l0) ** 2) / 2

        am = mpmath.mpf(float(a))
        return float(mpmath.quad(e, [-am, 0, am], method="tanh-sinh"))


def kink_designs():
    """Designs whose cable nearly vanishes at the singular end (the hard case).

    For h1 = h3 = 0 and l1 = l2, rho1 = 0 exactly at alpha_sing = asin(h2 / 2 l1)
    (an exact kink at the end); perturbing l2 or h1 moves the zero off the
    interval by a little. Plus the random designs whose rho1 comes closest to 0.
    """
    rows = []
    for L in (0.5, 3.0):
        for h2 in (0.3, 1.0):
            for rel in (0.0, 1e-9, -1e-6, 1e-3):
                rows.append((0.0, h2 * L, 0.0, L, L * (1 + rel)))
                rows.append((1e-7 * L, h2 * L, 0.0, L, L * (1 + rel)))
    pool = paper_designs(20000, 41)
    a = alpha_sing(*pool.T)
    K, P, Q, R, S = rho_squared_coefficients(*pool.T)
    grid = np.linspace(-1, 1, 801)[:, None] * a
    rho2 = K + P * np.cos(grid) + Q * np.sin(grid) + R * np.cos(2 * grid) + S * np.sin(2 * grid)
    closeness = rho2.min(axis=0) / K
    rows += [tuple(pool[i]) for i in np.argsort(closeness)[:12]]
    return np.array(rows)


@pytest.mark.parametrize("which", ["random", "kink"])
def test_total_energy_kernel_matches_mpmath(which):
    d = paper_designs(16, 43) if which == "random" else kink_designs()
    a = alpha_sing(*d.T)
    got = kernels.total_energy(*d.T, alpha_sing=a)
    for row, ai, g in zip(d, a, got, strict=True):
        ref = mp_total_energy(row, ai)
        assert g == pytest.approx(ref, rel=1e-10, abs=1e-300), (row, ai)


def test_total_energy_kernel_matches_mpmath_and_the_library_with_its_options():
    d = paper_designs(40, 47)
    a = alpha_sing(*d.T)
    springs = [energy.Springs(), energy.Springs(2.0, 0.5, free_length_ratio=0.7),
               energy.Springs(1.0, 3.0, free_length=0.25)]
    for s in springs:
        got = kernels.total_energy(*d.T, alpha_sing=a, k1=s.k1, k2=s.k2,
                                   free_length_ratio=s.free_length_ratio,
                                   free_length=s.free_length)
        for i, (row, ai, g) in enumerate(zip(d, a, got, strict=True)):
            lib = energy.total_energy(Segment(*row), s, float(ai))
            assert g == pytest.approx(lib, rel=1e-10)
            if i % 4 == 0:  # the truth, by quadrature of eq. (11) itself
                ref = mp_total_energy(row, ai, s.k1, s.k2, s.free_length_ratio,
                                      s.free_length)
                assert g == pytest.approx(ref, rel=1e-10) and lib == pytest.approx(ref,
                                                                                   rel=1e-10)
    # alpha_sing computed by the kernel when not given; zero travel has zero energy
    assert np.array_equal(kernels.total_energy(*d.T), kernels.total_energy(*d.T, alpha_sing=a))
    assert kernels.total_energy(0.0, 0.0, 0.0, 1.0, 2.0)[()] == 0.0


def test_total_energy_kernel_validates_and_broadcasts():
    out = kernels.total_energy(0.0, np.linspace(0.5, 2, 4)[:, None], 0.0, 1.0,
                               np.array([0.5, 1.0]))
    assert out.shape == (4, 2) and np.all(out > 0)
    with pytest.raises(ValueError, match="l1"):
        kernels.total_energy(0.0, 1.0, 0.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="k1"):
        kernels.total_energy(0.0, 1.0, 0.0, 1.0, 1.0, k1=-1.0)
    with pytest.raises(ValueError, match="not both"):
        kernels.total_energy(0.0, 1.0, 0.0, 1.0, 1.0, free_length=1.0, free_length_ratio=0.4)
    with pytest.raises(ValueError, match="alpha_sing"):
        kernels.total_energy(0.0, 1.0, 0.0, 1.0, 1.0, alpha_sing=2.0)


def test_total_energy_does_not_depend_on_batch():
    d = paper_designs(3000, 53)
    full = kernels.total_energy(*d.T)
    alone = np.array([kernels.total_energy(*row)[()] for row in d[::101]])
    assert np.array_equal(full[::101].view(np.int64), alone.view(np.int64))


def test_home_length_scaling_and_paper_example():
    # the paper's stable example: E_t of (0, 1, 0, 1, 1) with k = 1
    a = math.pi / 6  # asin(h2 (l1 + l2) / (4 l1 l2)) = asin(1/2)
    got = kernels.total_energy(0.0, 1.0, 0.0, 1.0, 1.0)[()]
    assert got == pytest.approx(mp_total_energy((0, 1, 0, 1, 1), a), rel=1e-12)
    # E_t scales as length^2 (springs) x angle^0 with the free length ratio fixed
    d = paper_designs(20, 59)
    assert np.allclose(kernels.total_energy(*(d * 3).T), 9 * kernels.total_energy(*d.T),
                       rtol=1e-12, atol=0)
    assert home_length(0, 1, 0, 1, 1) == 1.0


@pytest.mark.parametrize("command", [
    ["singularities", "--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1", "--l2", "1", "--json"],
    ["energy", "--h1", "0", "--h2", "1", "--h3", "0", "--l1", "1", "--l2", "1", "--json"],
])
def test_single_design_commands_compile_nothing(command, tmp_path):
    """No numba compilation on a one-design command's path: with an empty cache
    directory, numba would leave its cache files there had it compiled anything."""
    import subprocess
    import sys

    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path / "nbcache")}
    proc = subprocess.run([sys.executable, "-m", "tenstack", *command], env=env,
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "alpha_sing" in proc.stdout
    made = list((tmp_path / "nbcache").rglob("*")) if (tmp_path / "nbcache").exists() else []
    assert not [p for p in made if p.suffix in (".nbi", ".nbc")]


@given(designs())
def test_alpha_sing_kernel_against_certified_on_hypothesis_designs(d):
    # designs() reaches the corners: zero links, the smallest plates, h up to 2
    got = float(alpha_sing(*d)[()])
    assert certified_error(d, got) <= 1e-9
    row = np.array([d])
    assert route_isolation(row)[0] < 0 or certified_error(d, route_isolation(row)[0]) <= 1e-9
    lock = route_lockstep(row)[0]
    assert lock < 0 or certified_error(d, lock) <= 1e-9


@given(designs())
def test_total_energy_kernel_against_mpmath_on_hypothesis_designs(d):
    seg = Segment(*d)
    a = singularities(seg).alpha_sing
    ref = mp_total_energy(d, a)
    got = float(kernels.total_energy(*d, alpha_sing=a)[()])
    lib = energy.total_energy(seg, energy.Springs(), a)
    tol = 1e-12 * max(sum(d), 1e-300) ** 2
    assert got == pytest.approx(ref, rel=1e-9, abs=tol)
    assert lib == pytest.approx(ref, rel=1e-9, abs=tol)


# ------------------------------------------------------------------ shared pieces


EDGE_VALUES = (0.0, -0.0, 1e-300, 1.0, -1e-300, -1.0, math.inf, -math.inf, math.nan)


def test_the_compiled_validity_test_is_check_designs_rule():
    from tenstack.batch.validity import valid_design
    from tenstack.model.segment import check_design

    rng = np.random.default_rng(3)
    for _ in range(400):
        d = [float(rng.choice(EDGE_VALUES)) if rng.random() < 0.4 else 1.0 for _ in range(5)]
        try:
            check_design(*d)
            ok = True
        except ValueError:
            ok = False
        assert valid_design(*d) is ok, d


def test_kernel_threads_are_scoped_to_the_block_and_the_thread():
    import threading

    from tenstack.batch.parallel import kernel_threads

    before = numba.get_num_threads()
    other = []
    with kernel_threads(1):
        assert numba.get_num_threads() == 1
        t = threading.Thread(target=lambda: other.append(numba.get_num_threads()))
        t.start()
        t.join()
    assert numba.get_num_threads() == before
    assert other == [numba.config.NUMBA_NUM_THREADS]  # another thread never saw the 1
    with pytest.raises(KeyError), kernel_threads(10_000):
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS  # clamped
        raise KeyError
    assert numba.get_num_threads() == before
    with kernel_threads(None):
        assert numba.get_num_threads() == before


def test_kernels_run_from_many_threads_at_once():
    from concurrent.futures import ThreadPoolExecutor

    d = paper_designs(3000, 41)
    ref = alpha_sing(*d.T)
    with ThreadPoolExecutor(4) as pool:
        outs = list(pool.map(lambda _: alpha_sing(*d.T), range(8)))
    for out in outs:
        assert np.array_equal(out.view(np.int64), ref.view(np.int64))


def test_total_energy_for_is_the_kernel_with_the_springs():
    d = paper_designs(50, 43)
    a = alpha_sing(*d.T)
    for springs in (energy.Springs(), energy.Springs(2.0, 0.5, free_length_ratio=0.7),
                    energy.Springs(1.0, 3.0, free_length=0.25)):
        got = kernels.total_energy_for(tuple(d.T), a, springs)
        want = kernels.total_energy(*d.T, alpha_sing=a, k1=springs.k1, k2=springs.k2,
                                    free_length_ratio=springs.free_length_ratio,
                                    free_length=springs.free_length)
        assert np.array_equal(got, want)
    assert kernels.total_energy_for(tuple(d[:0].T), a[:0]).shape == (0,)


def test_kernel_inputs_are_their_own_arrays_not_broadcast_views():
    # numpy warns (FutureWarning; later: an error) when numba types a view of
    # np.broadcast_arrays as writeable, which happens when a kernel compiles or loads
    # from the cache: the batch entry points hand the kernels their own copies
    import warnings

    from tenstack.batch.parallel import flat_inputs

    h = np.linspace(0.1, 1.0, 4)
    shape, flat = flat_inputs(h, 1.0, h.reshape(4), np.float64(2.0))
    assert shape == (4,) and len(flat) == 4
    for x in flat:
        assert x.flags.owndata and x.flags.c_contiguous and x.dtype == np.float64
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            assert x.flags.writeable
    assert np.array_equal(flat[0], h) and np.array_equal(flat[3], np.full(4, 2.0))
