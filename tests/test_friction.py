"""Eyelet friction (issue 11): the capstan law, stick and slip, hysteresis, stability.

Every check goes by a route independent of the solver: wrap angles from the
world positions of the eyelets (kinematics.chain), the equilibrium from the
segment formulas of eq. (11) and the rho' of model.segment, the stability
verdict by releasing perturbations, the dissipated work per eyelet against
the actuator's work.
"""

import math

import numpy as np
import pytest

from tenstack import statics
from tenstack.analysis.energy import energy
from tenstack.kinematics.chain import world_points
from tenstack.model.cables import Cables, cables_from_table
from tenstack.model.segment import Segment, drho
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack
from tenstack.statics.capstan import Eyelets, chain
from tenstack.statics.control import TENSION
from tenstack.statics.eyelets import SLIP_IN, Setting, newton_friction
from tenstack.statics.friction import friction_mode
from tenstack.statics.hysteresis import hysteresis
from tenstack.statics.model import evaluate, model
from tenstack.statics.stability import stability

GOOD = Segment(0.2, 1.0, 0.2, 1.0, 0.8)
STACK = Stack.regular(GOOD, 3, Springs())


def _same(x, y):
    if isinstance(x, dict):
        return x.keys() == y.keys() and all(_same(x[k], y[k]) for k in x)
    if isinstance(x, (list, tuple)):
        return len(x) == len(y) and all(_same(a, b) for a, b in zip(x, y, strict=True))
    if isinstance(x, float) and math.isnan(x):
        return isinstance(y, float) and math.isnan(y)
    return x == y


def test_mu_zero_is_the_frictionless_model_bit_for_bit():
    for kw in ({"tensions": (0.5, 0.1)}, {"lengths": (3.3, 3.5)}):
        a = statics.equilibrium(STACK, **kw)
        b = statics.equilibrium(STACK, **kw, cables=Cables(0.0))
        c = statics.equilibrium(STACK, **kw, cables=Cables((0.0, 0.0, 0.0)))
        assert b.friction is None and _same(a.to_dict(), b.to_dict())
        assert _same(a.to_dict(), c.to_dict())
    up = np.linspace(0, 0.8, 40)
    cmds = np.column_stack([np.concatenate([up, up[-2::-1]]), 0.1 * np.ones(79)])
    t0 = statics.trajectory(STACK, cmds)
    t1 = statics.trajectory(STACK, cmds, cables=Cables(0.0))
    for f in ("alphas", "tips", "tensions", "lengths", "energy", "stable", "ok"):
        assert np.array_equal(getattr(t0, f), getattr(t1, f), equal_nan=True), f
    assert t1.friction == ()


def test_friction_machinery_at_mu_zero_reproduces_the_frictionless_path():
    forced = friction_mode(TENSION, STACK, Cables(0.0), force=True)
    cmds = np.column_stack([np.linspace(0, 0.8, 30), np.full(30, 0.1)])
    t0 = statics.trajectory(STACK, cmds)
    t1 = statics.trajectory(STACK, cmds, forced)
    assert t1.success and np.abs(t1.alphas - t0.alphas).max() < 1e-10
    rep = t1.friction[-1]
    assert rep is not None and np.abs(rep.pieces - cmds[-1][:, None]).max() < 1e-14


def _world_wraps(stack, alphas, entry=0.0):
    """The wrap angle at every eyelet from the world positions of a_j, d_j."""
    pts = world_points(stack, alphas)
    out = np.zeros((2, stack.n))
    for j, (a, d) in enumerate((("a1", "d1"), ("a2", "d2"))):
        sgn = 1.0 if j == 0 else -1.0  # entry tilted towards the spine (+x for the left)
        prev = np.array([sgn * math.sin(entry), math.cos(entry)])
        for i in range(stack.n):
            v = pts[i][d] - pts[i][a]
            out[j, i] = abs(math.atan2(prev[0] * v[1] - prev[1] * v[0], prev @ v))
            prev = v
    return out


@pytest.mark.parametrize(("mu", "entry", "tensions"), [
    (0.3, 0.0, (0.5, 0.0)), (0.15, 0.3, (0.6, 0.2)), ((0.4, 0.1, 0.2), -0.2, (0.2, 0.7))])
