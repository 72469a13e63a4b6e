"""Stability with eyelet friction: Hill's criterion, and the model's (uniform) damping.

Each verdict is checked against a direct integration of the damped motion
D alpha' = -r(alpha) released from small perturbations (scipy's Radau: the
motion is stiff), at real friction equilibria.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tenstack import statics
from tenstack.model.cables import Cables
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.capstan import Eyelets, beyond, chain, material
from tenstack.statics.command import Command
from tenstack.statics.control import LengthControl, TensionControl
from tenstack.statics.eyelets import Setting, system
from tenstack.statics.friction import friction_mode
from tenstack.statics.model import evaluate, model
from tenstack.statics.solvers import State
from tenstack.statics.stability import DAMPED, STABLE, UNSTABLE, Stability, stability

S_BEND_STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
S_BEND = np.array([3.1506810921903528, 3.5506810921903527])
LATCH = Stack.regular(Segment(0.6, 0.25, 0.7, 1.0, 0.5), 3)
#: just before the first fold of the latching design's loading at mu = 0.3 (at
#: 0.1728062749): Hill's criterion already fails, the eigenvalues are still positive
NEAR_FOLD = 0.172806


def _state(stack, eq, cables, mode, u):
    m = model(stack)
    plain = State(eq.alphas.copy(), eq.tensions.copy(), eq.active,
                  evaluate(m, eq.alphas, np.zeros(2), u.load))
    return m, friction_mode(mode, stack, cables).resume(m, plain, eq.friction, u)


def _released(force, a0, D, T):
    """Where the motion D alpha' = -r(alpha) from a0 is at time T."""
    Dinv = np.linalg.inv(D)
    sol = solve_ivp(lambda _t, a: -Dinv @ force(a), (0.0, T), a0, method="Radau",
                    rtol=1e-10, atol=1e-16)
    assert sol.success
    return sol.y[:, -1]


@pytest.fixture(scope="module")
def stiff():
    """The S-bend by length control with stiff compliant cables."""
    return {ea: statics.equilibrium(S_BEND_STACK, lengths=S_BEND,
                                    cables=Cables(0.1, stiffness=ea))
            for ea in (300.0, 1000.0, 3000.0)}


def test_stiff_cables_reach_the_s_bend_and_jam_with_a_tension_growing_like_ea(stiff):
    # the inextensible cable has no consistent state there (test_friction_events);
    # as EA grows the pose converges at rate 1/EA and the tension grows like EA x
    # a stretch that converges too (differences in the ratio of 1/EA's steps: 3.5)
    eas = sorted(stiff)
    for ea in eas:
        eq = stiff[ea]
        assert eq.success and eq.stable and eq.friction.stability == STABLE, eq.reason
        assert statics.kkt_residual(S_BEND_STACK, eq) <= 1e-9
        assert eq.friction.states[1][1:] == ("stick", "stick")
    a = np.array([stiff[ea].alphas for ea in eas])
    strain = np.array([stiff[ea].friction.pieces[:, 0] / ea for ea in eas])
    want = (1 / eas[0] - 1 / eas[1]) / (1 / eas[1] - 1 / eas[2])
    for v in (a, strain):
        d = np.abs(np.diff(v, axis=0)).max(axis=1)
        assert d[0] / d[1] == pytest.approx(want, rel=0.1), d
    assert stiff[3000.0].friction.pieces.min() > 80.0  # jammed: ~EA x 0.03


