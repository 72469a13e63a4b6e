"""A compliant cable (axial stiffness EA): determinate tensions where an inextensible one jams."""

import numpy as np
import pytest

from tenstack import statics
from tenstack.model.cables import Cables, cables_from_table
from tenstack.model.segment import Segment
from tenstack.model.stack import Stack
from tenstack.statics.capstan import Eyelets, material
from tenstack.statics.eyelets import Setting, system
from tenstack.statics.hysteresis import cycle_commands
from tenstack.statics.model import evaluate, model

STACK = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 3)
#: the S-bend where the right cable goes taut (test_friction_events)
S_BEND = np.array([3.1506810921903528, 3.5506810921903527])


def test_the_newton_matrix_of_a_compliant_cable_is_the_derivative_of_its_system():
    # sticking and slipping eyelets mixed on both cables, by central differences
    m = model(STACK)
    ey = Eyelets.build(STACK, Cables(0.3, stiffness=5.0))
    held = np.array([[True, False, True], [True, True, False]])
    s = Setting(ey, held, np.array([[1, -1, 1], [-1, 1, 1]]), np.zeros(2, bool),
                np.zeros((2, 3)), np.array([0.7, 0.0]), np.zeros(3))
    lam = np.array([[1.3, 0.0, 0.8], [0.9, 0.6, 0.0]])
    hj, he = np.nonzero(held)

    def f(x):
        b = lam.copy()
        b[hj, he] = x[3:]
        _ch, _ev, r, h, _jac, _G, (K, _ce) = system(m, s, x[:3], b, [], np.zeros(0))
        return np.concatenate([r, h]), K

    x0 = np.concatenate([[0.2, -0.3, 0.4], lam[hj, he]])
    K = f(x0)[1]
    eye = np.eye(len(x0)) * 1e-6
    fd = np.column_stack([(f(x0 + e)[0] - f(x0 - e)[0]) / 2e-6 for e in eye])
    assert np.abs(K - fd).max() < 1e-8
    assert np.abs(K[3:, 3:]).max() > 1e-3  # the compliance block is there


def test_inextensible_is_the_default():
    # (the inextensible S-bend stays a typed failure: test_friction_events)
    assert Cables().stiffness is None and cables_from_table({"friction": 0.1}).stiffness is None
    assert Eyelets.build(STACK, Cables(0.1)).compliance == 0.0
    assert "stiffness" not in Cables(0.1).to_table()
    assert cables_from_table(Cables(0.1, stiffness=7.0).to_table()) == Cables(0.1, stiffness=7.0)


def test_a_compliant_cable_reaches_the_s_bend_and_holds_its_unstretched_lengths():
    ea = 100.0
    eq = statics.equilibrium(STACK, lengths=S_BEND, cables=Cables(0.1, stiffness=ea))
    assert eq.success and eq.stable, eq.reason
    rep = eq.friction
    assert "stick" in rep.states[1]
    # the winches hold the unstretched lengths: sum rho_k / (1 + T_k/EA) = L
    ey = Eyelets.build(STACK, Cables(0.1, stiffness=ea))
    ev = evaluate(model(STACK), eq.alphas, rep.pieces, np.zeros(3))
    assert material(ey, ev.rho, rep.pieces).sum(axis=1) == pytest.approx(S_BEND, abs=1e-12)
    assert np.all(ev.lengths > S_BEND)  # stretched
    for j in (0, 1):
        for e, state in enumerate(rep.states[j]):
            lo, hi = np.exp(-0.1 * rep.wrap[j, e]), np.exp(0.1 * rep.wrap[j, e])
            r = rep.ratio[j, e]
            if state == "slip-in":
                assert r == pytest.approx(lo, rel=1e-12)
            elif state == "slip-out":
                assert r == pytest.approx(hi, rel=1e-12)
            else:
                assert lo * (1 - 1e-11) <= r <= hi * (1 + 1e-11)
    assert statics.kkt_residual(STACK, eq) <= 1e-9


