"""Reeling both compliant cables in from rest at EA = 1000 (issue 11): past the buckling.

Both cables reeled in from the straight rest pose of the three-segment stack
h = 0.2, 1, 0.2, l = 1, 0.8 (mu = 0.1, EA = 1000): the stretched cables' tensions
grow like EA x stretch, past the tension at which the straight stack buckles (without
friction, equal tensions: from T ~ 2-5 N each segment snaps to about 0.6 rad); while
the plate eyelets stick, the stuck cable pieces hold it straight, and when one leaves
its narrow cone (wrap angles ~ 5e-3) the stack snaps into an S-bend. Reeling in by
(0.075, 0.025) now lands there (the return mapping's cycle at the right cable's A- and
B-plate eyelets is resolved by changing one eyelet first: return_mapping.settle); it
ended with a typed failure at s = 0.68. The larger reel-ins of the issue, (0.1, 0.05)
and (0.3, 0.1), land too since the fall has a stick state (statics.friction_fall): an
eyelet whose cable would stop sliding during the fall sticks instead of flipping its
slip direction every step; they ended with typed failures at s = 0.36 and s = 0.77.
The first one's snap lands where it does as the fall's tolerance tightens (its
switches located within their steps).
"""

import itertools

import numpy as np
import pytest

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import friction_fall
from tenstack.statics.capstan import Eyelets, material
from tenstack.statics.command import Command
from tenstack.statics.control import LengthControl
from tenstack.statics.equilibria import state_of
from tenstack.statics.friction import friction_mode
from tenstack.statics.model import evaluate, model

STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
CABLES = Cables(0.1, stiffness=1000.0)


@pytest.mark.slow
def test_reeling_stiff_cables_in_snaps_past_the_buckling_into_a_stable_s_bend():
    eq, lengths = _reel_in((0.075, 0.025))
    assert eq.alphas[0] < -0.1 < 0.1 < eq.alphas[1]  # an S-bend
    _check_landing(eq, lengths)


@pytest.mark.slow
@pytest.mark.parametrize(("pull", "bend"), [((0.1, 0.05), 0.3), ((0.3, 0.1), 0.45)])
def test_reeling_further_in_lands_after_a_fall_with_sticking_eyelets(pull, bend):
    eq, lengths = _reel_in(pull)
    assert eq.alphas[0] < -bend < bend < eq.alphas[1]  # a deeper S-bend
    _check_landing(eq, lengths)


def _reel_in(pull):
    rest = statics.equilibrium(STACK, tensions=(0.0, 0.0)).lengths
    lengths = rest - np.array(pull)
    eq = statics.equilibrium(STACK, lengths=lengths, cables=CABLES)
    assert eq.success and eq.stable and eq.feasible, eq.reason
    assert eq.snaps  # the buckling is a snap-through
    return eq, lengths


def _check_landing(eq, lengths):
    assert statics.kkt_residual(STACK, eq) <= 1e-9
    ey = Eyelets.build(STACK, CABLES)
    ev = evaluate(model(STACK), eq.alphas, eq.friction.pieces, np.zeros(3))
    assert material(ey, ev.rho, eq.friction.pieces).sum(axis=1) == pytest.approx(lengths,
                                                                                 abs=1e-12)
    # every slipping eyelet at the capstan ratio, every sticking one inside its cone
    rep = eq.friction
    for j in (0, 1):
        ratio = rep.pieces[j] / np.concatenate([[rep.actuator[j]], rep.pieces[j, :-1]])
        for e, state in enumerate(rep.states[j]):
            bound = np.exp(0.1 * rep.wrap[j, e])
            if e == 0:
                continue  # the winch's side: the actuator tension follows from the piece
            if state == "slip-in":
                assert abs(ratio[e] * bound - 1.0) <= 1e-12
            elif state == "slip-out":
                assert abs(ratio[e] / bound - 1.0) <= 1e-12
            else:
                assert state == "stick" and 1 / bound <= ratio[e] <= bound


@pytest.mark.slow
def test_the_snap_of_the_reel_in_lands_where_it_does_as_the_falls_tolerance_tightens(
        monkeypatch):
    # the reel-in by (0.1, 0.05) snaps at s = 0.3613 (the fold); released there, its fall
    # into the S-bend sticks and slips eyelets on the way. Each switch located within its
    # step (statics.friction_fall), its landing moves by 8.4e-6 and then 9.3e-7 from the
    # fall's tolerance 1e-4 to 1e-5 to 1e-6 (the first-order path, h ~ sqrt(tol));
    # switched at the end of the step that crossed them, it moved by 6.8e-4 and 1.0e-4
    rest = statics.equilibrium(STACK, tensions=(0.0, 0.0)).lengths
    pull = np.array([0.1, 0.05])
    eq = statics.equilibrium(STACK, lengths=rest - 0.3612 * pull, cables=CABLES)
    assert eq.success and not eq.snaps
    m = model(STACK)
    past = rest - 0.3613 * pull
    mode = friction_mode(LengthControl(), STACK, CABLES)
    fs = mode.resume(m, state_of(m, eq), eq.friction, Command.of(past, np.zeros(3)))
    a0 = fs.a + 1e-3 * np.array([-0.6, 1.0, 1.0])
    ey = Eyelets.build(STACK, CABLES)
    monkeypatch.setattr(friction_fall, "MAX_STEPS", 5000)
    landings = []
    for tol in (1e-4, 1e-5, 1e-6):
        monkeypatch.setattr(friction_fall, "FLOW_TOL", tol)
        fell = friction_fall.fall_path(m, ey, fs, a0, np.zeros(2), np.zeros(3), past)
        assert fell.landed and fell.a[0] < -0.05 < 0.05 < fell.a[1]  # into the S-bend
        landings.append(fell.a)
    first, second = (float(np.abs(b - a).max()) for a, b in itertools.pairwise(landings))
    assert second <= 2e-6
    assert second <= 0.5 * first
