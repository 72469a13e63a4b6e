"""Issue 12's way back: a path through eyelets with friction loaded, unloaded and
loaded again (the three-segment head at mu = 0.1). Where the loading starts again
the follow's row 13 sits with every eyelet slipping (left in, right out) at about
(1.5734, 0.1446) N, after a step that lowered both commands; row 14 needs both raised,
the left A and B plates sticking on the way. Row 14 was followed 2.1e-4 off (and rows
15, 16 too) though the straight drive from row 13 reaches it to 1e-15: the predictor,
the last step's command change extrapolated, left the right cable slack, and where the
fit started from the row's own command its Jacobian was the held-state model (the A
plate's stick, located by the continuation a step past where its cable stops, was
taken for a cascade)."""

from __future__ import annotations

import numpy as np
import pytest

from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import trajectory
from tenstack.statics.continuation import MAX_ROUNDS
from tenstack.statics.follow import _Pace, _step, follow_path
from tenstack.statics.follow_friction import SLIP_DRIVE_ROUNDS
from tenstack.statics.friction_jacobian import friction_jacobian, held_rates
from tenstack.statics.inverse import FromRest, FromState, Problem
from tenstack.statics.model import model
from tenstack.statics.reach import REACH_RTOL
from tenstack.statics.reach_grid import reach_grid

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
CABLES = Cables(0.1)
PROBLEM = Problem(GOOD, "tension", cables=CABLES)
TOL = REACH_RTOL * model(GOOD).size
#: the follow's row 13: every eyelet slips, so the state is the loading one from rest
ROW13 = np.array([1.57341972, 0.14457568])
#: the command that reaches row 14 from it, and one 7.7e-6 short (where the fit stalled)
ROW14 = np.array([1.7804825, 0.3339299])
STALL = np.array([1.78013117, 0.33353094])


@pytest.fixture(scope="module")
def row13():
    start = FromRest(PROBLEM)(ROW13).equilibrium
    assert start.friction.states == (("slip-in",) * 3, ("slip-out",) * 3)
    return start


def _fd(f, u, h=1e-7):
    return np.column_stack([(f(u + h * e).equilibrium.tip - f(u - h * e).equilibrium.tip)
                            / (2 * h) for e in np.eye(2)])


def test_a_stick_located_a_step_past_the_stop_keeps_its_rate(row13):
    """The drive to STALL sticks the left B plate where it starts and the A plate on
    the way, located a step past where the cable stops (it still slides there at
    ~1e-5 of the scale): its held length's rate is the envelope's, and the Jacobian
    the map's (the held-state model is singular here)."""
    drive = FromState(PROBLEM, row13, ROW13)
    eq = drive(STALL).equilibrium
    start = (ROW13, row13.friction)
    order = [ev.label for ev in eq.friction.events[len(row13.friction.events):]]
    assert order == ["left B plate slip-in->stick", "left A plate slip-in->stick"]
    assert held_rates(PROBLEM, eq, PROBLEM.command(STALL), start) is not None
    fd = _fd(drive, STALL)
    exact = friction_jacobian(PROBLEM, eq, STALL, start=start)
    assert np.abs(exact - fd).max() <= 1e-5 * np.abs(fd).max()
    held = friction_jacobian(PROBLEM, eq, STALL)
    assert abs(np.linalg.det(held[:2])) < 1e-3 * abs(np.linalg.det(fd[:2]))


def test_a_step_the_path_turns_back_on_is_fitted_from_its_start(row13):
    """Row 14 from row 13 with the predictor of the step before (both commands going
    down, per unit of path length): the step reaches the point, from the row's start."""
    target = FromState(PROBLEM, row13, ROW13)(ROW14).equilibrium.tip[:2]
    grid = reach_grid(GOOD, "tension", points=6)
    pace = _Pace(np.array([-1.53, -4.54]), 1e-3 * grid.max_tension)
    step = _step(PROBLEM, grid, row13, ROW13, row13.tip[:2], target, TOL, False, pace)
    assert step.equilibrium is not None
    assert np.linalg.norm(step.equilibrium.tip[:2] - target) <= TOL
    assert np.abs(step.u - ROW14).max() < 1e-5
    # the next step's predictor goes the way this one went: up
    assert pace.rate is not None and np.all(pace.rate > 0)


@pytest.mark.slow  # seventeen rows through the eyelets
def test_the_way_back_is_followed_within_1e6():
    """Issue 12's acceptance on the way back: loading (4 rows), unloading (7), loading
    again (6); rows 14-16 were 2.1e-4, 1.9e-4 and 2.1e-3 off."""
    down = np.linspace([2.0, 0.5], [1.66, 0.4], 7)
    up = np.linspace([1.66, 0.4], [2.0, 0.5], 7)[1:]
    cmds = np.vstack([np.linspace([0.3, 0.0], [2.0, 0.5], 5)[:-1], down, up])
    drawn = trajectory(GOOD, cmds, cables=CABLES)
    assert drawn.success
    res = follow_path(GOOD, drawn.tips[:, :2], grid=reach_grid(GOOD, "tension", points=6),
                      cables=CABLES)
    assert res.success and res.max_distance <= 1e-6
    assert not [e for e in res.events if e.kind not in ("eyelet",)]
    assert np.all(res.stable) and np.all(res.feasible)


def test_the_drive_checking_a_slip_maps_answer_is_bounded(row13):
    """A drive given a round budget ends with the continuation's typed failure there:
    the check of a slip map's answer (row 10 of the way back crept for 5000 steps, 75 s,
    to fail) gives up after SLIP_DRIVE_ROUNDS."""
    out = FromState(PROBLEM, row13, ROW13, rounds=2)(ROW14)
    assert out.equilibrium is None and "took 2 steps" in out.why
    assert FromState(PROBLEM, row13, ROW13)(ROW14).equilibrium is not None
    assert 100 <= SLIP_DRIVE_ROUNDS < MAX_ROUNDS
