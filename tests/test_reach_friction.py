"""Reach through eyelets with friction (issue 12): targets reachable by construction."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.design.candidate import stack_for
from tenstack.io.designfile import Design, dump_design
from tenstack.model.cables import Cables
from tenstack.statics import equilibrium, model
from tenstack.statics.reach_friction import reach_with_friction
from tenstack.statics.reach_grid import reach_grid

LAND = 1e-9
X = (6.0, 2.0, 5.0, 1.5, 0.9, 0.4, 0.4, 3)  # a 3-segment head in mm and N
CABLES = Cables(0.1)


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    stack = stack_for(X)
    path = tmp_path_factory.mktemp("reach_friction") / "head.toml"
    path.write_text(dump_design(Design(stack.segments[0], stack.springs[0],
                                       {"stack": {"segments": 3},
                                        "cables": CABLES.to_table()})))
    return stack, reach_grid(stack, "tension", points=12), path


def _targets():
    """Tensions drawn in [0, 2.5]^2 (seeded), the two one-cable axes among them."""
    rng = np.random.default_rng(12)
    return [(0.8, 0.0), (0.0, 0.6), *map(tuple, rng.uniform(0.0, 2.5, (4, 2)))]


@pytest.mark.slow
@pytest.mark.parametrize("u", _targets())
def test_reach_lands_on_friction_targets_rechecked_from_rest(setup, capsys, u):
    stack, grid, path = setup
    made = equilibrium(stack, tensions=u, cables=CABLES)
    assert made.success and made.stable and made.feasible
    res = reach_with_friction(stack, made.tip[:2], CABLES, grid=grid)
    assert res.reached, res.reason
    assert res.distance <= LAND * model(stack).size
    tau = res.best.commands
    frictionless = equilibrium(stack, tensions=tau)
    assert np.linalg.norm(frictionless.tip[:2] - made.tip[:2]) > 1e-3  # friction matters
    assert main(["stack", "equilibrium", "--design", str(path), "--tensions", repr(tau[0]),
                 repr(tau[1]), "--friction", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] and out["feasible"]
    assert np.linalg.norm(np.array(out["tip"][:2]) - made.tip[:2]) <= LAND


@pytest.mark.slow
def test_unreachable_with_friction_is_reported(setup):
    stack, grid, _ = setup
    res = reach_with_friction(stack, (0.0, -40.0), CABLES, grid=grid)
    assert not res.reached and res.distance > 1.0
    eq = equilibrium(stack, tensions=res.best.commands, cables=CABLES)
    assert np.linalg.norm(eq.tip[:2] - (0.0, -40.0)) == pytest.approx(res.distance, abs=1e-12)


def test_theta_targets_with_friction_land_on_all_three(setup):
    """(x, y, theta) of a friction equilibrium: on the surface the two tensions sweep,
    so the least-squares point is the target itself, theta included."""
    stack, grid, _ = setup
    made = equilibrium(stack, tensions=(1.5, 0.4), cables=CABLES)
    res = reach_with_friction(stack, made.tip, CABLES, grid=grid)
    assert res.reached and res.distance <= LAND * model(stack).size
    assert abs(res.best.theta_error) <= LAND


@pytest.fixture(scope="module")
def length_grid(setup):
    return reach_grid(setup[0], "length", points=8)


@pytest.mark.parametrize("u", [(1.5, 0.0), (0.0, 0.7)])
def test_length_control_with_friction_lands_rechecked_by_the_cli(setup, length_grid, capsys, u):
    """A target on one taut cable's loading curve: lengths found, the slack cable at its
    longest; ``stack equilibrium --lengths --friction`` lands there to 1e-9."""
    stack, _, path = setup
    made = equilibrium(stack, tensions=u, cables=CABLES)
    res = reach_with_friction(stack, made.tip[:2], CABLES, grid=length_grid, mode="length")
    assert res.reached and res.mode == "length", res.reason
    taut = 0 if u[0] > 0 else 1
    assert res.best.commands[taut] == pytest.approx(made.lengths[taut], abs=1e-8)
    assert res.best.commands[1 - taut] == length_grid.hi[1 - taut]
    L = res.best.commands
    assert main(["stack", "equilibrium", "--design", str(path), "--lengths", repr(L[0]),
                 repr(L[1]), "--friction", "0.1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] and out["feasible"]
    assert np.linalg.norm(np.array(out["tip"][:2]) - made.tip[:2]) <= LAND


def test_length_control_off_the_taut_curves_is_unreachable(setup, length_grid):
    stack, _, _ = setup
    made = equilibrium(stack, tensions=(1.5, 0.4), cables=CABLES)  # both cables pulling
    res = reach_with_friction(stack, made.tip[:2], CABLES, grid=length_grid, mode="length")
    assert not res.reached and res.distance > 1e-3
    eq = equilibrium(stack, lengths=res.best.commands, cables=CABLES)
    assert np.linalg.norm(eq.tip[:2] - made.tip[:2]) == pytest.approx(res.distance, abs=1e-12)


def test_cli_reach_with_friction_theta_and_all(setup, capsys):
    stack, _, path = setup
    made = equilibrium(stack, tensions=(1.5, 0.4), cables=CABLES)
    x, y, th = (repr(float(v)) for v in made.tip)
    assert main(["stack", "reach", "--design", str(path), "--target", x, y, "--theta", th,
                 "--grid", "12", "--all", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["reached"] and out["friction"]["friction"] == 0.1
    assert np.linalg.norm(np.array(out["tip"]) - made.tip) <= LAND
    assert out["solutions"] and all(s["reached"] for s in out["solutions"])
