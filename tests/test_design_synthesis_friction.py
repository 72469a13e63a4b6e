"""Design synthesis with eyelet friction (issue 12): the requirement file's ``[cables]``."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.design.bending import lumen_excess
from tenstack.design.candidate import evaluate, stack_for
from tenstack.design.synthesis import synthesise
from tenstack.io.designfile import load_design, stack_from_table
from tenstack.io.requirements import load_requirements
from tenstack.model.cables import Cables
from tenstack.statics import equilibrium
from tenstack.statics.friction_compliance import friction_compliance
from test_design_synthesis import SMALL as BASE
from test_design_synthesis import design_once

CABLES = """[cables]
friction = 0.15
entry = 10               # deg, the file's angle unit
"""
SMALL = BASE.replace("[search]", CABLES + "[search]").replace("polish = 0", "polish = 8")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    req, stem, _summary = design_once(tmp_path_factory, "design_friction", SMALL)
    return req, stem


def test_requirement_cables_use_the_design_file_parser():
    import tomllib

    from tenstack.io.requirements import parse_requirements

    req = parse_requirements(tomllib.loads(SMALL))
    assert req.cables == Cables(0.15, np.radians(10.0))
    assert req.friction is req.cables


def test_chosen_design_rechecked_with_friction_meets_every_claim(run, capsys):
    req_path, stem = run
    req = load_requirements(req_path)
    capsys.readouterr()
    design = load_design(stem.with_suffix(".toml"))
    assert design.extra["cables"] == {"friction": 0.15, "entry": float(np.radians(10.0))}
    summary_tension = float((stem.parent / f"{stem.name}_front.csv").read_text()
                            .splitlines()[1].split(",")[8])
    assert main(["stack", "equilibrium", "--design", str(stem.with_suffix(".toml")),
                 "--tensions", repr(summary_tension), "0", "--tip-force", "0.0", "-0.2",
                 "--friction", "0.15", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["stable"] and out["feasible"]
    assert out["eyelets"]["left"] != ["stick"] * len(out["alphas"])  # friction is in play
    assert abs(out["tip"][2]) >= req.tip_angle - 1e-9
    assert abs(abs(out["tip"][2]) - req.tip_angle) <= 1e-9  # the smallest tension
    assert out["min_eigenvalue"] >= req.min_margin
    stack = stack_from_table(design.segment, design.springs, design.extra["stack"])
    assert lumen_excess(stack, out["alphas"], out["tip"], req.lumen_diameter) <= 0
    eq = equilibrium(stack, tensions=(summary_tension, 0.0), tip_force=req.tip_load,
                     cables=req.cables)
    np.testing.assert_allclose(eq.alphas, out["alphas"], rtol=0, atol=1e-12)
    # the stiffness with friction: the worst direction of the stick/slip response
    fc = friction_compliance(stack, eq, req.cables)
    assert fc.success and 1.0 / fc.worst >= req.min_stiffness


def test_friction_raises_the_tension_of_the_same_design(run):
    req_path, stem = run
    req = load_requirements(req_path)
    front = (stem.parent / f"{stem.name}_front.csv").read_text().splitlines()
    x = tuple(float(v) for v in front[1].split(",")[:8])
    with_friction = evaluate(req, x)
    frictionless = evaluate(replace(req, cables=Cables()), x)
    assert with_friction.meets and frictionless.tension < with_friction.tension
    assert with_friction.tension == float(front[1].split(",")[8])


def _from_rest_angle(req, x, tension):
    """|theta_tip| of design x at this actuator tension, loaded from rest with friction."""
    eq = equilibrium(stack_for(x), tensions=(tension, 0.0), tip_force=req.tip_load,
                     cables=req.cables)
    assert eq.success and eq.stable and eq.feasible
    return abs(float(eq.tip[2]))


def test_friction_pick_needs_no_more_force_than_the_frictionless_pick_under_friction(run):
    req_path, stem = run
    req = load_requirements(req_path)
    front = (stem.parent / f"{stem.name}_front.csv").read_text().splitlines()
    x = tuple(float(v) for v in front[1].split(",")[:8])
    picked = float(front[1].split(",")[8])
    plain = synthesise(replace(req, cables=Cables()))
    assert plain.best is not None
    under_friction = evaluate(req, plain.best.x)
    assert under_friction.meets  # else the comparison would be empty
    assert picked <= under_friction.tension
    for design, tension in ((x, picked), (plain.best.x, under_friction.tension)):
        # the smallest tension on the from-rest loading map that bends this far
        assert abs(_from_rest_angle(req, design, tension) - req.tip_angle) <= 1e-9


@pytest.mark.parametrize(("text", "message"), [
    ("[cables]\nfriction = -0.1\n", "friction coefficient must be finite and >= 0"),
    ("[cables]\nfrction = 0.1\n", "unknown key cables.frction"),
    ("[cables]\nfriction = [0.1, 0.2]\n", "lists 2 values (one per eyelet)"),
    ('[cables]\nentry = "sideways"\n', "cables.entry: cannot read 'sideways'"),
])
def test_bad_cables_tables_are_one_line(tmp_path, capsys, text, message):
    path = tmp_path / "r.toml"
    body = SMALL.replace(CABLES, text)
    assert body != SMALL
    path.write_text(body)
    assert main(["design", str(path), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not list(tmp_path.glob("x*"))