def test_slipping_eyelets_obey_the_capstan_law(mu, entry, tensions):
    eq = statics.equilibrium(STACK, tensions=tensions, cables=Cables(mu, entry))
    rep = eq.friction
    assert eq.success and eq.stable and rep is not None
    assert np.abs(rep.wrap - _world_wraps(STACK, eq.alphas, entry)).max() < 1e-12
    mus = np.array(Cables(mu).per_eyelet(3))
    for j in (j for j in (0, 1) if tensions[j] > 0):
        # ramped up from rest every eyelet slips: in (towards the actuator), or out where
        # the bend pulls the weaker cable out against its actuator
        assert set(rep.states[j]) <= {"slip-in", "slip-out"}
        s = np.array([1.0 if x == "slip-in" else -1.0 for x in rep.states[j]])
        before = np.concatenate([[tensions[j]], rep.pieces[j, :-1]])
        assert np.abs(rep.pieces[j] / before - np.exp(-s * mus * rep.wrap[j])).max() < 1e-12
    assert rep.states[int(np.argmax(tensions))] == ("slip-in",) * 3
    d = eq.to_dict()
    assert len(d["piece_tensions"]["left"]) == 3 and len(d["wrap_angles"]["right"]) == 3


def test_equilibrium_is_virtual_work_with_the_piece_tensions():
    # independent: eq. (11)'s E' per segment and rho' of model.segment (no load)
    eq = statics.equilibrium(STACK, tensions=(0.7, 0.2), cables=Cables(0.25, 0.2))
    rep = eq.friction
    springs = STACK.springs[0]
    for i, seg in enumerate(STACK.segments):
        a = float(eq.alphas[i])
        r = float(energy(seg, springs, a, order=1))
        r += sum(rep.pieces[j, i] * float(drho(*seg.params, a, loop=j + 1)) for j in (0, 1))
        assert abs(r) < 1e-10


def test_a_reversal_starts_with_a_stick_phase():
    mu, entry, top = 0.2, 0.5, 0.6
    cables = Cables(mu, entry)
    up = np.linspace(0, top, 30)
    peak = statics.equilibrium(STACK, tensions=(top, 0.0), cables=cables)
    phi0 = peak.friction.wrap[0, 0]
    # the base eyelet holds until the actuator's tension falls by e^(2 mu phi_0)
    release = top * math.exp(-2 * mu * phi0)
    down = np.linspace(top, release * 1.001, 6)[1:]
    below = np.linspace(release * 0.999, 0.5 * release, 4)
    cmds = np.column_stack([np.concatenate([up, down, below]), np.zeros(39)])
    tr = statics.trajectory(STACK, cmds, cables=cables)
    assert tr.success
    at_top = tr.alphas[29]
    assert np.abs(tr.alphas[30:35] - at_top).max() < 1e-12
    assert all(r.states[0][0] == "stick" for r in tr.friction[30:35])
    assert np.abs(tr.alphas[36] - at_top).max() > 1e-4
    assert tr.friction[36].states[0][0] == "slip-out"
    events = tr.friction[-1].events
    assert any(e.eyelet == 0 and e.before == "stick" and e.after == "slip-out" for e in events)


@pytest.mark.parametrize(("mode", "amplitude"), [("tension", 0.6), ("length", 0.3)])
def test_a_cycle_dissipates_what_the_actuator_does(mode, amplitude):
    works = []
    for mu in (0.0, 0.02, 0.1, 0.3):
        h = hysteresis(STACK, Cables(mu), mode, "left", amplitude, 81)
        assert h.success and h.snaps == 0
        assert h.dissipated.min() >= -1e-15  # every eyelet dissipates
        assert abs(h.energy_change) < 1e-10  # a closed cycle
        assert abs(h.balance) <= 1e-3 * h.actuator_work + 1e-12
        works.append(h.actuator_work)
    assert abs(works[0]) < 1e-12 and 0 < works[1] < works[2] < works[3]
    # the dissipation goes to 0 with mu (linearly)
    assert works[1] / works[2] < 0.3


def test_hysteresis_quadrature_converges():
    coarse = hysteresis(STACK, Cables(0.2), "tension", "left", 0.6, 41)
    fine = hysteresis(STACK, Cables(0.2), "tension", "left", 0.6, 161)
    assert abs(fine.balance) < 0.1 * abs(coarse.balance)
    assert fine.width_angle > 0.1


def _residual(m, ey, a, tensions):
    """r(alpha) with every eyelet slipping in (the states held), tension control."""
    n = m.n
    ch = chain(ey, a, np.zeros((2, n), bool), np.full((2, n), SLIP_IN), np.asarray(tensions),
               np.zeros((2, n)), np.asarray(tensions) <= 0)
    return evaluate(m, a, ch.tensions, np.zeros(3)).grad


