"""Units in the older commands (issue 12, item 4): with a design file's ``units`` table
every table, CSV header, figure axis and JSON (a ``units`` field) states them, and the
numbers are the file's own (nothing converted inside: the same numbers without a units
table give the same values)."""

from __future__ import annotations

import csv
import json

import pytest

from tenstack.cli import main

UNITS = 'units = { length = "mm", force = "N" }\n'
BODY = """[segment]
h1 = 0.2
h2 = 1.0
h3 = 0.2
l1 = 1.0
l2 = 0.8
[springs]
k1 = 1.0
k2 = 1.0
free_length_ratio = 0.4
[stack]
segments = 2
"""
MM = {"length": "mm", "force": "N", "angle": "rad", "stiffness": "N/mm", "energy": "N*mm"}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("units")
    (d / "mm.toml").write_text(UNITS + BODY)
    (d / "plain.toml").write_text(BODY)
    return d


def _run(capsys, *args):
    capsys.readouterr()
    assert main([str(a) for a in args]) == 0
    return capsys.readouterr().out


def _both(capsys, files, *args):
    """(JSON with units, JSON without): the same numbers through both design files (the
    run with units last: the files it writes are left)."""
    plain = json.loads(_run(capsys, *args, "--design", files / "plain.toml", "--json"))
    with_units = json.loads(_run(capsys, *args, "--design", files / "mm.toml", "--json"))
    assert with_units.pop("units") == MM and "units" not in plain
    return with_units, plain


def _units(capsys, files, *args):
    """The JSON of a run with the units table (its ``units`` field checked, removed)."""
    out = json.loads(_run(capsys, *args, "--design", files / "mm.toml", "--json"))
    assert out.pop("units") == MM
    return out


def _header(path):
    with open(path, newline="") as f:
        return next(csv.reader(f))


def test_stack_equilibrium(files, capsys):
    args = ("stack", "equilibrium", "--tensions", "0.6", "0.2")
    out, plain = _both(capsys, files, *args)
    assert out["tip"] == plain["tip"]  # the file's numbers, unconverted
    text = _run(capsys, *args, "--design", files / "mm.toml", "--friction", "0.1")
    for label in ("tensions (left, right) [N]", "tip x, y [mm], theta [rad]",
                  "smallest Hessian eigenvalue [N*mm]", "piece tension [N]"):
        assert label in text
    many = json.loads(_run(capsys, *args, "--all", "--starts", "8", "--design",
                           files / "mm.toml", "--json"))
    assert many and all(e["units"] == MM for e in many)


def test_stack_trajectory_and_workspace(files, capsys, tmp_path):
    stem = tmp_path / "t"
    _units(capsys, files, "stack", "trajectory", "--from", "0", "0", "--to", "0.5", "0",
           "--steps", "4", "--no-figure", "--out", stem)
    head = _header(f"{stem}.csv")
    assert {"cmd_tension_left [N]", "x [mm]", "tension_left [N]", "energy [N*mm]",
            "min_clearance [mm]", "theta"} <= set(head)
    stem = tmp_path / "w"
    _units(capsys, files, "stack", "workspace", "--grid", "3", "2", "--out", stem)
    assert "cmd_tension_right [N]" in _header(f"{stem}.csv")
    text = _run(capsys, "stack", "workspace", "--grid", "3", "2", "--out", stem, "--design",
                files / "mm.toml")
    assert "x_range [mm]" in text and "first [N]" in text


def test_stack_load(files, capsys):
    out, plain = _both(capsys, files, "stack", "load", "--tensions", "0.4", "0.1")
    assert out["stiffness"] == plain["stiffness"]
    text = _run(capsys, "stack", "load", "--tensions", "0.4", "0.1", "--design",
                files / "mm.toml")
    assert "Fx [N]" in text and "M [N*mm]" in text and "x [mm]" in text


def test_friction_commands(files, capsys, tmp_path):
    stem = tmp_path / "h"
    args = ("stack", "hysteresis", "--friction", "0.1", "--steps", "4", "--amplitude",
            "0.5", "--out", stem)
    _units(capsys, files, *args)
    assert {"command [N]", "x [mm]", "actuator_left [N]"} <= set(_header(f"{stem}.csv"))
    text = _run(capsys, *args, "--design", files / "mm.toml")
    assert "dissipated [N*mm]" in text and "dissipated_per_eyelet [N*mm] left" in text
    _units(capsys, files, "stack", "actuation", "--friction", "0.1", "--tip-angle", "0.4")
    text = _run(capsys, "stack", "actuation", "--friction", "0.1", "--tip-angle", "0.4",
                "--design", files / "mm.toml")
    assert "loading [N]" in text and "loading_tensions [N]" in text
    text = _run(capsys, "stack", "actuation", "--friction", "0.1", "--radius", "4",
                "--design", files / "mm.toml")
    assert "target [mm]" in text and "loading_error [1/mm]" in text


def test_fit_friction_states_the_units(files, capsys, tmp_path):
    data = tmp_path / "data.csv"
    data.write_text("tension_left,tension_right,tip_angle\n0.2,0,0.1\n0.4,0,0.25\n")
    assert _units(capsys, files, "fit", "friction", data)["success"]


def test_segment_commands(files, capsys):
    out, plain = _both(capsys, files, "kinematics", "--alpha", "0.3")
    assert out["points"] == plain["points"]
    text = _run(capsys, "kinematics", "--alpha", "0.3", "--design", files / "mm.toml")
    assert "x [mm]" in text and "rho1 = " in text and " mm\n" in text
    _units(capsys, files, "kinematics", "--rho1", "2.5")
    _units(capsys, files, "energy")
    text = _run(capsys, "energy", "--design", files / "mm.toml")
    assert "E_sing [N*mm]" in text and "free_length [mm]" in text
    assert "total_energy [N*mm*rad]" in text
    _units(capsys, files, "singularities")
    text = _run(capsys, "singularities", "--design", files / "mm.toml")
    assert "clearance 0 mm" in text


def test_figure_axes_state_the_units():
    from tenstack.io.units import Units
    from tenstack.model.segment import Segment
    from tenstack.model.springs import Springs
    from tenstack.model.stack import Stack
    from tenstack.plotting import mpl
    from tenstack.statics import trajectory

    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), 2, Springs())
    tr = trajectory(stack, [[0.0, 0.0], [0.3, 0.0]], "tension")
    fig = mpl.trajectory_figure(stack, tr, units=Units("mm", "N"))
    assert fig.axes[0].get_xlabel() == "x [mm]" and fig.axes[2].get_ylabel() == "tension [N]"
    plain = mpl.trajectory_figure(stack, tr)
    assert plain.axes[0].get_xlabel() == "x" and plain.axes[2].get_ylabel() == ""


def test_dimensionless_commands_do_not_load_pint(files, capsys):
    import subprocess
    import sys

    code = ("import sys; from tenstack.cli import main; "
            f"main(['stack', 'equilibrium', '--design', {str(files / 'plain.toml')!r}, "
            "'--tensions', '0.3', '0', '--json']); print('pint' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip().endswith("False")
