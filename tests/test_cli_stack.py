"""``tenstack stack ...``: JSON contract, physics of the output, files, error rules."""

import csv
import json

import numpy as np
import pytest

from tenstack import statics
from tenstack.cli import main
from tenstack.model.segment import Segment
from tenstack.model.springs import Springs
from tenstack.model.stack import Stack

GOOD = ["--h1", "0.2", "--h2", "1", "--h3", "0.2", "--l1", "1", "--l2", "0.8"]
SNAPPY = ["--h1", "0.6", "--h2", "0.25", "--h3", "0.7", "--l1", "1", "--l2", "0.5",
          "--free-length-ratio", "0.65"]
CONTRACT = {"alphas", "tensions", "lengths", "tip", "energy", "stable"}


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_equilibrium_json_contract_and_physics(capsys):
    code, out, err = run(["stack", "equilibrium", *GOOD, "--tensions", "0.5", "0.1",
                          "--tip-force", "0.1", "-0.2", "--tip-moment", "0.05", "--json"],
                         capsys)
    assert code == 0 and err == ""
    d = json.loads(out)
    assert CONTRACT <= set(d)
    assert len(d["alphas"]) == 3 and d["tensions"] == [0.5, 0.1] and len(d["tip"]) == 3
    assert isinstance(d["energy"], float) and d["stable"] is True
    stack = Stack.regular(Segment(0.2, 1, 0.2, 1, 0.8), 3)
    _, grad, _ = statics.potential(stack, d["alphas"], d["tensions"], (0.1, -0.2), 0.05)
    assert np.abs(grad).max() <= 1e-9


