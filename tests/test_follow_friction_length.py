"""Follow a tip path in length control through eyelets with friction (issue 12).

In length control from rest a second cable cannot go taut under friction (no
consistent eyelet state: :mod:`tenstack.statics.reach_friction`), so the paths
here are drawn by one taut cable, the other slack at the seed grid's longest
length: the left cable shortened, then paid out again along the same commands.
Paid out, its eyelets slip out or stick (the dead band), and the tip comes back
on another curve: the path the follow must keep, and the commands that drew it.
"""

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
GRID = reach_grid(GOOD, "length", points=6)
SLACK = GRID.hi[1]  # the slack cable's command: what the follow's reach gives it
LEFT = np.linspace(1.36, 1.1, 4)
#: out (the left cable shortened) and back along the same commands
COMMANDS = np.column_stack([np.concatenate([LEFT, LEFT[-2::-1]]), np.full(7, SLACK)])
DESIGN = "[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n[stack]\nsegments = 3\n"


@pytest.fixture(scope="module")
def followed():
    drawn = trajectory(GOOD, COMMANDS, "length", cables=CABLES)
    assert drawn.success, drawn.reason
    return drawn, follow_path(GOOD, drawn.tips[:, :2], "length", grid=GRID, cables=CABLES)


def test_a_length_path_with_friction_is_kept_within_1e6(followed):
    _, res = followed
    assert res.mode == "length" and res.success and res.max_distance <= 1e-6
    assert np.all(res.stable) and np.all(res.feasible)
    assert float(np.abs(np.diff(res.alphas, axis=0)).max()) < 0.2  # no joint jumps
    # the path drawn by the commands is followed by those commands (the left cable's
    # length; the right one slack, the tension it carries zero)
    assert np.allclose(res.commands[:, 0], COMMANDS[:, 0], atol=1e-6)
    assert np.all(res.tensions[:, 1] == 0.0)
    # hysteresis: back at the same commands the tip is elsewhere (the eyelets hold)
    for k in range(3):
        assert res.commands[k, 0] == pytest.approx(res.commands[6 - k, 0], abs=1e-6)
        assert float(np.linalg.norm(res.tips[k, :2] - res.tips[6 - k, :2])) > 0.05


def test_replaying_the_commands_lands_on_the_path(followed):
    """The command trajectory, driven as one path through the eyelets, keeps the tip on
    the path; the eyelet states are the follow's."""
    _, res = followed
    replay = trajectory(GOOD, res.commands, "length", cables=CABLES)
    assert replay.success
    assert float(np.abs(replay.tips[:, :2] - res.path).max()) <= 1e-6
    assert [r.states for r in replay.friction] == [r.states for r in res.friction]


def test_every_row_holds_the_capstan_ratio(followed):
    """Eyelet e of a taut cable: T_e = T_(e-1) e^(-mu phi_e) slipping in (the cable
    drawn in), e^(+mu phi_e) slipping out (paid out), inside that cone sticking; the
    actuator's tension T_(-1) is the row's cable tension. The way back sticks somewhere
    (the dead band) and slips out somewhere: both are checked."""
    _, res = followed
    seen = set()
    for k, rep in enumerate(res.friction):
        assert rep is not None
        assert rep.states[1] == ("slack",) * 3 and rep.actuator[1] == 0.0
        assert rep.actuator[0] == pytest.approx(res.tensions[k, 0], rel=1e-12)
        before = np.concatenate([[rep.actuator[0]], rep.pieces[0, :-1]])
        ratio = rep.pieces[0] / before
        assert np.allclose(ratio, rep.ratio[0], rtol=1e-12)
        cone = np.exp(MU * rep.wrap[0])
        for state, r, c in zip(rep.states[0], ratio, cone, strict=True):
            seen.add(state)
            if state == "slip-in":
                assert r == pytest.approx(1.0 / c, rel=1e-12)
            elif state == "slip-out":
                assert r == pytest.approx(c, rel=1e-12)
            else:
                assert state == "stick" and 1.0 / c - 1e-12 <= r <= c + 1e-12
        if k < 4:  # drawn in, every eyelet slips in
            assert rep.states[0] == ("slip-in",) * 3
    assert seen == {"slip-in", "slip-out", "stick"}


def test_cli_follow_in_length_control_with_friction(followed, tmp_path, monkeypatch, capsys):
    """`stack follow --mode length --friction MU` writes the path's lengths (the first
    rows: the CLI's work kept small); given to `stack trajectory --mode length --path`
    they land on the path, the first given to `stack equilibrium --lengths` lands on the
    first point from rest."""
    drawn, res = followed
    shown = 3
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d.toml").write_text(DESIGN)
    (tmp_path / "tip.csv").write_text("x,y\n" + "".join(
        f"{x!r},{y!r}\n" for x, y in drawn.tips[:shown, :2].tolist()))
    assert main(["stack", "follow", "--design", "d.toml", "--path", "tip.csv", "--mode",
                 "length", "--grid", "6", "--friction", str(MU), "--out", "f", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["mode"] == "length" and out["success"] is True
    assert out["max_distance"] <= 1e-6 and out["friction"]["friction"] == MU
    lines = (tmp_path / "f.csv").read_text().splitlines()
    head = lines[0].split(",")
    rows = [dict(zip(head, line.split(","), strict=True)) for line in lines[1:]]
    cmds = [[float(r["command_length_left"]), float(r["command_length_right"])] for r in rows]
    assert np.allclose(cmds, res.commands[:shown], rtol=0, atol=1e-12)
    assert [r["eyelets_left"] for r in rows] == ["slip-in|slip-in|slip-in"] * shown
    (tmp_path / "cmds.csv").write_text("".join(f"{a!r},{b!r}\n" for a, b in cmds))
    assert main(["stack", "trajectory", "--design", "d.toml", "--mode", "length", "--path",
                 "cmds.csv", "--friction", str(MU), "--no-figure", "--out", "t",
                 "--json"]) == 0
    capsys.readouterr()
    replay = (tmp_path / "t.csv").read_text().splitlines()
    thead = replay[0].split(",")
    ix, iy = thead.index("x"), thead.index("y")
    tips = np.array([[float(line.split(",")[ix]), float(line.split(",")[iy])]
                     for line in replay[1:]])
    assert float(np.abs(tips - res.path[:shown]).max()) <= 1e-6
    assert main(["stack", "equilibrium", "--design", "d.toml", "--lengths", repr(cmds[0][0]),
                 repr(cmds[0][1]), "--friction", str(MU), "--json"]) == 0
    eq = json.loads(capsys.readouterr().out)
    assert math.dist(eq["tip"][:2], res.path[0]) <= 1e-6
