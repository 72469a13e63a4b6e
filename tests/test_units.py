"""Units at the file boundary (issue 12): conversion with pint there, labels everywhere."""

from __future__ import annotations

import json
import math

import pytest

from tenstack.cli import main
from tenstack.io.designfile import dump_design, load_design
from tenstack.io.units import Units, parse_units


def test_values_convert_to_the_file_units():
    u = Units("mm", "N", "deg")
    assert u.value("x", "3 cm", "length") == pytest.approx(30.0, rel=1e-15)
    assert u.value("x", "0.5 kN", "force") == pytest.approx(500.0, rel=1e-15)
    assert u.value("x", "2 N/m", "stiffness") == pytest.approx(2e-3, rel=1e-15)
    assert u.value("x", 90, "angle") == pytest.approx(math.pi / 2, rel=1e-15)
    assert u.value("x", 7.5, "length") == 7.5  # a plain number is in the file's unit
    assert Units().value("x", 1.25, "angle") == 1.25  # radians by default


def test_labels_state_the_units():
    u = Units("mm", "N")
    assert u.label("stiffness", "stiffness") == "stiffness [N/mm]"
    assert u.label("energy", "energy") == "energy [N*mm]"
    assert Units().label("tip x", "length") == "tip x"  # the paper's dimensionless default
    assert Units().to_dict()["length"] == "1"


@pytest.mark.parametrize(("table", "message"), [
    ({"length": "mm"}, "both length and force"),
    ({"length": "N", "force": "N"}, "not a unit of length"),
    ({"length": "mm", "force": "parsec"}, "not a unit of force"),
    ({"length": "blorb", "force": "N"}, "unknown unit"),
    ({"length": "mm", "force": "N", "time": "s"}, "unknown key"),
    ("mm", "must be a table"),
])
def test_bad_units_are_refused(table, message):
    with pytest.raises(ValueError, match=message):
        parse_units(table, "f")


@pytest.mark.parametrize(("raw", "message"), [
    ("3 N", "not a length"), ("3 mm", "declares none"), ("abc def", "cannot read"),
    (True, "must be a number")])
def test_bad_quantities_are_refused(raw, message):
    u = Units() if message == "declares none" else Units("mm", "N")
    with pytest.raises(ValueError, match=message):
        u.value("where", raw, "length")


def test_design_file_units_round_trip_and_reach_json(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "d.toml"
    path.write_text('units = { length = "mm", force = "N" }\n[segment]\nh1 = 2.0\n'
                    "h2 = 10.0\nh3 = 2.0\nl1 = 10.0\nl2 = 8.0\n[stack]\nsegments = 2\n")
    design = load_design(path)
    again = tmp_path / "e.toml"
    again.write_text(dump_design(design))
    assert load_design(again) == design
    assert main(["stack", "reach", "--design", str(path), "--target", "50", "50", "--grid",
                 "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["units"]["length"] == "mm" and out["units"]["stiffness"] == "N/mm"
    bad = tmp_path / "bad.toml"
    bad.write_text('units = { length = "mm", force = "m" }\n' + path.read_text().split("\n", 1)[1])
    assert main(["stack", "equilibrium", "--design", str(bad), "--tensions", "1", "0"]) == 2
    assert "not a unit of force" in capsys.readouterr().err