def test_length_control_round_trip(capsys):
    code, out, _ = run(["stack", "equilibrium", *GOOD, "--tensions", "0.6", "0.2", "--json"],
                       capsys)
    t = json.loads(out)
    code, out, _ = run(["stack", "equilibrium", *GOOD, "--lengths", *map(str, t["lengths"]),
                        "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["stable"]
    assert d["alphas"] == pytest.approx(t["alphas"], abs=1e-8)
    assert d["tensions"] == pytest.approx([0.6, 0.2], abs=1e-7)


def test_all_lists_every_equilibrium(capsys):
    code, out, _ = run(["stack", "equilibrium", "--h1", "1", "--h2", "1", "--h3", "1", "--l1",
                        "1", "--l2", "0.5", "--segments", "2", "--tensions", "0", "0", "--all",
                        "--json"], capsys)
    eqs = json.loads(out)
    assert code == 0 and isinstance(eqs, list) and len(eqs) > 1
    assert all(CONTRACT <= set(e) for e in eqs)
    assert any(not e["stable"] for e in eqs) and all(len(e["alphas"]) == 2 for e in eqs)


def test_one_segment_stack_matches_the_segment_energy(capsys):
    _code, out, _ = run(["stack", "equilibrium", *GOOD, "--segments", "1", "--k2", "1.7",
                        "--tensions", "0", "0", "--json"], capsys)
    d = json.loads(out)
    from tenstack.analysis.energy import energy

    seg = Segment(0.2, 1, 0.2, 1, 0.8)
    assert abs(float(energy(seg, Springs(1, 1.7), d["alphas"][0], order=1))) <= 1e-9


def test_table_output(capsys):
    code, out, _ = run(["stack", "equilibrium", *GOOD, "--tensions", "0.5", "0"], capsys)
    assert code == 0 and "alpha_sing" in out and "radius of curvature" in out


@pytest.mark.parametrize("args, message", [
    (["--tensions", "-1", "0"], "cannot push"),
    (["--tensions", "1", "0", "--lengths", "3", "3"], "exactly one"),
    ([], "exactly one"),
    (["--lengths", "0", "3"], "lengths must be > 0"),
    (["--tensions", "1"], "requires 2 arguments"),
])
def test_errors_are_one_line_exit_2(args, message, capsys):
    code, out, err = run(["stack", "equilibrium", *GOOD, *args], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err


def test_trajectory_files_and_snap_report(tmp_path, capsys):
    stem = tmp_path / "tr"
    code, out, err = run(["stack", "trajectory", *SNAPPY, "--from", "0", "0", "--to", "1.2",
                          "0", "--steps", "61", "--back", "--out", str(stem), "--json"], capsys)
    assert code == 0, err
    rep = json.loads(out)
    assert rep["steps"] == 121 and rep["success"]
    assert len(rep["snap_throughs"]) >= 1
    assert {c["name"] for c in rep["singular_crossings"]} == {"A", "B", "C"}
    for ext in ("csv", "png", "pdf"):
        assert (tmp_path / f"tr.{ext}").stat().st_size > 0
    rows = list(csv.DictReader((tmp_path / "tr.csv").open()))
    assert len(rows) == 121 and {"alpha_A", "x", "theta", "stable"} <= set(rows[0])
    stack = Stack.regular(Segment(0.6, 0.25, 0.7, 1, 0.5), 3, Springs(free_length_ratio=0.65))
    for r in rows[::10]:
        a = [float(r[f"alpha_{n}"]) for n in "ABC"]
        tau = [float(r["cmd_tension_left"]), float(r["cmd_tension_right"])]
        assert r["feasible"] == "1"
        if r["in_contact"] == "0":  # in contact the contact forces balance grad Pi
            assert np.abs(statics.potential(stack, a, tau)[1]).max() <= 1e-9
    assert rep["contact_events"] and rep["feasible_steps"] == 121


def test_trajectory_from_a_path_file(tmp_path, capsys):
    path = tmp_path / "cmds.csv"
    path.write_text("left,right\n0,0\n0.2,0.1\n0.4,0.2\n")
    code, out, _ = run(["stack", "trajectory", *GOOD, "--path", str(path), "--out",
                        str(tmp_path / "p"), "--no-figure", "--json"], capsys)
    assert code == 0 and json.loads(out)["steps"] == 3
    assert not (tmp_path / "p.png").exists()


def test_bad_input_writes_no_file(tmp_path, capsys):
    stem = tmp_path / "bad"
    code, _, err = run(["stack", "trajectory", *GOOD, "--from", "0", "0", "--to", "-1", "0",
                        "--out", str(stem)], capsys)
    assert code == 2 and "cannot push" in err
    code, _, err = run(["stack", "workspace", *GOOD, "--mode", "bogus", "--out", str(stem)],
                       capsys)
    assert code == 2 and "--mode" in err
    assert list(tmp_path.iterdir()) == []


def test_workspace_files(tmp_path, capsys):
    code, out, _ = run(["stack", "workspace", *GOOD, "--grid", "5", "5", "--out",
                        str(tmp_path / "ws"), "--json"], capsys)
    s = json.loads(out)
    assert code == 0 and s["points"] == 25 and s["stable"] == 25
    rows = list(csv.DictReader((tmp_path / "ws.csv").open()))
    assert len(rows) == 25
    assert (tmp_path / "ws.png").stat().st_size > 0
    # symmetric design: the tip x range is symmetric
    assert s["x_range"][0] == pytest.approx(-s["x_range"][1], abs=1e-9)


def test_load_compliance_and_critical_load(capsys):
    code, out, _ = run(["stack", "load", *GOOD, "--tensions", "0.3", "0", "--direction", "0",
                        "-1", "0", "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and d["critical_success"]
    c = np.array(d["compliance"])
    assert np.allclose(c, c.T) and np.all(np.linalg.eigvalsh(c) > 0)
    stack = Stack.regular(Segment(0.2, 1, 0.2, 1, 0.8), 3)
    crit = statics.critical_load(stack, tensions=(0.3, 0.0), direction=(0, -1, 0))
    assert d["critical_load"] == crit.load  # the same call: the same bits (JSON keeps them)


def test_design_file_stack_table(tmp_path, capsys):
    f = tmp_path / "d.toml"
    f.write_text("[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n"
                 "[stack]\nsegments = 2\n")
    code, out, _ = run(["stack", "equilibrium", "--design", str(f), "--tensions", "0.5", "0",
                        "--json"], capsys)
    assert code == 0 and len(json.loads(out)["alphas"]) == 2
    code, out, _ = run(["stack", "equilibrium", "--design", str(f), "--segments", "4",
                        "--tensions", "0.5", "0", "--json"], capsys)
    assert len(json.loads(out)["alphas"]) == 4


def test_design_file_segments_one_by_one(tmp_path, capsys):
    f = tmp_path / "d.toml"
    f.write_text("[segment]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\n"
                 "[[stack.segment]]\nh1 = 0.2\nh2 = 1.0\nh3 = 0.2\nl1 = 1.0\nl2 = 0.8\nk1 = 2.0\n"
                 "[[stack.segment]]\nh1 = 0.1\nh2 = 0.7\nh3 = 0.1\nl1 = 0.8\nl2 = 0.6\n"
                 "free_length = 0.3\n")
    code, out, _ = run(["stack", "equilibrium", "--design", str(f), "--tensions", "0.4", "0",
                        "--json"], capsys)
    d = json.loads(out)
    assert code == 0 and len(d["alphas"]) == 2
    stack = Stack((Segment(0.2, 1, 0.2, 1, 0.8), Segment(0.1, 0.7, 0.1, 0.8, 0.6)),
                  (Springs(2.0, 1.0), Springs(1.0, 1.0, free_length=0.3)))
    assert d["alphas"] == pytest.approx(statics.equilibrium(stack, (0.4, 0)).alphas.tolist(),
                                        abs=1e-12)
    code, _, err = run(["stack", "equilibrium", "--design", str(f), "--segments", "3",
                        "--tensions", "0.4", "0"], capsys)
    assert code == 2 and "2 [[stack.segment]] tables" in err
    f.write_text(f.read_text().replace("l1 = 0.8", "l1 = 0.7"))
    code, _, err = run(["stack", "equilibrium", "--design", str(f), "--tensions", "0", "0"],
                       capsys)
    assert code == 2 and "must equal" in err


UNIT = ["--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1", "--l2", "1"]


@pytest.mark.parametrize(("command", "design", "given"), [
    ("equilibrium", GOOD, ["--lengths", "1.0", "1.0"]),
    ("load", GOOD, ["--lengths", "1.0", "1.0"]),
    ("equilibrium", UNIT, ["--tensions", "0.3", "0", "--tip-force", "-0.3", "-0.1"])])
def test_a_failed_equilibrium_prints_its_reason_not_an_internal_error(capsys, command,
                                                                      design, given):
    """A command with no equilibrium (lengths the cables cannot be reeled to; the unit
    stack's fold at a weakly active contact) prints the last pose as not reached and the
    reason, like the JSON's success/reason, and exits 0; it printed "zip() argument 2 is
    shorter than argument 1" (a failed result has no spring flags) with exit status 2."""
    code, out, err = run(["stack", command, *design, *given], capsys)
    assert code == 0 and err == ""
    assert "not reached, the last pose on the path" in out
    assert "no equilibrium beyond s = " in out and "radius of curvature" in out
    code, js, _ = run(["stack", "equilibrium", *design, *given, "--json"], capsys)
    d = json.loads(js)
    assert code == 0 and d["success"] is False and d["reason"].startswith("no equilibrium")
