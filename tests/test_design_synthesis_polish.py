"""The local polish of the smallest-force design (issue 12): better, re-checked, near optimal."""

from __future__ import annotations

import csv
import json
import math
import shlex
from dataclasses import dataclass

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.design.bending import lumen_excess
from tenstack.design.candidate import evaluate
from tenstack.design.polish import polish
from tenstack.io.designfile import load_design, stack_from_table
from tenstack.io.requirements import load_requirements
from tenstack.statics import compliance, equilibrium
from test_design_synthesis import SMALL as BASE
from test_design_synthesis import design_once

BUDGET = 80
#: Two segments, four free variables (h1, h3 and the taper held): the polish converges
#: within the budget, so its answer can be checked against its neighbourhood.
SMALL = BASE
for _old, _new in (("polish = 0", f"polish = {BUDGET}"),
                   ("segments = [2, 3]", "segments = [2, 2]"),
                   ("h1 = [0.0, 3.0]", "h1 = [1.0, 1.0]"), ("h3 = [0.0, 3.0]", "h3 = [1.0, 1.0]"),
                   ("lambda = [0.8, 1.0]", "lambda = [0.9, 0.9]")):
    assert _old in SMALL
    SMALL = SMALL.replace(_old, _new)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return design_once(tmp_path_factory, "design_polish", SMALL)


@pytest.fixture(scope="module")
def front(run):
    with (run[1].parent / f"{run[1].name}_front.csv").open() as f:
        return list(csv.DictReader(f))


def test_polished_design_beats_the_nsga_pick_and_is_marked(front):
    assert front[0]["origin"] == "polish"
    assert [r["origin"] for r in front[1:]] == ["nsga2"] * (len(front) - 1)
    nsga = min(float(r["tension [N]"]) for r in front[1:])
    assert float(front[0]["tension [N]"]) < nsga


