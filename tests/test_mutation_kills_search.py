"""More tests that kill design/optimize.py mutants (``tools/mutation.sh optimize``): the
usable-range pruning against brute force, the certified optimum, the optimal set's scores,
what a result carries, the refusals' messages, and differential evolution's box, cost and
defaults (issue 14, "tests that catch what they claim")."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize as sopt

from tenstack.analysis.singularity import alpha_sing_certified
from tenstack.batch.alpha_contact import usable_range, usable_range_certified
from tenstack.batch.alpha_sing import alpha_sing
from tenstack.batch.total_energy import total_energy_for
from tenstack.design import optimize
from tenstack.design.chunks import chunk
from tenstack.design.optimize import global_search, grid_search
from tenstack.design.space import Axis, DesignSpace
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs

PARAMS = ("h1", "h2", "h3", "l1", "l2")
SPACE = DesignSpace((Axis("h1", 0, 1, 4), Axis("h2", 0.2, 2, 5), Axis.fixed("l1", 1.0),
                     Axis("lambda", 0.2, 1, 4)), ("h3=h1", "l2=lambda*l1"))
#: 65,536 designs in one chunk: more than the 4,096 whose usable range is computed first
WIDE = DesignSpace((Axis("h1", 0, 1, 16), Axis("h2", 0.2, 2, 16), Axis("h3", 0, 1, 16),
                    Axis.fixed("l1", 1.0), Axis("l2", 0.2, 2, 16)))
#: open ends, a width of 2 and a lower end off zero: the box of differential evolution
OPEN = DesignSpace((Axis("h1", 0.1, 2.1, 3, open_lower=True), Axis("h2", 0.5, 2.5, 3,
                    open_upper=True), Axis.fixed("l1", 1.0), Axis.fixed("lambda", 0.8)),
                   ("h3=h1", "l2=lambda*l1"))


def _every(space: DesignSpace) -> tuple[tuple[np.ndarray, ...], np.ndarray]:
    c = chunk(space, space.size, 0)
    return c.design_arrays, alpha_sing(*c.design_arrays)


# ----------------------------------------------------------------- grid search

@pytest.mark.parametrize("tol", [0.5, 0.7])
def test_usable_range_pruning_keeps_every_design_within_tol_of_the_best(tol):
    """Brute force (every design's usable range, no pruning) against the search, whose
    pruning skips a design only when its alpha_sing, the usable range's cap, lies more
    than tol below the best usable range found: thousands of designs beyond the first
    4,096 are within tol here."""
    arrays, a = _every(WIDE)
    u = usable_range(*arrays, 0.02, alpha_sing=a)
    assert int((u < a).sum()) > 0           # the clearance cuts some ranges short
    within = u >= u.max() - tol
    assert int(within.sum()) > 4096
    r = grid_search(WIDE, "usable_range", clearance=0.02, tol=tol)
    assert r.success and r.optimal_count == int(within.sum())


def test_the_optimum_is_the_certified_value_of_the_best_design():
    """The optimal set spans 0.3 rad: the first of it in grid order is not the best."""
    arrays, a = _every(WIDE)
    i = int(np.argmax(a))
    assert int((a == a[i]).sum()) == 1
    top = Segment(*(float(x[i]) for x in arrays))
    r = grid_search(WIDE, tol=0.3)
    assert r.best_value == alpha_sing_certified(top)
    # WIDE's optimal set holds hundreds of designs at pi/2 (h1 = 0); off h1 = 0 the
    # first of the set in grid order (0.98 rad) is not the best (1.28 rad)
    off = DesignSpace((Axis("h1", 0.3, 1, 8), Axis("h2", 0.2, 2, 8), Axis.fixed("l1", 1.0),
                       Axis("lambda", 0.2, 1, 8)), ("h3=h1", "l2=lambda*l1"))
    arrays_off, a_off = _every(off)
    best = Segment(*(float(x[int(np.argmax(a_off))]) for x in arrays_off))
    first = Segment(*(float(x[int(np.flatnonzero(a_off >= a_off.max() - 0.3)[0])])
                      for x in arrays_off))
    r_off = grid_search(off, tol=0.3)
    assert r_off.optimal_count > 1
    assert r_off.best_value == alpha_sing_certified(best)
    assert r_off.best_value > alpha_sing_certified(first) + 0.2
    # the clearance belongs to the usable range: an alpha_sing search ignores it
    assert grid_search(WIDE, tol=0.3, clearance=0.3).best_value == r.best_value
    # a design whose range the bodies cut short at clearance 0.2: its optimum is the
    # certified usable range at that clearance
    one = DesignSpace((Axis.fixed("h1", 0.3), Axis.fixed("h2", 0.2), Axis.fixed("h3", 0.3),
                       Axis.fixed("l1", 1.0), Axis.fixed("l2", 0.8)))
    seg = Segment(0.3, 0.2, 0.3, 1.0, 0.8)
    assert usable_range_certified(seg, 0.2) < usable_range_certified(seg) - 0.05
    ru = grid_search(one, "usable_range", clearance=0.2)
    assert ru.best_value == usable_range_certified(seg, 0.2)


@pytest.mark.parametrize("objective", ["alpha_sing", "usable_range", "energy"])
def test_the_optimal_sets_scores_are_the_objective_of_its_rows(objective):
    springs = Springs(2.0, 0.5, 0.6)
    kw = {"target": 1.0, "workspace_tol": 0.15, "tol": 0.5} if objective == "energy" else {
        "tol": 0.3}
    r = grid_search(SPACE, objective, springs=springs, clearance=0.01, chunk_size=7, **kw)
    assert r.success and r.reason == "" and r.evaluated == SPACE.size
    rows = tuple(r.optimal[p] for p in PARAMS)
    a = alpha_sing(*rows)
    want = {"alpha_sing": a, "usable_range": usable_range(*rows, 0.01, alpha_sing=a),
            "energy": total_energy_for(rows, a, springs)}[objective]
    assert r.optimal_count == len(r.optimal["score"]) > 1
    assert np.array_equal(r.optimal["score"], want)
    assert r.target == kw.get("target") and r.clearance == 0.01


@pytest.mark.parametrize("target, wtol", [(1.0, 0.15), (1.2, 0.3)])
def test_energy_re_pruning_keeps_a_relative_tolerance_across_chunks(target, wtol):
    """Chunks of 3: the best improves chunk after chunk, and the candidates kept before
    are re-pruned each time at E_min (1 + tol), not at E_min + tol. At (1.2, 0.3) a
    design of the second chunk is within E_min (1 + tol) of the best (chunk 9, E_min =
    5.44 > 1) but not within E_min + tol: an absolute re-pruning would drop it."""
    springs, tol = Springs(6.0, 2.0, 0.5), 0.1
    arrays, a = _every(SPACE)
    et = total_energy_for(arrays, a, springs)
    feasible = np.abs(a - target) <= wtol
    e_min = float(et[feasible].min())
    r = grid_search(SPACE, "energy", springs=springs, target=target, workspace_tol=wtol,
                    tol=tol, chunk_size=3)
    assert r.optimal_count == int((feasible & (et <= e_min * (1 + tol))).sum())


def test_the_optimal_set_shown_is_cut_to_keep_only_beyond_it():
    n = SPACE.size
    at = grid_search(SPACE, tol=10.0, keep=n)
    assert at.optimal_count == n and not at.optimal_truncated
    assert len(at.optimal["h1"]) == n
    below = grid_search(SPACE, tol=10.0, keep=n - 1)
    assert below.optimal_truncated and len(below.optimal["h1"]) == n - 1


def test_default_workspace_tolerance_and_keep():
    """1e-3 rad around the target; 100,000 rows of the optimal set shown."""
    _arrays, a = _every(SPACE)
    target = float(a[np.argsort(a)[a.size // 2]]) + 5e-4
    r = grid_search(SPACE, "energy", target=target)
    assert r.success and abs(r.best["alpha_sing"] - target) <= 1e-3
    assert grid_search(SPACE, "energy", target=target + 0.5e-3 + 1e-3).success is False
    big = DesignSpace((Axis("h1", 0, 1, 317), Axis("h2", 0.2, 2, 316), Axis.fixed("l1", 1.0),
                       Axis.fixed("lambda", 0.7)), ("h3=h1", "l2=lambda*l1"))
    assert big.size == 100_172
    r = grid_search(big, tol=10.0)
    assert r.optimal_count == big.size and r.optimal_truncated
    assert len(r.optimal["h1"]) == 100_000


def test_failed_searches_keep_the_target_and_clearance():
    bad = grid_search(SPACE, "usable_range", tol=10.0, max_candidates=3, clearance=0.04)
    assert not bad.success and bad.clearance == 0.04 and bad.target is None
    bad = grid_search(SPACE, "energy", target=1.0, workspace_tol=10.0, tol=1e6,
                      max_candidates=3)
    assert not bad.success and bad.target == 1.0
    off = grid_search(SPACE, "energy", target=1.55, workspace_tol=1e-12, clearance=0.04)
    assert not off.success and off.clearance == 0.04 and off.target == 1.55


def test_refusals_name_the_problem_and_the_value():
    from tenstack.design.optimize import OBJECTIVES

    with pytest.raises(ValueError, match="^objective must be one of "
                       + ", ".join(OBJECTIVES) + ", got 'foo'$"):
        grid_search(SPACE, "foo")
    with pytest.raises(ValueError, match=r"^tolerance must be finite and >= 0, got -1.0$"):
        grid_search(SPACE, tol=-1.0)
    with pytest.raises(ValueError, match=r"^chunk size must be >= 1, got 0$"):
        grid_search(SPACE, chunk_size=0)
    # the Pareto front's E_t is the batch kernel's: the linear law only
    with pytest.raises(ValueError, match=r"^spring law 'tension-only' is not supported"):
        grid_search(SPACE, "pareto", springs=Springs(law="tension-only"))


@pytest.mark.parametrize("target", [0.0, math.pi / 2])
def test_an_energy_target_may_lie_on_either_end_of_its_range(target):
    r = grid_search(SPACE, "energy", target=target, workspace_tol=1e-12)
    assert r.target == target          # a search (it may find nothing), not a refusal


# ----------------------------------------------------------------- global search

def _recording(monkeypatch):
    seen: dict[str, object] = {}
    real = sopt.differential_evolution

    def de(cost, bounds, **kw):
        seen["cost"], seen["bounds"], seen["kw"] = cost, bounds, kw
        return real(cost, bounds, **kw)

    monkeypatch.setattr(optimize.sopt, "differential_evolution", de)
    return seen


def test_open_ends_move_inwards_by_1e9_of_the_width(monkeypatch):
    seen = _recording(monkeypatch)
    global_search(OPEN, maxiter=2, popsize=5)
    assert seen["bounds"] == [(0.1 + 1e-9 * 2.0, 2.1), (0.5, 2.5 - 1e-9 * 2.0)]


def test_the_energy_cost_is_e_t_plus_its_documented_penalty(monkeypatch):
    """Inside the workspace tolerance the cost is E_t with the springs given; outside it
    E_t + 1e6 * miss * (1 + E_t), miss the distance beyond the tolerance (docstring)."""
    seen = _recording(monkeypatch)
    springs, target, wtol = Springs(3.0, 0.5, 0.3), 0.9, 0.05
    global_search(OPEN, "energy", springs=springs, target=target, workspace_tol=wtol,
                  maxiter=2, popsize=5)
    x = np.array([[0.3, 0.9, 1.7], [1.0, 2.0, 0.8]])        # (h1, h2) of three designs
    h1, h2 = x
    arrays = (h1, h2, h1, np.ones(3), np.full(3, 0.8))
    a = alpha_sing(*arrays)
    et = total_energy_for(arrays, a, springs)
    miss = np.maximum(np.abs(a - target) - wtol, 0.0)
    assert list(miss > 0) == [False, True, True]      # alpha_sing 0.884, 0.784, 0.486
    cost = seen["cost"](x)
    assert np.array_equal(cost[miss == 0], et[miss == 0])
    assert np.allclose(cost, et + 1e6 * miss * (1.0 + et), rtol=1e-15, atol=0)


def test_global_defaults_seed_0_300_generations_population_20(monkeypatch):
    seen = _recording(monkeypatch)
    r = global_search(OPEN)
    assert r.seed == 0
    assert {k: seen["kw"][k] for k in ("seed", "maxiter", "popsize", "tol")} == {
        "seed": 0, "maxiter": 300, "popsize": 20, "tol": 1e-10}


def test_global_energy_search_within_reach_succeeds():
    r = global_search(OPEN, "energy", target=1.0, maxiter=200, popsize=8, tol=1e-2)
    assert abs(r.best["alpha_sing"] - 1.0) <= 1e-3
    assert r.success and r.reason == ""


def test_global_usable_range_keeps_the_clearance_in_its_value():
    # h2 = 0.2: the bodies cut every range of this box short at clearance 0.2
    short = DesignSpace((Axis("h1", 0.3, 0.31, 2), Axis.fixed("h2", 0.2), Axis.fixed("l1", 1.0),
                         Axis.fixed("lambda", 0.8)), ("h3=h1", "l2=lambda*l1"))
    r = global_search(short, "usable_range", clearance=0.2, maxiter=5, popsize=5)
    b = r.best
    seg = Segment(*(b[p] for p in PARAMS))
    assert r.value == pytest.approx(usable_range_certified(seg, 0.2), abs=1e-9)
    assert r.value < usable_range_certified(seg) - 0.05


@pytest.mark.slow  # 10,000,001 designs, about 5 s and 0.5 GB
def test_the_default_candidate_budget_is_ten_million():
    big = DesignSpace((Axis("h1", 0, 1, 11), Axis("h2", 0.2, 2, 909_091), Axis.fixed("l1", 1.0),
                       Axis.fixed("lambda", 0.7)), ("h3=h1", "l2=lambda*l1"))
    assert big.size == 10_000_001
    r = grid_search(big, tol=10.0)
    assert not r.success and r.reason.startswith("optimal set exceeds 10000000 designs")
