"""The actuator tension of a target bend (tip angle or radius), loading and unloading."""

import json
from pathlib import Path

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.io.designfile import load_design, stack_from_table
from tenstack.model.cables import Cables
from tenstack.statics import curvature, equilibrium, trajectory
from tenstack.statics.actuation import actuation

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "friction_example.toml"


def _stack():
    d = load_design(EXAMPLE)
    return stack_from_table(d.segment, d.springs, d.extra.get("stack"))


def _json(args, capsys):
    assert main(args) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("cable", ["left", "right"])
def test_radius_tensions_reproduce_the_target_at_the_cli(capsys, cable):
    design = ["--design", str(EXAMPLE)]
    a = _json(["stack", "actuation", *design, "--radius", "3", "--cable", cable, "--json"],
              capsys)
    assert a["success"] and a["bend"] == "radius"
    assert a["unloading"] < a["frictionless"] < a["loading"]
    idle = 1 if cable == "left" else 0
    assert a["loading_tensions"][idle] == 0.0
    eq = _json(["stack", "equilibrium", *design, "--tensions",
                *map(repr, a["loading_tensions"]), "--json"], capsys)
    # the loading tension, given back to the equilibrium with friction (loading from
    # rest): the target radius to Brent's tolerance (relative tension 1e-12)
    assert eq["success"] and abs(eq["radius"] - 3.0) < 1e-9
    assert np.sign(eq["curvature"]) == (1 if cable == "left" else -1)


def test_tip_angle_loading_and_unloading_reproduce_the_target():
    stack, cab = _stack(), Cables(0.15)
    a = actuation(stack, cab, -0.8, "right")
    assert a.success and a.unloading < a.frictionless < a.loading
    eq = equilibrium(stack, tensions=a.loading_tensions, cables=cab)
    assert abs(eq.tip[2] + 0.8) < 1e-9
    free = equilibrium(stack, tensions=a.frictionless_tensions)
    assert abs(free.tip[2] + 0.8) < 1e-9
    # the unloading tension: pulled to overshoot x loading, paid back to it
    peak = (0.0, a.overshoot * a.loading)
    tr = trajectory(stack, [peak, a.unloading_tensions], cables=cab)
    assert tr.success and abs(tr.tips[-1, 2] + 0.8) < 1e-9
    # the same pose however the way back is sampled (the unloading branch is a path,
    # not an interpolation)
    mid = (0.0, 0.5 * (peak[1] + a.unloading))
    tr3 = trajectory(stack, [peak, mid, a.unloading_tensions], cables=cab)
    assert abs(tr3.tips[-1, 2] - tr.tips[-1, 2]) < 1e-9


def test_radius_without_friction_and_bad_targets():
    stack = _stack()
    a = actuation(stack, Cables(0.0), 2.5, bend="radius")
    assert a.success and a.loading == a.frictionless
    assert abs(a.unloading - a.loading) < 1e-9 * a.loading
    eq = equilibrium(stack, tensions=a.loading_tensions)
    assert abs(float(curvature(stack, eq.alphas).radius) - 2.5) < 1e-9
    with pytest.raises(ValueError, match="radius must be > 0"):
        actuation(stack, Cables(0.1), -2.0, bend="radius")
    with pytest.raises(ValueError, match="bend must be"):
        actuation(stack, Cables(0.1), 2.0, bend="kappa")  # type: ignore[arg-type]


def test_cli_wants_one_target(capsys):
    code = main(["stack", "actuation", "--design", str(EXAMPLE), "--radius", "3",
                 "--tip-angle", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "exactly one of --tip-angle and --radius" in err


def test_an_unreachable_target_is_json_with_nulls(capsys):
    a = _json(["stack", "actuation", "--design", str(EXAMPLE), "--radius", "0.01", "--json"],
              capsys)
    assert not a["success"] and a["loading"] is None
    assert a["reason"] == "no tension on the loading path reaches the target"