def test_polished_design_rechecked_with_its_check_line(run, front, capsys):
    req_path, stem, summary = run
    req = load_requirements(req_path)
    design_file = str(stem.with_suffix(".toml"))
    tension = float(front[0]["tension [N]"])
    assert summary["polished"] and summary["best"]["tension"] == tension
    assert 0 < summary["polish_evaluations"] <= BUDGET
    check = summary["check"]
    assert f"--tensions {tension!r} 0" in check
    capsys.readouterr()
    assert main([*shlex.split(check)[1:], "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["stable"] and out["feasible"]
    assert abs(abs(out["tip"][2]) - req.tip_angle) <= 1e-9
    assert out["min_eigenvalue"] >= req.min_margin
    design = load_design(design_file)
    stack = stack_from_table(design.segment, design.springs, design.extra["stack"])
    assert lumen_excess(stack, out["alphas"], out["tip"], req.lumen_diameter) <= 0
    eq = equilibrium(stack, tensions=(tension, 0.0), tip_force=req.tip_load)
    np.testing.assert_allclose(eq.alphas, out["alphas"], rtol=0, atol=1e-12)
    c = compliance(stack, eq).compliance[:2, :2]
    assert 1.0 / np.linalg.norm(c, 2) >= req.min_stiffness


def test_no_design_near_the_polished_one_does_clearly_better(run, front):
    """A brute-force neighbourhood: each free variable moved by +-2 % of its range
    (clipped to the box); none that meets every requirement needs 1 % less force."""
    req = load_requirements(run[0])
    names = list(front[0])[:8]
    x = np.array([float(front[0][n]) for n in names])
    tension = float(front[0]["tension [N]"])
    b = np.array(req.search.bounds)
    free = [i for i in range(7) if b[i, 1] > b[i, 0]]
    steps = []
    for i in free:
        for s in (-1, 1):
            e = np.zeros(8)
            e[i] = s
            steps.append(e)
    met = 0
    for e in steps:
        y = np.clip(x + 0.02 * e * (b[:, 1] - b[:, 0]), b[:, 0], b[:, 1])
        c = evaluate(req, y)
        if c.meets:
            met += 1
            assert c.tension >= tension * (1 - 1e-2), (y, c.tension)
    assert met > 0  # the check is not empty


@dataclass(frozen=True)
class _Toy:
    """An analytic 'design': force 1 + |x - (0.3, 0.6)|^2, required x0 + x1 >= 1.2."""

    x: tuple[float, ...]

    @property
    def tension(self) -> float:
        return 1.0 + (self.x[0] - 0.3) ** 2 + (self.x[1] - 0.6) ** 2

    @property
    def meets(self) -> bool:
        return self.violations(None)[0] <= 0

    def violations(self, req: object, /) -> tuple[float, float, float, float]:
        return (1.2 - self.x[0] - self.x[1], -1.0, -1.0, -1.0)


def test_polish_reaches_a_known_constrained_minimum():
    count = []

    def judge(x):
        count.append(x)
        return _Toy(x)

    bounds = [(0.0, 1.0), (0.0, 1.0), (3.0, 3.0)]
    done = polish([_Toy((0.9, 0.9, 3.0))], judge, None, bounds, 200)
    assert done.improved and done.best.meets and done.evaluations == len(set(count)) <= 200
    # the minimum is the projection of (0.3, 0.6) on x0 + x1 = 1.2: (0.45, 0.75), 1.045
    assert done.best.tension == pytest.approx(1.045, abs=1e-6)
    np.testing.assert_allclose(done.best.x, (0.45, 0.75, 3.0), atol=1e-3)
    assert polish([_Toy((0.9, 0.9, 3.0))], judge, None, bounds, 200) == done  # deterministic


@dataclass(frozen=True)
class _TwoBasins:
    """Force min(1.2 + |x - p|^2, 1 + 4 |x - q|^2), p = (0.2, 0.2), q = (0.8, 0.8): the
    smallest-force start can lie in the worse basin."""

    x: tuple[float, ...]

    @property
    def tension(self) -> float:
        x = np.asarray(self.x[:2])
        return float(min(1.2 + np.sum((x - 0.2) ** 2), 1.0 + 4.0 * np.sum((x - 0.8) ** 2)))

    meets = True

    def violations(self, req: object, /) -> tuple[float, float, float, float]:
        return (-1.0, -1.0, -1.0, -1.0)


def test_polish_goes_on_from_the_best_of_several_starts():
    """One run from the smallest-force start stays in its basin (1.2); the successive
    halving over the starts finds the other basin's minimum (1.0) from a start that
    needed more force."""
    bounds = [(0.0, 1.0), (0.0, 1.0), (3.0, 3.0)]
    a, b = _TwoBasins((0.25, 0.2, 3.0)), _TwoBasins((0.6, 0.6, 3.0))
    assert a.tension < b.tension
    alone = polish([a], _TwoBasins, None, bounds, 200)
    assert alone.best.tension == pytest.approx(1.2, abs=1e-6)
    both = polish([a, b], _TwoBasins, None, bounds, 200)
    assert both.best.tension == pytest.approx(1.0, abs=1e-6) and both.evaluations <= 200
    np.testing.assert_allclose(both.best.x, (0.8, 0.8, 3.0), atol=1e-3)
    assert polish([b, a, a], _TwoBasins, None, bounds, 200) == both  # order, repeats


def test_polish_keeps_its_budget_and_never_returns_a_failing_design():
    bounds = [(0.0, 1.0), (0.0, 1.0), (3.0, 3.0)]
    short = polish([_Toy((0.9, 0.9, 3.0))], _Toy, None, bounds, 5)
    assert short.evaluations == 5 and short.best.meets
    bad = _Toy((0.1, 0.1, 3.0))  # does not meet: nothing to polish
    assert polish([bad], _Toy, None, bounds, 50).best is bad
    assert math.isfinite(short.best.tension)


def test_bad_polish_budget_is_one_line(tmp_path, capsys):
    path = tmp_path / "r.toml"
    path.write_text(SMALL.replace(f"polish = {BUDGET}", "polish = -1"))
    assert main(["design", str(path), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert "optimizer.polish must be a whole number in [0, 100000]" in err
    assert err.count("\n") == 1 and not list(tmp_path.glob("x*"))


def test_polish_gives_the_same_answer_on_local_processes():
    """The runs are independent tasks: two spawned processes give the answer the
    sequential polish gives, evaluation counts included."""
    from tenstack.design.backends import ProcessBackend

    bounds = [(0.0, 1.0), (0.0, 1.0), (3.0, 3.0)]
    starts = [_TwoBasins((0.25, 0.2, 3.0)), _TwoBasins((0.6, 0.6, 3.0)),
              _TwoBasins((0.4, 0.1, 3.0))]
    here = polish(starts, _TwoBasins, None, bounds, 200)
    with ProcessBackend(2) as backend:
        there = polish(starts, _TwoBasins, None, bounds, 200, backend)
    assert there == here and here.best.tension == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("args, message", [
    (["--jobs", "0"], "--jobs must be an integer in [1, 256], got 0"),
    (["--jobs", "2", "--workers", "2"],
     "give --jobs or a Dask option (--scheduler, --workers), not both"),
])
def test_bad_jobs_is_one_line(tmp_path, capsys, args, message):
    path = tmp_path / "r.toml"
    path.write_text(SMALL)
    assert main(["design", str(path), "--out", str(tmp_path / "d"), *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]
    assert list(tmp_path.iterdir()) == [path]
