"""Tests that kill design/optimize.py mutants the other tests let live
(``tools/mutation.sh optimize``): what a search reports besides its optimum."""

from __future__ import annotations

import numpy as np
import pytest

from tenstack.batch.alpha_sing import alpha_sing
from tenstack.batch.total_energy import total_energy_for
from tenstack.design.backends import LocalBackend
from tenstack.design.chunks import chunk
from tenstack.design.optimize import _non_dominated, global_search, grid_search
from tenstack.design.space import Axis, DesignSpace
from tenstack.model.springs import Springs

PARAMS = ("h1", "h2", "h3", "l1", "l2")
SPACE = DesignSpace((Axis("h1", 0, 1, 4), Axis("h2", 0.2, 2, 5), Axis.fixed("l1", 1.0),
                     Axis("lambda", 0.2, 1, 4)), ("h3=h1", "l2=lambda*l1"))


class Reversed(LocalBackend):
    """Runs the tasks last first, on one numba thread each, and counts them."""

    threads_per_task = 1

    def __init__(self) -> None:
        self.tasks = 0

    def map_unordered(self, fn, args, keys):
        for k, a in reversed(list(zip(keys, args, strict=True))):
            self.tasks += 1
            yield k, fn(*a)


def _everything(space: DesignSpace) -> tuple[dict[str, np.ndarray], np.ndarray]:
    c = chunk(space, space.size, 0)
    return {**c.axes, **c.params}, alpha_sing(*c.design_arrays)


# no module-scoped fixtures: mutmut does not see the code a fixture runs
def _front():
    seen: list[tuple[int, int]] = []
    springs = Springs(2.0, 0.5, 0.6)
    r = grid_search(SPACE, "pareto", springs=springs, chunk_size=7,
                    progress=lambda d, t: seen.append((d, t)))
    return r, seen, springs


def test_pareto_front_reports_its_points_ranges_and_top():
    front = _front()
    r, _seen, springs = front
    _rows, a = _everything(SPACE)
    assert r.success and r.reason == "" and r.objective == "pareto" and r.space is SPACE
    assert r.evaluated == SPACE.size and r.tolerance == 0.0
    n = r.optimal_count
    assert n == len(r.optimal["alpha_sing"]) > 2 and not r.optimal_truncated
    # E_t of the front is that of the springs given (not the default ones)
    et = total_energy_for(tuple(r.optimal[p] for p in PARAMS), r.optimal["alpha_sing"],
                          springs)
    np.testing.assert_allclose(r.optimal["total_energy"], et, rtol=1e-12)
    assert r.ranges == {k: (float(v.min()), float(v.max())) for k, v in r.optimal.items()}
    # the representative is the front's end of largest alpha_sing
    assert r.best_value == float(r.optimal["alpha_sing"].max()) == r.best["alpha_sing"]
    assert r.best == {k: float(v[-1]) for k, v in r.optimal.items()}
    assert r.best["alpha_sing"] == pytest.approx(float(a.max()), abs=1e-9)


