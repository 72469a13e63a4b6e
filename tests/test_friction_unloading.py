"""Unloading both cables from a loading equilibrium with friction (issue 11).

The three-segment stack h = 0.2, 1, 0.2, l = 1, 0.8 at mu = 0.1, loaded to
(2, 0.5) N, both tensions then lowered towards (1.66, 0.4): every eyelet slid
against its slip with the states held, the return mapping stuck the left
cable's base eyelet first, and the nearly locked stack that left (both base
eyelets sticking, the two cables' length gradients parallel to 1 - 8e-8) crept
by steps of 1e-7 of the command until the continuation's bound stopped it. The
rate problem (:mod:`tenstack.statics.friction_rates`) picks the right cable's
base eyelet instead, and the path completes.
"""

import numpy as np

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.command import Command
from tenstack.statics.continuation import Tracker, path_from_rest, rest_pose
from tenstack.statics.control import TENSION
from tenstack.statics.friction import friction_mode
from tenstack.statics.friction_rates import consistent, rate_states
from tenstack.statics.model import model

STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
MU = 0.1
CABLES = Cables(MU)


def _unload(rows: int) -> statics.Trajectory:
    eq = statics.equilibrium(STACK, tensions=(2.0, 0.5), cables=CABLES)
    assert eq.success
    cmds = np.column_stack([np.linspace(2.0, 1.66, rows), np.linspace(0.5, 0.4, rows)])
    return statics.trajectory(STACK, cmds, "tension", start=eq, cables=CABLES)


def test_unloading_both_cables_completes_every_row_stable_and_feasible():
    tr = _unload(3)
    assert tr.success, tr.reason
    assert np.all(tr.ok) and np.all(tr.stable) and np.all(tr.feasible)
    for rep in tr.friction:
        assert rep is not None
        for j in (0, 1):
            before = np.concatenate([[rep.actuator[j]], rep.pieces[j, :-1]])
            ratio = rep.pieces[j] / before
            for e, state in enumerate(rep.states[j]):
                bound = np.exp(MU * rep.wrap[j, e])
                if state == "slip-in":  # the higher tension on the actuator's side
                    assert abs(ratio[e] * bound - 1.0) <= 1e-12
                elif state == "slip-out":
                    assert abs(ratio[e] / bound - 1.0) <= 1e-12
                else:  # sticking: inside the friction cone
                    assert state == "stick" and 1 / bound <= ratio[e] <= bound
    # the end does not depend on how the path is sampled
    fine = _unload(21)
    assert fine.success and np.all(fine.stable)
    assert float(np.abs(fine.alphas[-1] - tr.alphas[-1]).max()) < 1e-9
    assert fine.friction[-1].states == tr.friction[-1].states


def test_the_rate_problem_sticks_the_right_base_eyelet_not_the_left():
    m = model(STACK)
    mode = friction_mode(TENSION, STACK, CABLES)
    u = Command(np.array([2.0, 0.5]), np.zeros(2), 0.0)
    rest = rest_pose(mode, m, u)
    assert not isinstance(rest, statics.Failure)
    st = Tracker(m, mode).along(mode.initial_state(rest), path_from_rest(mode, rest, u)).state
    down = Command(np.array([-0.34, -0.1]), np.zeros(2), 0.0)
    ey = mode.ey  # type: ignore[attr-defined]
    # held in their loading states, the eyelets cannot go on slipping
    assert not consistent(st, ey, down, False)
    turned = rate_states(m, ey, st, down, False)
    assert turned is not None
    assert turned.held.tolist() == [[False] * 3, [True, False, False]]
    assert consistent(turned, ey, down, False, stuck=((1, 0, -1),))
    # loading on, the loading states stay
    assert rate_states(m, ey, st, Command(np.array([0.4, 0.1]), np.zeros(2), 0.0),
                       False) is None