def test_a_compliant_path_from_rest_through_the_s_bend_and_back_slips_sticks_and_reverses():
    rest = statics.equilibrium(STACK, tensions=(0.0, 0.0)).lengths
    s = np.concatenate([np.linspace(0.0, 1.0, 6), [0.85, 0.7]])[:, None]
    tr = statics.trajectory(STACK, rest + s * (S_BEND - rest), "length",
                            cables=Cables(0.1, stiffness=100.0))
    assert tr.success and np.all(tr.stable), tr.reason
    states = [tr.friction[i].states for i in range(len(s))]
    assert any("stick" in st[1] for st in states[:6])           # sticks on the way in
    assert states[5][0] == ("slip-in",) * 3 and "slip-out" in states[-1][0]  # reversal
    # the reversal starts sticking: the left cable's tip-most eyelet holds on the way back
    assert states[6][0][-1] == "stick"


def test_compliant_results_converge_to_the_inextensible_ones_at_rate_one_over_ea():
    # a length-control cycle (stick and slip) that an inextensible cable follows
    cmds = cycle_commands(STACK, "length", "left", 0.4, 9)
    ref = statics.trajectory(STACK, cmds, "length", cables=Cables(0.2))
    assert ref.success
    errs = []
    for ea in (1e3, 1e4, 1e5):
        tr = statics.trajectory(STACK, cmds, "length", cables=Cables(0.2, stiffness=ea))
        assert tr.success
        assert all(tr.friction[i].states == ref.friction[i].states for i in range(len(cmds)))
        errs.append(max(float(np.abs(tr.alphas - ref.alphas).max()),
                        max(float(np.abs(tr.friction[i].pieces - ref.friction[i].pieces).max())
                            for i in range(len(cmds)))))
    rates = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((rates > 9.0) & (rates < 11.0)), (errs, rates)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("inf"), "stiff", True])
def test_a_bad_stiffness_is_one_clear_error(bad):
    with pytest.raises(ValueError, match="cable stiffness EA must be a finite number > 0"):
        Cables(0.1, stiffness=bad)


SEG = {"h1": 0.2, "h2": 1.0, "h3": 0.2, "l1": 1.0, "l2": 0.8}


def test_the_design_file_stiffness_is_a_force_in_its_units():
    from tenstack.cli.cables import cables_of
    from tenstack.io.designfile import parse_design

    d = parse_design({"segment": SEG, "units": {"length": "mm", "force": "N"},
                      "cables": {"friction": 0.1, "stiffness": "0.25 kN"}})
    assert cables_of(d, None, None).stiffness == pytest.approx(250.0, rel=1e-15)
    assert cables_of(d, None, None, 40.0).stiffness == 40.0  # the flag overrides the file
    plain = parse_design({"segment": SEG, "cables": {"stiffness": 300}})
    assert cables_of(plain, None, None).stiffness == 300.0


def test_the_cable_stiffness_flag_at_the_cli(capsys):
    import json

    from tenstack.cli import main

    args = ["stack", "equilibrium", *[f"--{k}={v}" for k, v in SEG.items()], "--lengths",
            ",".join(repr(float(v)) for v in S_BEND), "--friction", "0.1"]
    assert main([*args, "--cable-stiffness", "100", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["stable"] and d["unstretched_lengths"] == pytest.approx(list(S_BEND), abs=1e-12)
    assert main([*args, "--cable-stiffness", "-1"]) == 2
    err = capsys.readouterr().err
    assert "cable stiffness EA must be a finite number > 0" in err and "Traceback" not in err


def test_a_compliant_cycle_balances_the_actuator_work_with_strain_energy_and_friction():
    # with g(T) = T + T^2/2EA, the unstretched lengths and the strain energy
    # (statics.hysteresis docstring) the balance is the quadrature's error: O(step^2)
    from tenstack.statics.hysteresis import hysteresis

    bal = []
    for steps in (21, 41):
        lp = hysteresis(STACK, Cables(0.2, stiffness=20.0), "length", "left", 0.3, steps)
        assert lp.success and lp.snaps == 0 and lp.total_dissipated > 1e-3
        bal.append(abs(lp.balance) / lp.total_dissipated)
    assert bal[1] < 5e-6 and bal[0] / bal[1] > 3.0
