"""Follow the tips of an unloading ramp through eyelets with friction (issue 12): a path
reachable by construction. Unloading both cables of the three-segment head at mu = 0.1
from its loading equilibrium at (2, 0.5) N sticks the right cable's base eyelet first
(a dead band: a range of its tension gives the same tip), then its slip-in sets off the
left base's stick (a cascade), and the fit must keep to that order of events."""

from __future__ import annotations

import numpy as np
import pytest

from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import trajectory
from tenstack.statics.follow import follow_path
from tenstack.statics.follow_friction import centre_band, slip_fit
from tenstack.statics.friction_band import band, dead_bands
from tenstack.statics.inverse import Fit, FromRest, FromState, Problem, Target, solve_commands
from tenstack.statics.model import model
from tenstack.statics.reach import REACH_RTOL
from tenstack.statics.reach_grid import reach_grid

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
CABLES = Cables(0.1)
PROBLEM = Problem(GOOD, "tension", cables=CABLES)
RAMP = np.column_stack([np.linspace(2.0, 1.66, 7), np.linspace(0.5, 0.4, 7)])
TOL = REACH_RTOL * model(GOOD).size


@pytest.fixture(scope="module")
def ramp():
    """The loading equilibrium at (2, 0.5) and the unloading ramp's tips from it."""
    start = FromRest(PROBLEM)(RAMP[0]).equilibrium
    drawn = trajectory(GOOD, RAMP, "tension", start=start, cables=CABLES)
    assert drawn.success
    return start, drawn.tips[:, :2]


def test_a_stuck_base_is_a_dead_band_and_the_step_keeps_its_centre(ramp):
    start, tips = ramp
    drive = FromState(PROBLEM, start, RAMP[0])
    end = drive(RAMP[1]).equilibrium
    assert end.friction.states[1][0] == "stick"  # the right base, from the drive's start
    assert dead_bands(PROBLEM, end, RAMP[1], (RAMP[0], start.friction)) == [1]
    low, high = band(end.friction, 0.1, 1)
    assert low < RAMP[1][1] < high
    width = high - low

    def tip(u1: float) -> np.ndarray:
        return drive(np.array([RAMP[1][0], u1])).equilibrium.tip

    for inside in (low + 0.05 * width, high - 0.05 * width):
        assert np.abs(tip(inside) - end.tip).max() <= 1e-12
    assert np.abs(tip(low - 0.05 * width) - end.tip).max() > 1e-6  # it slips out
    # a fit that lands near the band's edge (as the slip map's answer) is moved to its
    # centre, the tip kept
    edge = np.array([RAMP[1][0], low + 0.01 * width])
    at_edge = drive(edge).equilibrium
    r = Target(tuple(tips[1]), 1.0).residual(at_edge.tip)
    fit = Fit(edge, at_edge, r, float(np.linalg.norm(r)), 1)
    assert fit.error <= TOL
    moved = centre_band(PROBLEM, start, RAMP[0], fit, Target(tuple(tips[1]), 1.0),
                        (0.0, 0.0), (10.0, 10.0), TOL)
    assert moved.u[0] == edge[0] and moved.u[1] == pytest.approx(0.5 * (low + high), 1e-12)
    assert moved.error <= TOL


def test_the_fit_keeps_to_its_branch_and_crosses_the_dead_band(ramp):
    """From the centred row 1 the predictor's drive keeps the right base stuck (its own
    branch reaches no nearer than 6.5e-7); the ramp's branch (the right base slips in, the
    left base sticks with it) reaches the target."""
    start, tips = ramp
    end1 = FromState(PROBLEM, start, RAMP[0])(RAMP[1]).equilibrium
    low, high = band(end1.friction, 0.1, 1)
    u1 = np.array([RAMP[1][0], 0.5 * (low + high)])
    row1 = FromState(PROBLEM, start, RAMP[0])(u1).equilibrium
    rate = (u1 - RAMP[0]) / np.linalg.norm(tips[1] - tips[0])
    predictor = u1 + rate * np.linalg.norm(tips[2] - tips[1])  # as the follow's step
    drive, target = FromState(PROBLEM, row1, u1), Target(tuple(tips[2]), 1.0)
    own = solve_commands(PROBLEM, drive, target, predictor, (0.0, 0.0), (10.0, 10.0),
                         iterations=20, evaluations=30, release=False)
    assert 1e-7 < own.error
    fit = solve_commands(PROBLEM, drive, target, predictor, (0.0, 0.0), (10.0, 10.0),
                         iterations=20, evaluations=30)
    assert fit.error <= TOL
    known = len(row1.friction.events)
    order = [ev.label for ev in fit.equilibrium.friction.events[known:]]
    assert order == ["left base slip-in->stick", "right base stick->slip-in"]


def test_a_point_repeated_where_the_cable_sticks_keeps_its_command(ramp):
    """Row 1's start sits on its own tip inside the dead band: the fit keeps the command
    (a slip map would move the right cable to the band's far edge for no tip motion, and
    the next step's predictor divide that change by a tip move of ~1e-13)."""
    start, _ = ramp
    row1 = FromState(PROBLEM, start, RAMP[0])(RAMP[1]).equilibrium
    assert row1.friction.states[1][0] == "stick"
    fit = slip_fit(PROBLEM, row1, RAMP[1], Target(tuple(row1.tip[:2]), 1.0), (0.0, 0.0),
                   (10.0, 10.0), TOL)
    assert fit is not None and fit.evaluations == 0 and fit.equilibrium is row1
    assert np.array_equal(fit.u, RAMP[1]) and fit.error == 0.0


@pytest.mark.slow  # the reach from rest and two steps through the eyelets
def test_the_unloading_path_is_followed_within_1e6(ramp):
    """Issue 12's acceptance: follow keeps the tip within 1e-6 of a reachable path (here
    its first three rows: the dead band, the cascade and the branch; row 2 was 1.9e-5 off,
    and every row after it further; all seven are followed to 1e-12, too slow for CI)."""
    _, tips = ramp
    res = follow_path(GOOD, tips[:3], grid=reach_grid(GOOD, "tension", points=6),
                      cables=CABLES)
    assert res.success and res.max_distance <= 1e-6
    assert not [e for e in res.events if e.kind != "eyelet"]
    assert res.friction[1].states[1][0] == "stick" and res.friction[2].states[0][0] == "stick"
    assert np.all(res.stable) and np.all(res.feasible)
