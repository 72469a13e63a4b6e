"""The fall after a fold with friction follows the motion under the model's damping.

The stability label "stable under the model's damping" and the fall past a fold
rest on one model: uniform viscous damping of the joint angles, c alpha' = -r
(docs/assumptions.md). The latching design at mu = 0.3 folds at T = 0.1728063;
released past it (T = 0.18) from the fold's pose kicked along its soft mode, the
fall (statics.friction_fall) lands where that motion, integrated independently
(Radau, to 1e-9), does: on C's stop, A and B where the force balances.
"""

import itertools

import numpy as np
from scipy.integrate import solve_ivp

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics import friction_fall
from tenstack.statics.capstan import Eyelets, chain
from tenstack.statics.command import Command
from tenstack.statics.control import LengthControl, TensionControl
from tenstack.statics.equilibria import state_of
from tenstack.statics.friction import friction_mode
from tenstack.statics.friction_fall import fall_path
from tenstack.statics.model import evaluate, model
from tenstack.statics.stability import softest_mode

LATCH = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3)
NEAR_FOLD = 0.172806


def test_the_fall_lands_where_the_uniformly_damped_motion_does():
    cab = Cables(0.3)
    eq = statics.equilibrium(LATCH, tensions=(NEAR_FOLD, 0.0), cables=cab)
    assert eq.success and eq.friction is not None
    m = model(LATCH)
    mode = friction_mode(TensionControl(), LATCH, cab)
    u = Command.of((NEAR_FOLD, 0.0), np.zeros(3))
    fs = mode.resume(m, state_of(m, eq), eq.friction, u)  # type: ignore[attr-defined]
    ey = Eyelets.build(LATCH, cab)
    past = np.array([0.18, 0.0])  # the branch has folded: no equilibrium near the pose
    a0 = fs.a + 1e-3 * softest_mode(fs)
    landed, sign, stops, free, _ = fall_path(m, ey, fs, a0, past, np.zeros(3))
    assert free and [s.segment for s in stops] == [2]
    assert np.all(sign[0] == fs.sign[0])  # the loaded cable slid in all the way

    def force(a):  # r(alpha), the left cable slipping in at every eyelet (the right slack)
        ch = chain(ey, a, np.zeros((2, 3), bool), fs.sign, past, np.zeros((2, 3)),
                   past <= 0)
        return evaluate(m, a, ch.tensions, np.zeros(3)).grad

    stop = m.stops[2]

    def hit(_t, a):
        return stop - a[2]

    hit.terminal = True  # type: ignore[attr-defined]
    first = solve_ivp(lambda _t, a: -force(a), (0.0, 1e3), a0, method="Radau",
                      rtol=1e-9, atol=1e-12, events=hit)
    assert first.status == 1  # C reaches its stop, and stays: the force presses it on
    ab = first.y[:2, -1]
    assert force(np.array([*ab, stop]))[2] < 0
    rest = solve_ivp(lambda _t, x: -force(np.array([*x, stop]))[:2], (0.0, 200.0), ab,
                     method="Radau", rtol=1e-9, atol=1e-12)
    want = np.array([*rest.y[:, -1], stop])
    assert np.abs(force(want)[:2]).max() < 1e-8
    assert np.abs(landed - want).max() < 1e-7
    assert np.abs(landed - fs.a).max() > 0.25  # a snap, not a creep


STIFF = Cables(0.1, stiffness=1000.0)
S_BEND = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
JAM = np.array([3.1506810921903528, 3.5506810921903527])


def _jammed():
    # the S-bend of compliant cables (EA = 1000) jams with the right cable's plate
    # eyelets sticking (test_friction_stability)
    eq = statics.equilibrium(S_BEND, lengths=JAM, cables=STIFF)
    assert eq.success and eq.stable and eq.friction.states[1][1:] == ("stick", "stick")
    m = model(S_BEND)
    mode = friction_mode(LengthControl(), S_BEND, STIFF)
    fs = mode.resume(m, state_of(m, eq), eq.friction, Command.of(JAM, np.zeros(3)))  # type: ignore[attr-defined]
    return m, Eyelets.build(S_BEND, STIFF), fs


def test_released_near_a_jammed_equilibrium_the_fall_sticks_and_lands_by_it():
    # released 1e-5 off it (the stuck ratios still inside their cones), the fall holds
    # the right cable's plate eyelets (its stick state) and lands within the kick, the
    # left cable's tip eyelet, driven back through it, sticking too. Without a stick
    # state every eyelet slipped, its direction flipping every step: the fall did not
    # settle in its 400 steps and stopped 8e-3 rad away
    m, ey, fs = _jammed()
    kick = 1e-5
    fell = fall_path(m, ey, fs, fs.a + kick * np.array([1.0, -1.0, 1.0]), np.zeros(2),
                     np.zeros(3), JAM)
    assert fell.landed and fell.state is not None
    assert np.abs(fell.a - fs.a).max() <= 0.5 * kick
    assert np.all(fell.state.held[1])  # the winch and both plate eyelets
    assert np.abs(fell.state.ev.grad).max() <= 1e-9


def test_a_fall_with_sticking_eyelets_lands_where_it_does_as_its_tolerance_tightens(
        monkeypatch):
    # released 1e-2 off the jam, the eyelets stick and slip on the way (10 switches);
    # each switch is located within its step (friction_fall._locate), so the landing
    # converges with the path's tolerance at the integrator's order (first order in
    # the time step, h ~ sqrt(tol): the change shrinks ~3x per decade; measured 7.4e-5,
    # 1.5e-5, 4.2e-6 from 1e-3 to 1e-6). Switched at the end of the step that crossed
    # them, as they were, the landing moved by 9.0e-4 from 1e-4 to 1e-5 and by 1.6e-4
    # from 1e-5 to 1e-6
    m, ey, fs = _jammed()
    a0 = fs.a + 1e-2 * np.array([1.0, -1.0, 1.0])
    monkeypatch.setattr(friction_fall, "MAX_STEPS", 5000)
    landings = []
    for tol in (1e-4, 1e-5, 1e-6):
        monkeypatch.setattr(friction_fall, "FLOW_TOL", tol)
        fell = fall_path(m, ey, fs, a0, np.zeros(2), np.zeros(3), JAM)
        assert fell.landed
        landings.append(fell.a)
    first, second = (float(np.abs(b - a).max()) for a, b in itertools.pairwise(landings))
    assert second <= 1e-5
    assert second <= 0.5 * first
