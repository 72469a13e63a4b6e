"""Design search: grid optimum, optimal set, global cross-check, E_t and Pareto."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tenstack.analysis.energy import total_energy
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.batch.total_energy import total_energy_for
from tenstack.design.chunks import chunk
from tenstack.design.optimize import global_search, grid_search
from tenstack.design.space import Axis, DesignSpace, paper_space
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

HALF_PI = math.pi / 2


def _all(space: DesignSpace) -> tuple[dict[str, np.ndarray], np.ndarray]:
    c = chunk(space, space.size, 0)
    return {**c.axes, **c.params}, alpha_sing(*c.design_arrays)


def test_paper_optimum_is_half_pi_with_h1_zero() -> None:
    space = paper_space(9)
    r = grid_search(space, chunk_size=97)   # many chunks: exercises the pruning
    assert r.success
    assert r.best_value == pytest.approx(HALF_PI, abs=1e-9)
    rows, a = _all(space)
    opt = a >= a.max() - r.tolerance
    assert r.optimal_count == int(opt.sum()) > 1          # not unique
    assert r.ranges["h1"] == (0.0, 0.0)                   # section 5: h1 = 0
    for name in ("h2", "l1", "lambda"):
        assert r.ranges[name] == (rows[name][opt].min(), rows[name][opt].max())
    np.testing.assert_array_equal(np.sort(r.optimal["l1"]), np.sort(rows["l1"][opt]))


def test_tie_break_picks_largest_l1_then_largest_h2() -> None:
    r = grid_search(paper_space(9))
    assert r.best["l1"] == r.ranges["l1"][1]
    same_l1 = r.optimal["l1"] == r.best["l1"]
    assert r.best["h2"] == r.optimal["h2"][same_l1].max()
    r2 = grid_search(paper_space(9), tie_break=(("l1", "min"),))
    assert r2.best["l1"] == r2.ranges["l1"][0]


def test_optimal_set_characterisation_for_h1_h3_zero() -> None:
    """alpha_sing = pi/2 iff h2 >= 4 lambda l1 / (1 + lambda) when h1 = h3 = 0.

    From d(rho1^2)/d alpha = cos a (8 l1 l2 sin a - 2 h2 (l1 + l2)) (transcribed
    from the issue); designs within 1e-9 of the boundary are left out, since a
    double root there makes both answers right to rounding.
    """
    space = paper_space({"h1": 2, "h2": 41, "l1": 37, "lambda": 23}).with_axis(
        Axis.fixed("h1", 0.0))
    r = grid_search(space)
    rows, a = _all(space)
    bound = 4 * rows["lambda"] * rows["l1"] / (1 + rows["lambda"])
    clear = np.abs(rows["h2"] - bound) > 1e-9
    reach = a >= HALF_PI - r.tolerance
    np.testing.assert_array_equal(reach[clear], (rows["h2"] >= bound)[clear])
    assert r.optimal_count == int(reach.sum())


def test_h1_positive_never_reaches_the_optimum() -> None:
    space = paper_space(9).with_axis(Axis("h1", 0.05, 1.0, 9))
    r = grid_search(space)
    assert r.best_value < HALF_PI - 1e-3


@pytest.mark.parametrize("space", [
    paper_space(11),
    # an interior optimum below pi/2: short middle link, fixed plates
    DesignSpace((Axis("h1", 0, 1, 41), Axis("h2", 0, 0.5, 41), Axis.fixed("l1", 1.0),
                 Axis.fixed("l2", 1.0)), ("h3=h1",)),
])
def test_grid_and_differential_evolution_agree(space: DesignSpace) -> None:
    g = grid_search(space)
    d = global_search(space, seed=1)
    assert g.success and d.success
    # the continuum can only do better than the grid, and not by much here
    assert d.value >= g.best_value - 1e-9
    assert d.value - g.best_value < 2e-2
    assert float(alpha_sing(*(d.best[p] for p in ("h1", "h2", "h3", "l1", "l2")))) == \
        pytest.approx(d.value, abs=1e-12)


def test_global_search_is_seeded() -> None:
    space = paper_space(5)
    assert global_search(space, seed=3).best == global_search(space, seed=3).best


@settings(max_examples=15)
@given(st.floats(0, 1).map(lambda x: 0.0 if x < 1e-9 else x),
       st.floats(0, 2).map(lambda x: 0.0 if x < 1e-9 else x), st.floats(0.05, 4.5),
       st.floats(0.05, 1), st.floats(0.2, 0.8))
def test_batch_total_energy_matches_adaptive_quadrature(h1: float, h2: float, l1: float,
                                                        lam: float, ratio: float) -> None:
    seg = Segment(h1, h2, h1, l1, lam * l1)
    springs = Springs(1.0, 2.0, free_length_ratio=ratio)
    a = float(alpha_sing(*seg.params))
    want = total_energy(seg, springs, a)
    got = total_energy_for(tuple(np.array([v]) for v in seg.params), np.array([a]), springs)
    assert got[0] == pytest.approx(want, rel=1e-9, abs=1e-12)


def test_energy_objective_is_the_feasible_minimum() -> None:
    space = DesignSpace((Axis.fixed("h1", 0.0), Axis("h2", 0.2, 2, 7), Axis.fixed("l1", 1.0),
                         Axis("lambda", 0.2, 1, 5)), ("h3=h1", "l2=lambda*l1"))
    target = 1.0
    r = grid_search(space, "energy", target=target, workspace_tol=0.3)
    rows, a = _all(space)
    feasible = np.flatnonzero(np.abs(a - target) <= 0.3)
    assert r.success and feasible.size > 1
    springs = Springs()
    et = [total_energy(Segment(*(rows[p][i] for p in ("h1", "h2", "h3", "l1", "l2"))),
                       springs, a[i]) for i in feasible]
    assert r.best_value == pytest.approx(min(et), rel=1e-9)
    bad = grid_search(space, "energy", target=0.01, workspace_tol=1e-6)
    assert not bad.success and "tolerance" in bad.reason


def test_pareto_front_is_non_dominated_and_complete() -> None:
    space = DesignSpace((Axis("h1", 0, 1, 4), Axis("h2", 0.2, 2, 5), Axis.fixed("l1", 1.0),
                         Axis("lambda", 0.2, 1, 4)), ("h3=h1", "l2=lambda*l1"))
    r = grid_search(space, "pareto", chunk_size=7)
    rows, a = _all(space)
    et = total_energy_for(tuple(rows[p] for p in ("h1", "h2", "h3", "l1", "l2")), a)
    fa, fe = r.optimal["alpha_sing"], r.optimal["total_energy"]
    for x, y in zip(fa, fe, strict=True):
        dominated = (a >= x - 1e-9) & (et <= y) & ((a > x + 1e-9) | (et < y))
        assert not dominated.any()
    # every usable grid point is dominated by, or equal to, a front point (designs
    # singular at home, alpha_sing = 0, are left out of the front); angles within the
    # kernels' 1e-9 are ties
    for x, y in zip(a, et, strict=True):
        assert x <= 0 or np.any((fa >= x - 1e-9) & (fe <= y))
    assert np.all(np.diff(fa) > 0) and np.all(fa > 0)


def test_pareto_front_takes_rounding_level_angles_as_ties() -> None:
    from tenstack.design.optimize import _non_dominated

    # pi/2 + 6e-15 with a larger E_t beside pi/2: one point of the front, not a jump
    a = np.array([np.pi / 2 + 6e-15, np.pi / 2, 1.0])
    e = np.array([7.1, 1.3, 0.5])
    assert _non_dominated(a, e, np.arange(3)).tolist() == [False, True, True]
    # angles apart by more than the resolution stay two points
    a[0] = np.pi / 2 + 1e-8
    assert _non_dominated(a, e, np.arange(3)).tolist() == [True, True, True]


def test_pareto_front_leaves_out_designs_singular_at_home() -> None:
    space = DesignSpace((Axis("h1", 0, 1, 3), Axis("h2", 0, 2, 5), Axis.fixed("l1", 1.0),
                         Axis("lambda", 0.2, 1, 3)), ("h3=h1", "l2=lambda*l1"))
    _rows, a = _all(space)
    assert np.any(a == 0)                      # h1 = h2 = h3 = 0 is singular at home
    r = grid_search(space, "pareto")
    assert r.success and np.all(r.optimal["alpha_sing"] > 0)


def test_progress_reports_every_design() -> None:
    seen: list[tuple[int, int]] = []
    space = paper_space(5)
    grid_search(space, chunk_size=100, progress=lambda d, t: seen.append((d, t)))
    assert seen[0] == (0, space.size) and seen[-1] == (space.size, space.size)
    assert all(b[0] >= a[0] for a, b in itertools.pairwise(seen))


@pytest.mark.parametrize("kwargs", [
    {"objective": "nope"},
    {"objective": "energy"},
    {"objective": "energy", "target": 3.0},
    {"tol": -1.0},
])
def test_bad_requests_raise_value_error(kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        grid_search(paper_space(3), **kwargs)  # type: ignore[arg-type]


# ----------------------------------------------------------------- usable range


def test_usable_range_objective_is_the_best_min_of_the_certified_routes() -> None:
    from tenstack.batch.alpha_contact import usable_range, usable_range_certified

    space = paper_space({"h1": 3, "h2": 5, "l1": 5, "lambda": 3})
    for c in (0.0, 0.05):
        r = grid_search(space, "usable_range", clearance=c)
        assert r.success and r.objective == "usable_range" and r.clearance == c
        values, a = _all(space)
        u = usable_range(*(values[p] for p in ("h1", "h2", "h3", "l1", "l2")), c, alpha_sing=a)
        assert r.best_value == pytest.approx(u.max(), abs=1e-9)
        top = Segment(*(r.best[p] for p in ("h1", "h2", "h3", "l1", "l2")))
        assert usable_range_certified(top, c) >= r.best_value - 1e-6
        assert r.optimal_count == int(np.sum(u >= u.max() - r.tolerance))
        assert r.to_dict()["clearance"] == c
    # a clearance can only shrink the optimal set
    assert (grid_search(space, "usable_range", clearance=0.05).optimal_count
            <= grid_search(space, "usable_range").optimal_count)


def test_usable_range_global_search_reaches_the_grid() -> None:
    space = paper_space(9)
    g = grid_search(space, "usable_range", clearance=0.05)
    de = global_search(space, "usable_range", clearance=0.05, maxiter=60, seed=1)
    assert de.objective == "usable_range" and de.clearance == 0.05
    assert de.value >= g.best_value - 1e-6
    assert de.best["usable_range"] == de.value <= de.best["alpha_sing"] + 1e-15


def test_alpha_sing_results_keep_their_json_form() -> None:
    assert "clearance" not in grid_search(paper_space(3)).to_dict()


@pytest.mark.parametrize("objective", ["energy", "pareto"])
def test_batch_energy_objectives_refuse_the_tension_only_law(objective: str) -> None:
    springs = Springs(law="tension-only")
    with pytest.raises(ValueError, match="tension-only"):
        grid_search(paper_space(3), objective, springs=springs, target=0.5)
    if objective == "energy":
        with pytest.raises(ValueError, match="tension-only"):
            global_search(paper_space(3), objective, springs=springs, target=0.5)
    with pytest.raises(ValueError, match="tension-only"):
        total_energy_for([np.ones(2)] * 5, np.full(2, 0.5), springs)


def test_bad_clearance_is_refused() -> None:
    with pytest.raises(ValueError, match="clearance"):
        grid_search(paper_space(3), "usable_range", clearance=-0.1)
    with pytest.raises(ValueError, match="clearance"):
        global_search(paper_space(3), "usable_range", clearance=math.nan)
