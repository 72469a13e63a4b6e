"""Design synthesis for a required radius of curvature (issue 12), instead of a tip angle."""

from __future__ import annotations

import json

import pytest

from tenstack.cli import main
from tenstack.design.bending import lumen_excess
from tenstack.io.designfile import load_design, stack_from_table
from tenstack.io.requirements import load_requirements
from tenstack.statics import curvature
from test_design_synthesis import SMALL as BASE

SMALL = BASE.replace("tip_angle = 60", 'radius_of_curvature = "2.5 cm"')


def test_chosen_design_rechecked_bends_to_the_radius(tmp_path, capsys):
    req_path = tmp_path / "req.toml"
    req_path.write_text(SMALL)
    stem = tmp_path / "chosen"
    assert main(["design", str(req_path), "--out", str(stem), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    req = load_requirements(req_path)
    assert req.radius == pytest.approx(25.0, rel=1e-15) and req.tip_angle is None
    best = summary["best"]
    front = (tmp_path / "chosen_front.csv").read_text().splitlines()
    assert front[0].split(",")[-1] == "radius_of_curvature [mm]"
    tension = float(front[1].split(",")[8])
    assert tension == best["tension"]
    design_file = str(stem.with_suffix(".toml"))
    assert main(["stack", "equilibrium", "--design", design_file, "--tensions", repr(tension),
                 "0", "--tip-force", "0.0", "-0.2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["stable"] and out["feasible"]
    assert out["radius"] <= req.radius * (1 + 1e-9)
    assert abs(out["radius"] - req.radius) <= 1e-9 * req.radius  # the smallest tension
    assert out["min_eigenvalue"] >= req.min_margin
    design = load_design(design_file)
    stack = stack_from_table(design.segment, design.springs, design.extra["stack"])
    assert float(curvature(stack, out["alphas"]).radius) == out["radius"]
    assert lumen_excess(stack, out["alphas"], out["tip"], req.lumen_diameter) <= 0


@pytest.mark.parametrize(("edit", "message"), [
    (("radius_of_curvature = \"2.5 cm\"", "radius_of_curvature = 25\ntip_angle = 60"),
     "give requirements.tip_angle or requirements.radius_of_curvature"),
    (("radius_of_curvature = \"2.5 cm\"\n", ""), "(one of them)"),
    (("radius_of_curvature = \"2.5 cm\"", "radius_of_curvature = -3"),
     "radius_of_curvature must be > 0"),
    (("segments = [2, 3]", "segments = [1, 3]"), "search.segments must start at 2"),
])
def test_bad_radius_requirements_are_one_line(tmp_path, capsys, edit, message):
    path = tmp_path / "r.toml"
    assert edit[0] in SMALL
    path.write_text(SMALL.replace(*edit))
    assert main(["design", str(path), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not list(tmp_path.glob("x*"))
