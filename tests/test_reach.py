"""Reach (issue 12): commands that put the tip at a target, checked on `equilibrium` itself."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import equilibrium
from tenstack.statics.reach import reach
from tenstack.statics.reach_grid import length_range, reach_grid

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
LAND = 1e-9


@pytest.fixture(scope="module")
def tension_grid():
    return reach_grid(GOOD, "tension", points=10)


def _lands(stack, mode, commands, target):
    kw = {"tensions" if mode == "tension" else "lengths": commands}
    eq = equilibrium(stack, **kw)
    assert eq.success and eq.stable and eq.feasible
    return float(np.linalg.norm(eq.tip[:2] - np.asarray(target)))


def test_random_reachable_targets_land_to_1e9_in_tension(tension_grid):
    rng = np.random.default_rng(7)
    top = float(tension_grid.commands[-1, -1, 0])
    done = 0
    while done < 3:
        u = rng.uniform(0.0, top, 2)
        eq = equilibrium(GOOD, tensions=u)
        if not (eq.stable and eq.feasible):
            continue
        target = eq.tip[:2]
        res = reach(GOOD, target, "tension", grid=tension_grid)
        assert res.reached, res.reason
        assert res.best is not None and res.distance <= LAND
        assert _lands(GOOD, "tension", res.best.commands, target) <= LAND
        done += 1


def test_random_reachable_targets_land_to_1e9_in_length():
    grid = reach_grid(GOOD, "length", points=10)
    rng = np.random.default_rng(3)
    done = 0
    while done < 3:
        u = rng.uniform(0.0, 4.0, 2)
        eq = equilibrium(GOOD, tensions=u)
        if not (eq.stable and eq.feasible):
            continue
        target = eq.tip[:2]
        res = reach(GOOD, target, "length", grid=grid)
        assert res.reached, res.reason
        assert res.best is not None
        _lo, hi = length_range(GOOD)
        assert np.all(np.asarray(res.best.commands) <= hi + 1e-12)
        assert _lands(GOOD, "length", res.best.commands, target) <= LAND
        done += 1


def test_unreachable_target_gives_the_nearest_point(tension_grid):
    target = (5.0, 0.0)  # further than the stack is long
    res = reach(GOOD, target, "tension", grid=tension_grid)
    assert not res.reached
    assert res.best is not None and not res.solutions
    d = float(np.linalg.norm(res.best.equilibrium.tip[:2] - np.array(target)))
    assert res.distance == pytest.approx(d, rel=1e-12)
    assert res.distance > 1.0
    # no grid point is nearer than the answer: it is a nearest point found
    ok = tension_grid.tips[tension_grid.usable][:, :2]
    assert res.distance <= float(np.linalg.norm(ok - np.array(target), axis=1).min()) + 1e-12
    assert res.to_dict()["reached"] is False


def test_grid_of_another_stack_is_refused(tension_grid):
    other = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 2)
    with pytest.raises(ValueError, match="another stack"):
        reach(other, (0.0, 2.0), grid=tension_grid)


@pytest.mark.parametrize("target", [(1.0,), (np.nan, 1.0), (1, 2, 3, 4)])
def test_bad_targets_raise(target, tension_grid):
    with pytest.raises(ValueError, match="target"):
        reach(GOOD, target, grid=tension_grid)


def test_cli_json_contract_and_landing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    design = tmp_path / "d.toml"
    design.write_text("[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n"
                      "[stack]\nsegments = 3\n")
    eq = equilibrium(GOOD, tensions=(1.0, 0.5))
    x, y = (repr(float(v)) for v in eq.tip[:2])
    assert main(["stack", "reach", "--design", str(design), "--target", x, y, "--grid", "6",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("reached", "commands", "mode", "alphas", "tip", "tensions", "margin",
                "feasible", "distance"):
        assert key in out
    assert out["reached"] is True and out["mode"] == "tension"
    assert _lands(GOOD, "tension", out["commands"], eq.tip[:2]) <= LAND
    assert main(["stack", "reach", "--design", str(design), "--target", "9", "9", "--grid", "4",
                 "--json"]) == 0
    far = json.loads(capsys.readouterr().out)
    assert far["reached"] is False and far["distance"] > 1


def test_target_with_theta(tension_grid):
    eq = equilibrium(GOOD, tensions=(1.2, 0.3))
    res = reach(GOOD, tuple(eq.tip), "tension", grid=tension_grid)
    assert res.reached, res.reason
    assert res.best is not None and abs(res.best.theta_error) <= LAND
    assert _lands(GOOD, "tension", res.best.commands, eq.tip[:2]) <= LAND
    # the same position with another orientation: three conditions, two cables
    off = reach(GOOD, (*eq.tip[:2], eq.tip[2] + 0.5), "tension", grid=tension_grid)
    assert not off.reached and off.distance > 1e-3
