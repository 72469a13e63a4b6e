"""Tests that kill loads.py and solvers.py mutants the other tests let live
(``tools/mutation.sh statics``).

Each states a property of the tip compliance (its exactly singular case, its
failure), the critical load or length control's fallback descent (SLSQP)
that a mutant breaks.
"""

from __future__ import annotations

import numpy as np
import pytest

from tenstack import statics
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.model import evaluate, model

GOOD = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)


def test_compliance_where_nothing_is_stiff_is_exactly_singular():
    """Springs of zero stiffness, no tension, no load: Pi = 0 at every pose, so every
    pose is an equilibrium and its Hessian is exactly zero. No load increment has a
    unique response: the compliance is infinite, the stiffness zero."""
    limp = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 2, Springs(0.0, 0.0))
    a = np.array([0.3, -0.2])
    pi, grad, hess = statics.potential(limp, a, (0.0, 0.0))
    assert pi == 0.0 and not grad.any() and not hess.any()
    eq = statics.Equilibrium(
        alphas=a, tensions=np.zeros(2), lengths=np.zeros(2), tip=np.zeros(3), energy=0.0,
        potential=0.0, stable=False, success=True, reason="", mode="tension",
        tip_force=(0.0, 0.0), tip_moment=0.0)
    comp = statics.compliance(limp, eq)
    assert comp.success is False and comp.rank == 0
    assert comp.reason == "singular Hessian: the equilibrium is critical"
    assert comp.compliance.shape == comp.stiffness.shape == (3, 3)
    assert np.isposinf(comp.compliance).all() and not comp.stiffness.any()


def test_compliance_of_no_equilibrium_is_a_typed_failure():
    eq = statics.equilibrium(GOOD, lengths=(0.5, 0.5))
    comp = statics.compliance(GOOD, eq)
    assert comp.success is False and comp.rank == 0 and comp.reason == "no equilibrium"


def test_minimise_length_says_when_the_lengths_need_a_joint_past_pi():
    """Shortening the left cable by 2 and paying out the right one: SLSQP ends at the
    joint limit, outside the joint range, with no incompatibility of the cable
    constraints: the lengths cannot be reached with every |alpha| <= pi (the real
    SLSQP run behind tests/test_mutation_kills_statics.py's exit-by-exit test)."""
    from tenstack.statics.failures import Failure, Reason
    from tenstack.statics.solvers import minimise_length

    m = model(GOOD)
    zero3 = np.zeros(3)
    home = evaluate(m, zero3, np.zeros(2), zero3).lengths
    r = minimise_length(m, zero3, home + np.array([-2.0, 0.5]), zero3)
    assert isinstance(r, Failure) and r.reason is Reason.UNREACHABLE
    # ... in SLSQP's own words for why it stopped there (it took the limit for a minimum)
    assert r.message == ("the commanded lengths cannot be reached with every |alpha| <= pi "
                         "(Optimization terminated successfully)")


def test_critical_load_reads_its_direction_as_numbers_whatever_their_shape():
    # two numbers are a force, in any shape (a column of a table, say)
    flat = statics.critical_load(GOOD, tensions=(0.3, 0.1), direction=(0.0, -1.0))
    column = statics.critical_load(GOOD, tensions=(0.3, 0.1), direction=[[0.0], [-1.0]])
    assert flat.success and column.success
    assert column.direction == flat.direction == (0.0, -1.0, 0.0)
    assert column.load == flat.load
    # ... and what is not a number is a ValueError (one line at the command line)
    with pytest.raises(ValueError):
        statics.critical_load(GOOD, tensions=(0.3, 0.1), direction=("down", 1.0))


def test_critical_load_is_the_same_whatever_the_ramp_and_the_step_past_it_is_an_equilibrium():
    ref = statics.critical_load(GOOD, tensions=(0.3, 0.0))
    short = statics.critical_load(GOOD, tensions=(0.3, 0.0), max_load=1.0)
    assert ref.success and short.success
    # each located to rtol x its max_load (the default: 100 k x size) below the same fold
    lmax = 100.0 * model(GOOD).stiffness * model(GOOD).size
    assert abs(short.load - ref.load) <= 1e-12 * (lmax + 1.0)
    # 4 rtol past the fold (4e-12 N on this ramp) the release may find no equilibrium
    # yet: then there is none to report, never a failed one
    for crit in (ref, short):
        assert crit.after is None or (crit.after.success and crit.after.tip_force[1] < 0)



def test_kkt_guess_is_exact_at_a_solution_and_takes_cables_near_their_commands():
    """Length control's descent hands SLSQP's answer to the active-set Newton with the
    cables near their commands taken as taut and their least-squares tensions: at a
    solution that guess is the solution's own (the first cable taut with the solved
    tension, the other slack); a cable counts as taut within 1e-7 of the design's size
    of its command, not beyond."""
    from tenstack.statics.solvers import TAUT_RTOL, State, kkt_guess, minimise_length

    latch = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3,
                          springs=Springs(free_length_ratio=0.8))
    m, zero3 = model(latch), np.zeros(3)
    home = evaluate(m, zero3, np.zeros(2), zero3).lengths
    cmd = home + np.array([-0.3, 1.0])
    r = minimise_length(m, np.array([-0.5, 0.5, 1.0]), cmd, zero3)
    assert isinstance(r, State) and r.active == (0,) and r.lam[0] > 0.1
    act, lam = kkt_guess(m, r.a, cmd, zero3)
    assert act == (0,) and lam[1] == 0.0
    assert lam[0] == pytest.approx(r.lam[0], rel=1e-9)
    assert m.size > 5                                   # so 1e-7 * size is not 1e-7 / size
    for off, taut in ((0.5, True), (1.5, False)):
        moved = cmd + np.array([off * TAUT_RTOL * m.size, 0.0])
        assert kkt_guess(m, r.a, moved, zero3)[0] == ((0,) if taut else ())
    both = evaluate(m, r.a, np.zeros(2), zero3).lengths  # both cables at their lengths
    assert kkt_guess(m, r.a, both, zero3)[0] == (0, 1)


def test_the_pose_past_a_critical_load_near_max_load_is_at_max_load():
    """The pose after the loss of stability is taken STEP_PAST tolerances beyond it, but
    never beyond max_load: here the critical load lies 2e-6 (relative) below max_load,
    closer than the 4e-6 step past it at rtol = 1e-6."""
    ref = statics.critical_load(GOOD, tensions=(0.3, 0.0))     # to 1e-12 x its max_load
    top = ref.load / (1 - 2e-6)
    near = statics.critical_load(GOOD, tensions=(0.3, 0.0), max_load=top, rtol=1e-6)
    assert near.success and near.after is not None
    assert near.load == pytest.approx(ref.load, rel=1e-6)
    assert near.after.tip_force == (0.0, -top)
