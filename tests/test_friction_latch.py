"""The latching design with eyelet friction: snap-through landings and a locked pose.

The design h = 0.6, 0.25, 0.7, l = 1, 0.5 at mu = 0.1, its left cable loaded in
tension control, snaps three times (C, B, then A onto C's plate); two places
used to end its hysteresis loop with a typed failure:

* the third landing (T = 0.50148): an eyelet the landing's correction moves
  against its slip sticks, and it held the length it had at the fold, which
  the cable had slid away from in the fall: Newton diverged
  (statics.friction.FrictionControl._land: it holds the landing's length);
* T = 0.668: A's plate lies on C's with two vertices and one sticking eyelet,
  no free motion left; a round-off move (3e-11) of the base eyelet's length
  made it stick too, over-constraining the stack
  (statics.return_mapping.inconsistent, ``locked``).
"""

import numpy as np
import pytest

from tenstack import statics
from tenstack.kinematics.clearance import smallest_gap
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.contacts import evaluate_constraints
from tenstack.statics.model import evaluate, model

LATCH = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3)


@pytest.fixture(scope="module")
def loading():
    # the loop's loading (0 to 1) up to T = 0.70, in rows of 0.1 (the continuation
    # takes its own steps between them: the events and snaps do not depend on the rows)
    t = np.linspace(0.0, 0.7, 8)
    return t, statics.trajectory(LATCH, np.column_stack([t, np.zeros_like(t)]),
                                 cables=Cables(0.1))


def test_the_latching_loading_lands_its_third_snap_and_passes_the_locked_pose(loading):
    t, tr = loading
    assert tr.success, tr.reason
    assert [s.step for s in tr.snaps] == [2, 3, 6]
    last = tr.snaps[-1]
    assert 0.5014 < last.command[0] < 0.5015
    assert np.abs(np.subtract(last.alphas_after, last.alphas_before)).max() > 0.1
    m = model(LATCH)
    for i in range(len(t)):
        # every pose on the path an equilibrium a real stack can take
        assert tr.stable[i] and tr.feasible[i]
        assert smallest_gap(m.checks, tr.alphas[i]) >= -1e-9
    # at T = 0.7 (past 0.668) A's plate lies on C's with two touches
    assert len(tr.constraints[-1]) == 2


def test_the_landing_is_an_equilibrium_with_consistent_eyelets(loading):
    _t, tr = loading
    i = tr.snaps[-1].step
    rep = tr.friction[i]
    ratio, phi = rep.ratio[0], rep.wrap[0]
    for e, state in enumerate(rep.states[0]):
        lo, hi = np.exp(-0.1 * phi[e]), np.exp(0.1 * phi[e])
        if state == "slip-in":
            assert ratio[e] == pytest.approx(lo, rel=1e-12)
        elif state == "stick":
            assert lo * (1 - 1e-11) <= ratio[e] <= hi * (1 + 1e-11)
    # virtual work with the piece tensions and the contact forces, recomputed
    m = model(LATCH)
    ev = evaluate(m, tr.alphas[i], rep.pieces, np.zeros(3))
    cons, mus = tr.constraints[i], np.asarray(tr.multipliers[i], float)
    assert cons and np.all(mus >= 0)
    ce = evaluate_constraints(m, cons, tr.alphas[i])
    assert np.abs(ev.grad - ce.grad.T @ mus).max() <= 1e-9
    assert np.abs(ce.g).max() <= 1e-9