def test_pareto_progress_counts_every_design():
    front = _front()
    _r, seen, _springs = front
    assert seen[0] == (0, SPACE.size) and seen[-1] == (SPACE.size, SPACE.size)
    assert [d for d, _t in seen[1:]] == sorted({min(k * 7, SPACE.size)
                                                for k in range(1, SPACE.size // 7 + 2)})


def test_pareto_front_cut_to_keep_says_so():
    front = _front()
    r, _seen, springs = front
    n = r.optimal_count
    cut = grid_search(SPACE, "pareto", springs=springs, chunk_size=7, keep=n - 1)
    assert cut.optimal_truncated and cut.optimal_count == n
    assert len(cut.optimal["alpha_sing"]) == n - 1
    full = grid_search(SPACE, "pareto", springs=springs, chunk_size=7, keep=n)
    assert not full.optimal_truncated and len(full.optimal["alpha_sing"]) == n


def test_pareto_of_a_space_singular_at_home_fails_with_a_reason():
    space = DesignSpace((Axis.fixed("h1", 0.0), Axis.fixed("h2", 0.0), Axis.fixed("l1", 1.0),
                         Axis("lambda", 0.2, 1, 3)), ("h3=h1", "l2=lambda*l1"))
    r = grid_search(space, "pareto")
    assert not r.success and r.reason == "no design with alpha_sing > 0 in the space"
    assert np.isnan(r.best_value) and r.best == {} and r.ranges == {} and r.optimal_count == 0


@pytest.mark.parametrize("objective", ["pareto", "alpha_sing"])
def test_a_backend_scores_every_chunk_and_changes_nothing(objective):
    here = grid_search(SPACE, objective, chunk_size=7)
    backend = Reversed()
    there = grid_search(SPACE, objective, chunk_size=7, backend=backend)
    assert backend.tasks == -(-SPACE.size // 7)
    assert there.best == here.best and there.ranges == here.ranges
    for k, v in here.optimal.items():
        np.testing.assert_array_equal(there.optimal[k], v)


def test_non_dominated_drops_equal_energy_at_a_smaller_angle_and_repeats():
    a = np.array([1.0, 0.5, 1.0, 0.8])
    e = np.array([2.0, 2.0, 2.0, 1.0])
    # (0.5, 2.0) is beaten by (1.0, 2.0); the repeat of point 0 is one point (first index)
    assert _non_dominated(a, e, np.arange(4)).tolist() == [True, False, False, True]


# ----------------------------------------------------------------- global search

#: lambda open at both ends: the search stays strictly inside
OPEN = DesignSpace((Axis("h1", 0, 1, 4), Axis("h2", 0.2, 2, 5), Axis.fixed("l1", 1.0),
                    Axis("lambda", 0.2, 1, 4, open_lower=True, open_upper=True)),
                   ("h3=h1", "l2=lambda*l1"))


def test_global_search_counts_every_design_it_evaluates():
    # three free axes, 5 x 3 designs per generation, the first one and two more
    r = global_search(OPEN, maxiter=2, popsize=5, tol=0.0, seed=5)
    assert r.evaluations == 5 * 3 * 3
    assert 0.2 < r.best["lambda"] < 1.0
    # two generations are not enough: the search says so, with scipy's reason
    assert not r.success and r.reason == "Maximum number of iterations has been exceeded."
    assert r.seed == 5 and r.objective == "alpha_sing"
    done = global_search(OPEN, maxiter=200, popsize=5, seed=5)
    assert done.success and done.reason == ""
    assert done.value == pytest.approx(np.pi / 2, abs=1e-9)


def test_global_energy_search_reports_the_energy_of_its_design_with_the_springs_given():
    springs = Springs(6.0, 2.0, 0.5)
    r = global_search(OPEN, "energy", springs=springs, target=1.0, maxiter=10, popsize=5)
    b = r.best
    want = float(total_energy_for(tuple(np.array([b[p]]) for p in PARAMS),
                                  np.array([b["alpha_sing"]]), springs)[0])
    assert r.value == want == b["total_energy"]


def test_global_energy_search_out_of_reach_of_the_target_fails_with_a_reason():
    low = DesignSpace((Axis("h1", 0, 0.1, 3), Axis("h2", 0.2, 0.3, 3), Axis.fixed("l1", 1.0),
                       Axis("lambda", 0.5, 1, 3)), ("h3=h1", "l2=lambda*l1"))
    r = global_search(low, "energy", target=1.4, maxiter=10, popsize=5)
    assert r.best["alpha_sing"] < 1.0
    assert not r.success
    assert r.reason == "no design found within the workspace tolerance of the target"


def test_global_usable_range_search_reports_the_range_at_its_clearance():
    from tenstack.batch.alpha_contact import usable_range

    r = global_search(OPEN, "usable_range", clearance=0.05, maxiter=3, popsize=5)
    b = r.best
    assert r.clearance == 0.05 and r.value == b["usable_range"]
    assert r.value == float(usable_range(*(np.array([b[p]]) for p in PARAMS), 0.05,
                                         alpha_sing=np.array([b["alpha_sing"]]))[0])


def test_global_energy_search_keeps_the_grid_searchs_workspace_tolerance():
    target = 1.0
    r = global_search(OPEN, "energy", target=target, maxiter=20, popsize=6)
    # the feasible designs: alpha_sing within workspace_tol of the target, 1e-3 rad by
    # default in both searches
    assert abs(r.best["alpha_sing"] - target) <= 1e-3
    assert r.best["total_energy"] == r.value


def test_global_usable_range_search_defaults_to_bodies_as_lines():
    from tenstack.batch.alpha_contact import usable_range

    r = global_search(OPEN, "usable_range", maxiter=3, popsize=5)
    assert r.clearance == grid_search(OPEN, "usable_range").clearance == 0.0
    b = r.best
    assert r.value == float(usable_range(*(np.array([b[p]]) for p in PARAMS), 0.0,
                                         alpha_sing=np.array([b["alpha_sing"]]))[0])


def test_global_search_refusals_name_the_problem():
    with pytest.raises(ValueError, match=r"^global search supports alpha_sing, energy and "
                                         r"usable_range, got 'pareto'$"):
        global_search(OPEN, "pareto")
    with pytest.raises(ValueError, match=r"^objective 'energy' needs a target alpha_sing"):
        global_search(OPEN, "energy")
    fixed = DesignSpace((Axis.fixed("h1", 0.1), Axis.fixed("h2", 1.0), Axis.fixed("l1", 1.0),
                         Axis.fixed("lambda", 0.5)), ("h3=h1", "l2=lambda*l1"))
    with pytest.raises(ValueError, match=r"^global search needs at least one free axis$"):
        global_search(fixed)


# ----------------------------------------------------------------- grid search

def test_alpha_sing_search_does_not_depend_on_the_spring_law():
    r = grid_search(SPACE, springs=Springs(law="tension-only"))
    assert r.success and r.best == grid_search(SPACE).best


@pytest.mark.parametrize("tol", [0.05, 0.3])
def test_alpha_sing_optimal_set_is_every_design_within_tol_radians(tol):
    _rows, a = _everything(SPACE)
    r = grid_search(SPACE, tol=tol, chunk_size=11)
    assert r.optimal_count == int((a >= a.max() - tol).sum())


def test_energy_optimal_set_is_relative_to_the_least_energy_with_the_springs_given():
    springs, target, wtol, tol = Springs(6.0, 2.0, 0.5), 1.0, 0.15, 0.1
    rows, a = _everything(SPACE)
    et = total_energy_for(tuple(rows[p] for p in PARAMS), a, springs)
    feasible = np.abs(a - target) <= wtol
    e_min = float(et[feasible].min())
    assert e_min > 2.0                     # a relative tolerance is not an absolute one here
    r = grid_search(SPACE, "energy", springs=springs, target=target, workspace_tol=wtol,
                    tol=tol, chunk_size=11)
    assert r.success and r.best_value == pytest.approx(e_min, rel=1e-12)
    assert r.optimal_count == int((feasible & (et <= e_min * (1 + tol))).sum())
    assert r.optimal_count != int((feasible & (et <= e_min + tol)).sum())   # not absolute
    assert r.best["total_energy"] == r.best_value


def test_workspace_tolerance_is_inclusive():
    _rows, a = _everything(SPACE)
    target = float(a[np.argsort(a)[a.size // 2]])      # a design's own alpha_sing
    r = grid_search(SPACE, "energy", target=target, workspace_tol=0.0)
    assert r.success and r.best["alpha_sing"] == pytest.approx(target, abs=1e-12)


def test_a_tie_break_direction_is_min_or_max():
    with pytest.raises(ValueError, match=r"^tie-break direction must be min or max, got 'up'$"):
        grid_search(SPACE, tie_break=(("l1", "up"),))


def test_default_tolerances_are_radians_for_angles_and_relative_for_energy():
    from tenstack.design.optimize import DEFAULT_TOL

    assert grid_search(SPACE).tolerance == DEFAULT_TOL
    assert grid_search(SPACE, "energy", target=1.0, workspace_tol=0.15).tolerance == 1e-9
    with pytest.raises(ValueError, match=r"^clearance must be finite and >= 0, got -0.1$"):
        grid_search(SPACE, "usable_range", clearance=-0.1)


@pytest.mark.parametrize("chunk_size", [7, 1000])
def test_candidate_budget_counts_every_candidate_and_fails_with_the_search_state(chunk_size):
    # with tol = 10 rad every design is a candidate: the budget is the space's size
    n = SPACE.size
    ok = grid_search(SPACE, tol=10.0, max_candidates=n, chunk_size=chunk_size)
    assert ok.success and ok.optimal_count == n
    bad = grid_search(SPACE, tol=10.0, max_candidates=n - 1, chunk_size=chunk_size,
                      tie_break=(("h2", "min"),))
    assert bad.success is False
    assert bad.reason == (f"optimal set exceeds {n - 1} designs; lower the resolution or the "
                          "tolerance")
    assert bad.objective == "alpha_sing" and bad.space is SPACE
    assert bad.evaluated == n
    assert bad.tolerance == 10.0 and bad.tie_break == (("h2", "min"),)
    assert bad.target is None and bad.clearance == 0.0


def test_candidate_budget_stops_the_search_where_it_is_exceeded():
    bad = grid_search(SPACE, tol=10.0, max_candidates=10, chunk_size=7)
    assert not bad.success and bad.evaluated == 14     # two chunks hold 14 > 10


def test_an_infeasible_energy_search_fails_with_the_search_state():
    r = grid_search(SPACE, "energy", target=1.55, workspace_tol=1e-12, tie_break=(("h2", "min"),),
                    chunk_size=11)
    assert r.success is False and r.objective == "energy" and r.space is SPACE
    assert r.reason == "no design has alpha_sing within the workspace tolerance of the target"
    assert r.evaluated == SPACE.size and r.tolerance == 1e-9
    assert r.tie_break == (("h2", "min"),) and r.target == 1.55 and r.clearance == 0.0


def test_a_zero_tolerance_keeps_the_exact_ties_of_the_best():
    _rows, a = _everything(SPACE)
    r = grid_search(SPACE, tol=0.0, chunk_size=7)
    assert r.optimal_count == int((a == a.max()).sum()) >= 1
