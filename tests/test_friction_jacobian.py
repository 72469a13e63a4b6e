"""The Jacobian of the from-rest loading map with eyelet friction (issue 12), FD-checked
where eyelets stick at the end of the loading path: the lengths they hold move with the
command (:func:`tenstack.statics.friction_jacobian.held_rates`), and the Jacobian that
holds them fixed is not the map's derivative."""

from __future__ import annotations

import numpy as np
import pytest

from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.friction_jacobian import friction_jacobian, held_rates
from tenstack.statics.inverse import FromRest, FromState, Problem

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
H = 1e-5  # the central differences' step (the event location's noise is far below)


def _fd(f: FromRest | FromState, u: np.ndarray) -> np.ndarray:
    jac = np.zeros((3, 2))
    for j in range(2):
        d = np.zeros(2)
        d[j] = H
        jac[:, j] = (f(u + d).equilibrium.tip - f(u - d).equilibrium.tip) / (2 * H)
    return jac


@pytest.mark.parametrize("mu, u, sticking", [
    (0.1, (1.535, 2.851), (("left", 2),)),  # the tip eyelet of the left cable sticks
    (0.3, (2.05, 2.361), (("left", 2), ("left", 1))),  # two, one after the other
])
def test_the_jacobian_where_eyelets_stick_at_the_end_is_the_maps(mu, u, sticking):
    problem = Problem(GOOD, "tension", cables=Cables(mu))
    f, u = FromRest(problem), np.array(u)
    eq = f(u).equilibrium
    states = eq.friction.states
    assert [("left", e) for e in range(3) if states[0][e] == "stick"] == \
        sorted(sticking, key=lambda s: s[1])
    stuck = [(ev.cable, ev.eyelet) for ev in eq.friction.events if ev.after == "stick"]
    assert tuple(stuck) == sticking
    fd = _fd(f, u)
    exact = friction_jacobian(problem, eq, u, from_rest=True)
    assert np.abs(exact - fd).max() <= 1e-6 * np.abs(fd).max()
    # the held lengths move with the command; holding them fixed misses a good part
    refs = held_rates(problem, eq, problem.command(u))
    assert refs is not None and refs.shape == (len(sticking), 2)
    assert np.abs(refs).max() > 1e-2
    fixed = friction_jacobian(problem, eq, u)  # the continuation's: the states held
    assert np.abs(fixed - fd).max() > 0.1 * np.abs(fd).max()


def test_without_a_sticking_eyelet_nothing_moves():
    problem = Problem(GOOD, "tension", cables=Cables(0.1))
    u = np.array([1.5, 0.4])
    eq = FromRest(problem)(u).equilibrium
    assert "stick" not in eq.friction.states[0] + eq.friction.states[1]
    refs = held_rates(problem, eq, problem.command(u))
    assert refs is not None and refs.shape == (0, 2)
    fd = _fd(FromRest(problem), u)
    assert np.abs(friction_jacobian(problem, eq, u, from_rest=True) - fd).max() <= \
        1e-6 * np.abs(fd).max()
    # length control's loading path pays cables out first: not the straight ramp walked
    length = Problem(GOOD, "length", cables=Cables(0.1))
    assert held_rates(length, eq, length.command(u)) is None


@pytest.mark.slow  # eight continuations through the eyelets, about a second each
def test_a_continuation_where_an_eyelet_sticks_on_the_way_is_differentiated_too():
    """The drive from an equilibrium (FromState, a follow's step) to u: the eyelet that
    sticks on the way where the cable stops sliding through it holds a length that
    moves with u."""
    problem = Problem(GOOD, "tension", cables=Cables(0.3))
    u0, u = np.array([1.0, 0.5]), np.array([2.05, 2.361])
    start = FromRest(problem)(u0).equilibrium
    f = FromState(problem, start, u0)
    eq = f(u).equilibrium
    assert eq.friction.states[0][2] == "stick"
    fd = _fd(f, u)
    exact = friction_jacobian(problem, eq, u, start=(u0, start.friction))
    assert np.abs(exact - fd).max() <= 1e-6 * np.abs(fd).max()
    assert np.abs(friction_jacobian(problem, eq, u) - fd).max() > 5e-3 * np.abs(fd).max()


@pytest.mark.slow  # five continuations through the eyelets, two seconds each
def test_a_stick_set_off_by_another_eyelets_slip_is_differentiated_too():
    """A cascade: the stick another eyelet's slip off its cone set off holds a length
    that moves with u through s*, which moves with that eyelet's cone condition
    (ds*/du = -g_u/g_s; issue 12)."""
    # the cable turned back (2, 0.5 -> 1.7, 0.9, mu = 0.1): the left tip eyelet left
    # stuck at the end stuck when the right base slipped in (with the left base and A
    # plate eyelets, located 3e-9 of the drive apart); the held-state tangent is 4e-3 off
    problem = Problem(GOOD, "tension", cables=Cables(0.1))
    u0, u = np.array([2.0, 0.5]), np.array([1.7, 0.9])
    start = FromRest(problem)(u0).equilibrium
    f = FromState(problem, start, u0)
    eq = f(u).equilibrium
    assert eq.friction.states[0][2] == "stick"
    fired = [ev for ev in eq.friction.events[len(start.friction.events):]
             if ev.label in ("left B plate slip-in->stick", "right base stick->slip-in")]
    assert len(fired) == 2 and fired[0].command == fired[1].command
    fd = _fd(f, u)
    exact = friction_jacobian(problem, eq, u, start=(u0, start.friction))
    assert np.abs(exact - fd).max() <= 1e-6 * np.abs(fd).max()
    assert np.abs(friction_jacobian(problem, eq, u) - fd).max() > 1e-3 * np.abs(fd).max()
