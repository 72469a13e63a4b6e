"""Follow a tip path (issue 12): continuation keeps the tip on a reachable path."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import equilibrium
from tenstack.statics.follow import follow_path
from tenstack.statics.reach_grid import reach_grid

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)


@pytest.fixture(scope="module")
def grid():
    return reach_grid(GOOD, "tension", points=8)


def _arc(n=8):
    """Tips of a tension ramp: a path the stack can follow (it drew it)."""
    us = np.linspace([0.3, 0.0], [2.0, 0.5], n)
    return np.array([equilibrium(GOOD, tensions=u).tip[:2] for u in us])


def test_reachable_path_is_followed_within_1e6(grid):
    res = follow_path(GOOD, _arc(), grid=grid)
    assert res.success and not res.events
    assert res.max_distance <= 1e-6
    assert np.all(res.stable) and np.all(res.feasible)
    # no jumps: neighbouring rows are close in the joints
    assert float(np.abs(np.diff(res.alphas, axis=0)).max()) < 0.2
    # every row is an equilibrium of its command, reached from the row before
    for k in (0, len(res.path) - 1):
        eq = equilibrium(GOOD, tensions=res.commands[k])
        assert float(np.linalg.norm(eq.tip[:2] - res.path[k])) <= 1e-6


def test_path_leaving_the_reachable_set_says_where(grid):
    arc = _arc(6)
    out = arc[-1] + np.outer(np.arange(1, 3), [-0.4, -0.4])
    res = follow_path(GOOD, np.vstack([arc, out]), grid=grid)
    assert not res.success
    assert res.on_path[:6].all() and not res.on_path[6:].any()
    assert [e.row for e in res.events if e.kind == "unreachable"] == [6]
    assert np.all(np.isfinite(res.distance))


def test_bad_path_raises():
    with pytest.raises(ValueError, match="tip path"):
        follow_path(GOOD, np.zeros((3, 3)))


@pytest.mark.slow
def test_cli_writes_csv_and_figure(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    design = tmp_path / "d.toml"
    design.write_text("[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n"
                      "[stack]\nsegments = 3\n")
    path = tmp_path / "tip.csv"
    path.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in _arc(4).tolist()))
    assert main(["stack", "follow", "--design", str(design), "--path", str(path), "--grid",
                 "6", "--out", "f", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] is True and out["max_distance"] <= 1e-6
    lines = (tmp_path / "f.csv").read_text().splitlines()
    assert lines[0].startswith("row,x_path,y_path,command_tension_left")
    assert len(lines) == 5
    assert (tmp_path / "f.png").stat().st_size > 0
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n1,2\nfoo\n")
    assert main(["stack", "follow", "--design", str(design), "--path", str(bad)]) == 2
    assert "line 3: expected two numbers" in capsys.readouterr().err


def test_length_control_stops_at_the_stall_and_says_why():
    """Under length control the branch of this arc ends in a certified stall between
    its 8th and 9th points (the lengths fold): the follower approaches it in bounded
    halvings, keeps the nearest point and names the stall."""
    us = np.linspace([0.3, 0.0], [2.0, 0.5], 10)
    pts = np.array([equilibrium(GOOD, tensions=u).tip[:2] for u in us])[6:9]
    res = follow_path(GOOD, pts, "length", grid=reach_grid(GOOD, "length", points=6))
    assert res.on_path[:2].all() and not res.on_path[2]
    (event,) = res.events
    assert event.row == 2 and event.kind == "unreachable"
    assert "cannot be reached" in event.detail
    # the point kept is a stable, feasible length-control equilibrium of its command
    eq = equilibrium(GOOD, lengths=res.commands[2])
    assert eq.stable and eq.feasible