def test_a_compliant_pose_is_judged_by_its_own_jacobian_and_releases_return(stiff):
    # the stiff cables' springs are in the Schur complement the test takes (with no
    # holding row left, it is not the Hessian of Pi with the tensions frozen)
    eq = stiff[1000.0]
    u = Command.of(S_BEND, np.zeros(3))
    cab = Cables(0.1, stiffness=1000.0)
    m, fs = _state(S_BEND_STACK, eq, cab, LengthControl(), u)
    assert fs.rows().shape[0] == 0
    w = np.linalg.eigvalsh(0.5 * (fs.jac + fs.jac.T))[0]
    assert eq.min_eigenvalue == pytest.approx(w, rel=1e-9) and w > 100.0
    ey = Eyelets.build(S_BEND_STACK, cab)
    refs = beyond(material(ey, fs.ev.rho, fs.pieces))
    refs[:, 0] = S_BEND
    s = Setting(ey, fs.held, fs.sign, fs.slack, refs, np.zeros(2), np.zeros(3))
    hj, he = np.nonzero(fs.held)

    def force(a):
        lam = fs.pieces.copy()  # the held pieces' tensions follow alpha (their stretch)
        for _ in range(20):
            _c, _e, r, h, _j, _g, (K, _ce) = system(m, s, a, lam, [], np.zeros(0))
            if np.abs(h).max() <= 1e-15:
                break
            lam[hj, he] -= np.linalg.solve(K[3:, 3:], h)
        return r

    assert np.abs(force(fs.a)).max() < 1e-12
    rng = np.random.default_rng(3)
    for _ in range(2):  # Hill's criterion: any damping returns
        d0 = rng.standard_normal(3) * 1e-7
        D = np.diag(rng.uniform(0.2, 5.0, 3))
        a = _released(force, fs.a + d0, D, 0.05)
        assert np.linalg.norm(a - fs.a) < 1e-3 * np.linalg.norm(d0)


@pytest.fixture(scope="module")
def near_fold():
    cab = Cables(0.3)
    u = Command.of((NEAR_FOLD, 0.0), np.zeros(3))
    eq = statics.equilibrium(LATCH, tensions=(NEAR_FOLD, 0.0), cables=cab)
    m, fs = _state(LATCH, eq, cab, TensionControl(), u)
    ey = Eyelets.build(LATCH, cab)
    act = np.array([NEAR_FOLD, 0.0])

    def force(a):
        ch = chain(ey, a, np.zeros((2, 3), bool), fs.sign, act, np.zeros((2, 3)), act <= 0)
        return evaluate(m, a, ch.tensions, np.zeros(3)).grad

    return eq, m, fs, force


def test_hill_fails_but_the_models_damping_returns_a_release(near_fold):
    eq, m, fs, force = near_fold
    assert eq.success and eq.stable and eq.friction.stability == DAMPED
    assert eq.reason == f"equilibrium {DAMPED}"
    v = stability(m, fs)
    assert not v.hill and eq.min_eigenvalue < 0 < v.min_real
    # J is the derivative of the residual (central differences)
    e = np.eye(3) * 1e-7
    fd = np.column_stack([(force(fs.a + x) - force(fs.a - x)) / 2e-7 for x in e])
    assert np.abs(fd - fs.jac).max() < 1e-7
    # uniform damping: a release decays like exp(-min Re(eig) t)
    rng = np.random.default_rng(5)
    T = 3.0 / v.min_real
    for _ in range(2):
        d0 = rng.standard_normal(3) * 1e-7
        a = _released(force, fs.a + d0, np.eye(3), T)
        ratio = np.linalg.norm(a - fs.a) / np.linalg.norm(d0)
        assert 0.2 * np.exp(-3.0) < ratio < 2.0 * np.exp(-3.0), ratio
    # ... and a damping that favours the direction of negative second-order work
    # (D^-1 = I + K x x^T) makes the same release run away: why Hill's test is not met
    S = 0.5 * (fs.jac + fs.jac.T)
    x = np.linalg.eigh(S)[1][:, 0]
    D = np.linalg.inv(np.eye(3) + 1e4 * np.outer(x, x))
    assert np.linalg.eigvals(np.linalg.solve(D, fs.jac)).real.min() < 0
    d0 = 1e-7 * x
    a = _released(force, fs.a + d0, D, 5.0)
    assert np.linalg.norm(a - fs.a) > 100 * np.linalg.norm(d0)


def test_the_labels_and_where_they_show():
    assert Stability(True, 1.0).label == STABLE
    assert Stability(True, -1.0, hill=False, min_real=2.0).label == DAMPED
    assert Stability(False, -1.0, hill=False, min_real=-2.0).label == UNSTABLE
    assert Stability(False, -1.0).label == UNSTABLE


