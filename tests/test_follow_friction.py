"""Follow a tip path through eyelets with friction (issue 12): the eyelet history carried."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import trajectory
from tenstack.statics.follow import follow_path
from tenstack.statics.reach_grid import reach_grid

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
MU = 0.1
CABLES = Cables(MU)
RAMP = np.linspace([0.3, 0.0], [2.0, 0.5], 5)


@pytest.fixture(scope="module")
def followed():
    """The tips of a loading ramp with friction (a path the stack drew), followed."""
    drawn = trajectory(GOOD, RAMP, cables=CABLES)
    assert drawn.success
    res = follow_path(GOOD, drawn.tips[:, :2], grid=reach_grid(GOOD, "tension", points=6),
                      cables=CABLES)
    return drawn, res


def test_reachable_path_with_friction_is_kept_within_1e6(followed):
    drawn, res = followed
    assert res.success and res.max_distance <= 1e-6
    assert np.all(res.stable) and np.all(res.feasible)
    assert float(np.abs(np.diff(res.alphas, axis=0)).max()) < 0.2  # no joint jumps
    # the path drawn by a ramp is followed by that ramp's commands
    assert np.allclose(res.commands, RAMP, atol=1e-6)
    # the command trajectory, driven as one path through the eyelets, keeps the tip there
    replay = trajectory(GOOD, res.commands, cables=CABLES)
    assert float(np.abs(replay.tips[:, :2] - drawn.tips[:, :2]).max()) <= 1e-6


def test_rows_carry_the_eyelet_states_and_the_capstan_ratio(followed):
    _, res = followed
    assert len(res.friction) == len(res.path) == len(res.eyelet_events)
    assert res.eyelet_events[0]  # row 0: every eyelet leaves slack on the loading from rest
    assert [e for e in res.events if e.kind == "eyelet" and e.row == 0]
    for rep in res.friction[1:]:
        assert rep.states == (("slip-in",) * 3, ("slip-out",) * 3)
        # a slipping eyelet: T_e = T_(e-1) exp(-s mu phi_e), s = +1 sliding in (loading),
        # -1 sliding out; T_(-1) the actuator's tension
        for j, s in ((0, 1.0), (1, -1.0)):
            before = np.concatenate([[rep.actuator[j]], rep.pieces[j, :-1]])
            assert np.allclose(rep.pieces[j] / before, np.exp(-s * MU * rep.wrap[j]),
                               rtol=1e-12)


def test_cli_follow_with_friction_writes_eyelet_columns(followed, tmp_path, monkeypatch,
                                                        capsys):
    drawn, _ = followed
    monkeypatch.chdir(tmp_path)
    design = tmp_path / "d.toml"
    design.write_text("[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n"
                      "[stack]\nsegments = 3\n")
    path = tmp_path / "tip.csv"
    path.write_text("x,y\n" + "".join(f"{x!r},{y!r}\n" for x, y in drawn.tips[:3, :2].tolist()))
    assert main(["stack", "follow", "--design", str(design), "--path", str(path), "--grid",
                 "6", "--friction", str(MU), "--out", "f", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] is True and out["max_distance"] <= 1e-6
    assert out["friction"]["friction"] == MU
    lines = (tmp_path / "f.csv").read_text().splitlines()
    head = lines[0].split(",")
    assert head[-1] == "eyelet_events" and "eyelets_left" in head
    row = lines[2].split(",")
    assert row[head.index("eyelets_left")] == "slip-in|slip-in|slip-in"
    assert math.isfinite(float(row[head.index("piece_tension_left_A")]))


def test_path_followed_back_shows_the_capstan_hysteresis():
    """One segment, the loading curve of the left cable out and back: on the way back
    the left cable pays out (its eyelet slips out) and the commands differ from the way
    out at the same points; each cable's actuator tension is its first piece's times the
    capstan factor e^(+mu phi) slipping in, e^(-mu phi) slipping out."""
    one = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 1)
    drawn = trajectory(one, np.linspace([0.3, 0.0], [1.2, 0.0], 4), cables=CABLES)
    out_path = drawn.tips[:, :2]
    res = follow_path(one, np.vstack([out_path, out_path[-2::-1]]),
                      grid=reach_grid(one, "tension", points=6), cables=CABLES)
    assert res.max_distance <= 1e-6 and np.all(res.stable)
    assert float(np.abs(np.diff(res.alphas, axis=0)).max()) < 0.2
    for k in range(1, 3):  # path point k, out (row k) and back (row 6 - k)
        a, b = res.friction[k], res.friction[6 - k]
        assert a.states[0] == ("slip-in",) and b.states[0] == ("slip-out",)
        # hysteresis: the same point needs other commands back (the right cable, slack
        # on the way out, pulls against the paying-out left one)
        assert float(np.abs(res.commands[6 - k] - res.commands[k]).max()) > 0.05
        assert b.states[1] == ("slip-in",)
        assert b.actuator[1] / b.pieces[1, 0] == pytest.approx(math.exp(MU * b.wrap[1, 0]),
                                                               rel=1e-12)
        assert a.actuator[0] / a.pieces[0, 0] == pytest.approx(math.exp(MU * a.wrap[0, 0]),
                                                               rel=1e-12)
        assert b.actuator[0] / b.pieces[0, 0] == pytest.approx(math.exp(-MU * b.wrap[0, 0]),
                                                               rel=1e-12)
