"""Eyelet friction at the CLI and the library's actuation and fit (issue 11)."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.io.designfile import DesignFileError, load_design, parse_design, stack_from_table
from tenstack.model.cables import Cables
from tenstack.statics.actuation import actuation
from tenstack.statics.friction_fit import FrictionData, fit_friction, parse_data, predict

GOOD = ["--h1", "0.2", "--h2", "1", "--h3", "0.2", "--l1", "1", "--l2", "0.8",
        "--segments", "3"]
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def _stack():
    d = load_design(EXAMPLES / "friction_example.toml")
    return stack_from_table(d.segment, d.springs, d.extra.get("stack"))


def test_equilibrium_json_has_piece_tensions_and_wrap_angles(capsys):
    code, out, _ = run(["stack", "equilibrium", *GOOD, "--tensions", "0.5", "0",
                        "--friction", "0.2", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["stable"] and d["eyelets"]["left"] == ["slip-in"] * 3
    t, phi = np.array(d["piece_tensions"]["left"]), np.array(d["wrap_angles"]["left"])
    before = np.concatenate([[0.5], t[:-1]])
    assert np.abs(t / before - np.exp(-0.2 * phi)).max() < 1e-12
    code, out0, _ = run(["stack", "equilibrium", *GOOD, "--tensions", "0.5", "0", "--json"],
                        capsys)
    code, out1, _ = run(["stack", "equilibrium", *GOOD, "--tensions", "0.5", "0",
                         "--friction", "0", "--json"], capsys)
    assert out0 == out1  # mu = 0: the frictionless output, byte for byte


def test_trajectory_rows_carry_eyelet_states(capsys, tmp_path):
    code, out, _ = run(["stack", "trajectory", *GOOD, "--from", "0", "0", "--to", "0.6", "0",
                        "--steps", "20", "--back", "--friction", "0.2", "--entry", "0.5",
                        "--no-figure", "--out", str(tmp_path / "t"), "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["success"]
    rows = list(csv.DictReader(open(tmp_path / "t.csv")))
    assert rows[10]["eyelets_left"] == "slip-in|slip-in|slip-in"
    assert rows[20]["eyelets_left"].startswith("stick")  # the reversal sticks first
    assert any(e["after"] == "stick" for e in d["eyelet_events"])


def test_bad_friction_input_is_one_line(capsys):
    for bad, msg in ((["--friction", "-1"], "finite and >= 0"),
                     (["--friction", "0.1,0.2"], "passes 3 eyelets"),
                     (["--friction", "x"], "must be a number"),
                     (["--friction", "0.1", "--all"], "--all")):
        code, _, err = run(["stack", "equilibrium", *GOOD, "--tensions", "0.5", "0", *bad],
                           capsys)
        assert code == 2 and msg in err and "Traceback" not in err
    with pytest.raises(DesignFileError, match="friction coefficient"):
        parse_design({"segment": {"h1": 0.2, "h2": 1, "h3": 0.2, "l1": 1, "l2": 0.8},
                      "cables": {"friction": -0.5}})


def test_hysteresis_actuation_and_fit_commands(capsys, tmp_path):
    design = ["--design", str(EXAMPLES / "friction_example.toml")]
    code, out, _ = run(["stack", "hysteresis", *design, "--amplitude", "0.6", "--steps", "41",
                        "--out", str(tmp_path / "h"), "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["dissipated"] > 0 and abs(d["balance"]) < 1e-3 * d["dissipated"]
    assert (tmp_path / "h.csv").exists() and (tmp_path / "h.png").exists()
    code, out, _ = run(["stack", "actuation", *design, "--tip-angle", "0.8", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["unloading"] < d["frictionless"] < d["loading"]
    code, out, _ = run(["fit", "friction", str(EXAMPLES / "friction_data.csv"), *design,
                        "--out", str(tmp_path / "f"), "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["mu_interval"][0] < 0.15 < d["mu_interval"][1]


def test_actuation_without_friction_is_one_tension():
    stack = _stack()
    a = actuation(stack, Cables(0.0), 0.8)
    assert a.success and abs(a.loading - a.frictionless) == 0
    assert abs(a.unloading - a.loading) < 1e-4 * a.loading
    # the loading tension reaches the target on the loading path
    from tenstack import statics

    eq = statics.equilibrium(stack, tensions=(a.frictionless, 0.0))
    assert abs(eq.tip[2] - 0.8) < 1e-10


def test_fit_recovers_mu_from_synthetic_data():
    stack = _stack()
    rng = np.random.default_rng(5)
    t = np.column_stack([np.linspace(0.05, 0.5, 10), np.zeros(10)])
    cols = ("alpha_A", "alpha_B", "alpha_C")
    clean = predict(stack, FrictionData(t, cols, np.zeros((10, 3))), 0.25)
    data = FrictionData(t, cols, clean + rng.normal(0, 1e-3, clean.shape))
    fit = fit_friction(stack, data)
    assert fit.success and fit.mu_interval[0] < 0.25 < fit.mu_interval[1]
    assert fit.mu_interval[1] - fit.mu_interval[0] < 0.05
    with pytest.raises(ValueError, match="unknown column 'theta'"):
        parse_data("tension_left,tension_right,theta\n0.1,0,0.2\n", stack)
