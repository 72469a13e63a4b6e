"""The representative of an optimal set is the one a brute-force sort picks.

The tie-break rule orders the optimal set by several keys, each largest or
smallest first, then by grid order. A test where every rule picks the same
design proves nothing; here the rules mix directions (l1 largest, h2
smallest, ...) on spaces whose optimal set is large, and the representative
and the optimal set are compared with a plain Python sort of every design
evaluated one by one.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tenstack.batch.alpha_sing import alpha_sing
from tenstack.design.chunks import designs_at
from tenstack.design.optimize import DEFAULT_TOL, grid_search, tie_break
from tenstack.design.space import paper_space

SPACE = paper_space(9)  # 6,561 designs; about a hundred reach pi/2


def _brute_force(rule):
    flat = np.arange(SPACE.size, dtype=np.int64)
    params, axes = designs_at(SPACE, flat)
    a = alpha_sing(*(params[p] for p in ("h1", "h2", "h3", "l1", "l2")))
    best = float(a.max())
    rows = {**axes, **params}
    optimal = [int(i) for i in flat if a[i] >= best - DEFAULT_TOL]

    def key(i):
        return (*(-rows[n][i] if d == "max" else rows[n][i] for n, d in rule), i)

    return best, optimal, sorted(optimal, key=key)[0], rows


RULES = [
    (("l1", "max"), ("h2", "min")),
    (("h2", "min"), ("l1", "max")),
    (("lambda", "min"), ("h2", "max"), ("l1", "min")),
    (("l1", "min"), ("lambda", "max")),
    (("h2", "max"), ("lambda", "min")),
]


@pytest.mark.parametrize("rule", RULES, ids=lambda r: ",".join(f"{n} {d}" for n, d in r))
def test_the_representative_is_the_brute_force_sorts_first(rule):
    best, optimal, first, rows = _brute_force(rule)
    assert len(optimal) > 20  # a real tie: many designs reach the optimum
    got = grid_search(SPACE, tie_break=rule, chunk_size=1000)
    assert got.success and got.optimal_count == len(optimal)
    assert math.isclose(got.best_value, best, abs_tol=1e-9)
    for name in ("h1", "h2", "l1", "lambda"):
        assert got.best[name] == rows[name][first], name
    # the optimal set itself, in grid order
    assert np.array_equal(got.optimal["l1"], rows["l1"][optimal])
    assert np.array_equal(got.optimal["h2"], rows["h2"][optimal])
    # and tie_break() on the optimal set picks the same row
    i = tie_break({k: v for k, v in got.optimal.items() if k != "score"}, rule)
    assert got.optimal["l1"][i] == rows["l1"][first]


def test_mixed_rules_really_disagree():
    """The rules above pick different designs (else the test above proves nothing)."""
    picks = {_brute_force(rule)[2] for rule in RULES}
    assert len(picks) >= 4
