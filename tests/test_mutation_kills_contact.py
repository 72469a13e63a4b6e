"""Tests that kill statics/contact_newton.py mutants (``tools/mutation.sh statics``): the
contact Newton on its own, from starts off its solution, where the solvers before it
(SLSQP, the KKT guess) hand it an answer it needs not move (issue 14, "tests that catch
what they claim")."""

from __future__ import annotations

import numpy as np
import pytest

from tenstack import statics
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.contact_newton import newton_contact, solve_contact
from tenstack.statics.contacts import Stop
from tenstack.statics.failures import Failure, Reason
from tenstack.statics.model import model
from tenstack.statics.solvers import State

GOOD = (0.2, 1.0, 0.2, 1.0, 0.8)
LATCH = (0.6, 0.25, 0.7, 1.0, 0.5)
NONE = np.zeros(0)


def _stack(dims: tuple[float, ...], scale: float = 1.0) -> Stack:
    return Stack.regular(Segment(*(scale * d for d in dims)), 3)


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_length_newton_from_off_its_solution_finds_the_pose_and_the_taut_tension(scale):
    """Length control, the left cable taut and the right slack: started 0.02 rad off
    the pose with both tensions wrong (the slack one 0.9), Newton lands on the pose,
    the taut cable's tension and exactly zero in the slack one. Lengths, tensions and
    energies scale with the design (x1000: the lengths' tolerance must scale too)."""
    stack = _stack(GOOD, scale)
    lengths = (3.0 * scale, 5.0 * scale)
    eq = statics.equilibrium(stack, lengths=lengths)
    assert eq.success and eq.tensions[1] == 0.0 and eq.tensions[0] > 0
    res = newton_contact(model(stack), eq.alphas + 0.02, np.array([0.7, 0.9]) * scale, (0,),
                         np.array(lengths), np.zeros(3), (), NONE, True)
    assert isinstance(res, State)
    assert np.abs(res.a - eq.alphas).max() <= 1e-12
    assert res.lam[0] == pytest.approx(eq.tensions[0], rel=1e-12) and res.lam[1] == 0.0
    assert res.active == (0,) and res.contacts == ()


def test_newton_out_of_iterations_says_so():
    stack = _stack(GOOD)
    eq = statics.equilibrium(stack, lengths=(3.0, 5.0))
    res = newton_contact(model(stack), eq.alphas + 0.02, np.array([0.7, 0.0]), (0,),
                         np.array([3.0, 5.0]), np.zeros(3), (), NONE, True, maxit=1)
    assert isinstance(res, Failure)
    assert res.reason is Reason.NOT_CONVERGED and res.message == "Newton did not converge"


def test_a_start_past_a_stop_is_put_on_it_and_the_stop_held():
    """Segment C started 0.06 rad past its stop (a cable piece of zero length there:
    rho is not differentiable beyond it): Newton starts on the stop, holds it as a
    contact and solves for its force (negative here: the free equilibrium, 0.948 rad,
    lies inside; solve_contact drops such a contact)."""
    stack = _stack(LATCH)
    m = model(stack)
    past = np.array([0.18, 0.43, m.stops[2] + 0.06])
    res = newton_contact(m, past, np.array([0.18, 0.0]), (), np.array([0.18, 0.0]),
                         np.zeros(3), (), NONE, False)
    assert isinstance(res, State)
    assert res.contacts == (Stop(2, 1),) and res.a[2] == m.stops[2] and res.mu[0] < 0
    free = statics.equilibrium(stack, tensions=(0.18, 0.0))
    assert free.contacts == () and free.alphas[2] < m.stops[2] - 0.04
    # the two free angles balance with C held there
    assert np.abs(res.ev.grad[:2]).max() <= 1e-12


@pytest.mark.parametrize("scale", [1.0, 1000.0])
def test_a_contact_equilibrium_is_scale_free(scale):
    """The latching head pulled to (1, 0) rests with its C plate on the base: scaled
    x1000 (tensions x1000) the pose is the same and the contact force x1000, so the
    tolerances that take the contact forces into account scale with the design."""
    ref = statics.equilibrium(_stack(LATCH), tensions=(1.0, 0.0))
    assert ref.success and len(ref.contacts) == 1
    stack = _stack(LATCH, scale)
    m = model(stack)
    eq = statics.equilibrium(stack, tensions=(scale, 0.0))
    assert eq.success and np.abs(eq.alphas - ref.alphas).max() <= 1e-9
    assert eq.contacts[0].force == pytest.approx(scale * ref.contacts[0].force, rel=1e-9)
    # solve_contact from 0.01 rad off, the contact given, finds it again
    cmd = np.array([scale, 0.0])
    first = solve_contact(m, eq.alphas, eq.alphas, cmd, (), cmd, np.zeros(3), (), NONE,
                          False)
    assert isinstance(first, State) and len(first.contacts) == 1
    res = solve_contact(m, eq.alphas + 0.01, eq.alphas, cmd, (), cmd, np.zeros(3),
                        first.contacts, first.mu * 0.5, False)
    assert isinstance(res, State) and np.abs(res.a - eq.alphas).max() <= 1e-12