def test_the_damped_label_in_the_json_and_the_table(near_fold, capsys):
    import json

    from tenstack.cli import main

    args = ["stack", "equilibrium", "--h1", "0.6", "--h2", "0.25", "--h3", "0.7", "--l1", "1",
            "--l2", "0.5", "--tensions", repr(NEAR_FOLD), "0", "--friction", "0.3"]
    assert main([*args, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["stable"] and d["stability"] == DAMPED
    # Hill's criterion fails (the symmetric part's smallest eigenvalue <= 0), the
    # reduced Jacobian's eigenvalues all have positive real parts
    assert d["min_eigenvalue"] <= 0 < d["min_real"]
    assert main(args) == 0
    assert "Hill's criterion not met" in capsys.readouterr().out


def test_the_damped_label_in_the_trajectory_csv(near_fold, tmp_path, capsys):
    import csv

    from tenstack.cli import main

    stem = tmp_path / "tr"
    assert main(["stack", "trajectory", "--h1", "0.6", "--h2", "0.25", "--h3", "0.7",
                 "--l1", "1", "--l2", "0.5", "--friction", "0.3", "--from", "0.1728", "0",
                 "--to", repr(NEAR_FOLD), "0", "--steps", "2", "--out", str(stem),
                 "--no-figure", "--json"]) == 0
    capsys.readouterr()
    rows = list(csv.DictReader(open(f"{stem}.csv")))
    assert [r["stability"] for r in rows] == [STABLE, DAMPED]
    assert [r["stable"] for r in rows] == ["1", "1"]


@pytest.mark.parametrize("ea, reel", [(100.0, (0.1, 0.05)), (30.0, (0.3, 0.1))])
def test_reeling_both_compliant_cables_in_from_rest_starts(ea, reel):
    # both cables go taut at once at the straight rest pose, where every cone has
    # width 0: the first step settles with the fresh cables untracked (settle)
    rest = statics.equilibrium(S_BEND_STACK, tensions=(0.0, 0.0)).lengths
    lengths = rest - np.array(reel)
    cab = Cables(0.1, stiffness=ea)
    eq = statics.equilibrium(S_BEND_STACK, lengths=lengths, cables=cab)
    assert eq.success and eq.stable, eq.reason
    assert eq.active == (0, 1) and np.all(eq.friction.pieces > 0)
    assert statics.kkt_residual(S_BEND_STACK, eq) <= 1e-9
    ey = Eyelets.build(S_BEND_STACK, cab)
    ev = evaluate(model(S_BEND_STACK), eq.alphas, eq.friction.pieces, np.zeros(3))
    assert material(ey, ev.rho, eq.friction.pieces).sum(axis=1) == pytest.approx(lengths,
                                                                                 abs=1e-12)


def test_min_real_in_the_json_bounds_and_frictionless_limit(capsys):
    """``min_real``: the smallest real part of the reduced Jacobian's eigenvalues.
    Bendixson: it lies between the extreme eigenvalues of the symmetric part (the
    smallest is ``min_eigenvalue``); with mu = 0 (compliant cables, the friction code
    path) J is symmetric and it is ``min_eigenvalue``; without friction the key is
    absent (the frictionless JSON unchanged)."""
    import json

    from tenstack.cli import main

    args = ["stack", "equilibrium", "--h1", "0.2", "--h2", "1", "--h3", "0.2", "--l1", "1",
            "--l2", "0.8", "--tensions", "2", "0.5", "--json"]
    assert main([*args, "--friction", "0.1"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["stability"] == STABLE and d["min_eigenvalue"] <= d["min_real"]
    eq = statics.equilibrium(S_BEND_STACK, tensions=(2.0, 0.5), cables=Cables(0.1))
    assert eq.friction is not None and d["min_real"] == pytest.approx(eq.friction.min_real,
                                                                      rel=1e-12)
    assert main([*args, "--friction", "0", "--cable-stiffness", "1000"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["min_real"] == pytest.approx(d["min_eigenvalue"], rel=1e-9)
    assert main(args) == 0
    assert "min_real" not in json.loads(capsys.readouterr().out)