def _release(m, ey, a0, tensions, damping, steps=4000, dt=0.01):
    """Integrate D alpha' = -r(alpha) from a0 (explicit Euler): the distance run."""
    a = a0.copy()
    inv = np.linalg.inv(damping)
    for _ in range(steps):
        a = a - dt * inv @ _residual(m, ey, a, tensions)
        if np.abs(a).max() > 3:
            break
    return a


def test_the_stability_verdict_agrees_with_released_perturbations():
    rng = np.random.default_rng(11)
    cables = Cables(0.3)
    eq = statics.equilibrium(STACK, tensions=(0.6, 0.0), cables=cables)
    m, ey = model(STACK), Eyelets.build(STACK, cables)
    assert eq.stable
    for _ in range(3):
        D = np.diag(rng.uniform(0.2, 5.0, 3))
        a = _release(m, ey, eq.alphas + 1e-3 * rng.standard_normal(3), (0.6, 0.0), D)
        assert np.abs(a - eq.alphas).max() < 1e-6
    # an unstable equilibrium: a frictionless saddle, continued to mu = 0.05
    snappy = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 1, Springs(free_length_ratio=0.65))
    tens = (0.35, 0.0)
    saddle = next(e for e in statics.equilibria(snappy, tensions=tens) if not e.stable)
    cab = Cables(0.05)
    ms, eys = model(snappy), Eyelets.build(snappy, cab)
    s = Setting(eys, np.zeros((2, 1), bool), np.full((2, 1), SLIP_IN), np.array([False, True]),
                np.zeros((2, 1)), np.array(tens), np.zeros(3))
    st = newton_friction(ms, s, np.asarray(saddle.alphas, float), np.zeros((2, 1)), (),
                         np.zeros(0), (), 50)
    assert not isinstance(st, statics.Failure)
    assert not stability(ms, st).stable
    a = _release(ms, eys, st.a + 1e-4, tens, np.eye(1))
    assert np.abs(a - st.a).max() > 1e-2


def test_cable_model_validation():
    assert Cables().frictionless and Cables((0.0, 0.0)).frictionless
    assert Cables(0.1).per_eyelet(3) == (0.1, 0.1, 0.1)
    with pytest.raises(ValueError, match="must be finite and"):
        Cables(-0.1)
    with pytest.raises(ValueError, match="passes 3 eyelets"):
        Cables((0.1, 0.2)).per_eyelet(3)
    with pytest.raises(ValueError, match="entry angle"):
        Cables(0.1, 2.0)
    with pytest.raises(ValueError, match=r"unknown key cables\.mu"):
        cables_from_table({"mu": 0.1})
    assert cables_from_table({"friction": [0.1, 0.2, 0.3]}).friction == (0.1, 0.2, 0.3)


@pytest.mark.parametrize("clearance", [0.0, 0.05])
def test_friction_and_contact_work_together(clearance):
    # the unit design ends on its stops (d1 on a1) when pulled hard
    stack = Stack.regular(Segment(1, 1, 1, 1, 1), 3, clearance=clearance)
    for mu in (0.1, 0.3):
        eq = statics.equilibrium(stack, tensions=(0.5, 0.0), cables=Cables(mu))
        assert eq.success and eq.stable and eq.feasible
        assert eq.contacts and all(c.force > 0 for c in eq.contacts)
        assert statics.kkt_residual(stack, eq) <= 1e-9
        assert np.abs(eq.alphas).max() <= model(stack).stops.max() + 1e-12
        rep = eq.friction
        s = np.array([1.0 if x == "slip-in" else -1.0 for x in rep.states[0]])
        before = np.concatenate([[0.5], rep.pieces[0, :-1]])
        ok = np.isin(rep.states[0], ("slip-in", "slip-out"))
        assert np.abs((rep.pieces[0] / before - np.exp(-s * mu * rep.wrap[0]))[ok]).max() \
            < 1e-12


def test_frictionless_potential_keeps_its_summation_order():
    # the kernel with piece tensions must leave the frictionless Pi's bits alone: the
    # golden outputs print Pi to the last digit
    m = model(STACK)
    a, tau, load = np.array([0.3, -0.2, 0.5]), np.array([0.6, 0.2]), np.array([0.0, -0.1, 0.05])
    ev = evaluate(m, a, tau, load)
    x, y, th = ev.tip
    assert ev.pi == (ev.energy + tau[0] * ev.lengths[0] + tau[1] * ev.lengths[1]
                     - load[0] * x - load[1] * y - load[2] * th)
