"""Design synthesis (issue 12): the chosen design meets what it claims, re-checked."""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.design.bending import lumen_excess
from tenstack.design.candidate import stack_for
from tenstack.io.designfile import load_design, stack_from_table
from tenstack.io.requirements import load_requirements
from tenstack.kinematics.bodies import stack_bodies
from tenstack.statics import compliance, equilibrium

SMALL = """
units = { length = "mm", force = "N", angle = "deg" }
[requirements]
tip_angle = 60
lumen_diameter = "3 cm"
tip_load = [0.0, -0.2]
min_margin = 0.01
min_stiffness = "50 N/m"
[search]
l1 = [4.0, 10.0]
h1 = [0.0, 3.0]
h2 = [3.0, 10.0]
h3 = [0.0, 3.0]
lambda = [0.8, 1.0]
k = [0.1, 1.0]
free_length_ratio = [0.3, 0.6]
segments = [2, 3]
[optimizer]
population = 8
generations = 2
seed = 3
polish = 0
"""


def design_once(tmp_path_factory: pytest.TempPathFactory, name: str, text: str
                ) -> tuple[Path, Path, dict[str, object]]:
    """``tenstack design`` once on the requirement file ``text``: its path, the
    output stem and the JSON summary (shared by the design test files)."""
    d = tmp_path_factory.mktemp(name)
    req = d / "req.toml"
    req.write_text(text)
    stem = d / "chosen"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["design", str(req), "--out", str(stem), "--json"]) == 0
    return req, stem, json.loads(buf.getvalue())


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("design")
    req = d / "req.toml"
    req.write_text(SMALL)
    outs = []
    for k in range(2):
        stem = d / f"run{k}"
        assert main(["design", str(req), "--out", str(stem), "--json"]) == 0
        outs.append(stem)
    return req, outs


def test_requirement_file_reads_units(run):
    req = load_requirements(run[0])
    assert req.tip_angle == pytest.approx(math.pi / 3, rel=1e-15)
    assert req.lumen_diameter == pytest.approx(30.0, rel=1e-15)  # "3 cm" in mm
    assert req.units.symbol("stiffness") == "N/mm"


def test_chosen_design_meets_every_claim_rechecked_from_rest(run, capsys):
    req_path, (stem, _) = run
    req = load_requirements(req_path)
    capsys.readouterr()
    design = load_design(stem.with_suffix(".toml"))
    assert design.extra["units"] == {"length": "mm", "force": "N"}
    front = (stem.parent / f"{stem.name}_front.csv").read_text().splitlines()
    tension = float(front[1].split(",")[8])
    stack = stack_from_table(design.segment, design.springs, design.extra["stack"])
    eq = equilibrium(stack, tensions=(tension, 0.0), tip_force=req.tip_load)
    assert eq.success and eq.stable and eq.feasible
    assert abs(eq.tip[2]) >= req.tip_angle - 1e-9
    assert abs(abs(eq.tip[2]) - req.tip_angle) <= 1e-9  # the smallest tension: on the angle
    assert eq.min_eigenvalue >= req.min_margin
    assert lumen_excess(stack, eq.alphas, eq.tip, req.lumen_diameter) <= 0
    assert req.min_stiffness == pytest.approx(0.05, rel=1e-15)  # "50 N/m" in N/mm
    c = compliance(stack, eq).compliance[:2, :2]
    assert 1.0 / np.linalg.norm(c, 2) >= req.min_stiffness


def test_same_seed_same_files(run):
    _, (a, b) = run
    for suffix in (".toml", "_front.csv", ".png"):
        pa = a.parent / f"{a.name}{suffix}"
        pb = b.parent / f"{b.name}{suffix}"
        assert pa.read_bytes() == pb.read_bytes(), suffix


def test_lumen_excess_matches_dense_sampling():
    stack = stack_for((6.0, 2.0, 5.0, 1.5, 0.9, 0.4, 0.4, 3))
    eq = equilibrium(stack, tensions=(0.6, 0.0))
    for diameter in (10.0, 30.0):
        exact = lumen_excess(stack, eq.alphas, eq.tip, diameter)
        bodies = stack_bodies(stack)
        pos = bodies.positions(eq.alphas)
        px, py = eq.tip[:2]
        cx = (px * px + py * py) / (2 * px)
        t = np.linspace(0, 1, 4001)[:, None, None]
        p, q = pos[bodies.edges[:, 0]], pos[bodies.edges[:, 1]]
        pts = p + t * (q - p)
        dist = np.abs(np.linalg.norm(pts - np.array([cx, 0.0]), axis=-1) - abs(cx))
        sampled = float(dist.max() - diameter / 2)
        assert exact >= sampled - 1e-12
        assert exact == pytest.approx(sampled, abs=1e-5)


@pytest.mark.parametrize(("text", "message"), [
    ("[requirements]\ntip_angle = 1.0\n", "lumen_diameter"),
    ('units = { length = "mm", force = "kg" }\n', "not a unit of force"),
    ("[requirements]\ntip_angle = 1\nlumen_diameter = 30\nfoo = 1\n", "unknown key"),
    ("[bogus]\n", "unknown table"),
])
def test_bad_requirement_files_are_one_line(tmp_path, capsys, text, message):
    path = tmp_path / "r.toml"
    path.write_text(text)
    assert main(["design", str(path), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not list(tmp_path.glob("x*"))


class _Reversed:
    """A backend that finishes tasks in reverse order (as a cluster may)."""

    threads_per_task = None
    remote = True

    def map_unordered(self, fn, args, keys):
        done = [(k, fn(*a)) for k, a in zip(keys, args, strict=True)]
        yield from reversed(done)


def test_backend_order_does_not_change_the_front(run):
    from tenstack.design.synthesis import synthesise

    req = load_requirements(run[0])
    here, there = synthesise(req), synthesise(req, _Reversed())
    assert [c.x for c in here.front] == [c.x for c in there.front]
    assert here.best == there.best


def test_cli_on_a_dask_cluster_writes_the_local_files(run, tmp_path, capsys):
    pytest.importorskip("distributed")
    import dask
    from distributed import LocalCluster

    req, (local, _) = run
    with dask.config.set({"temporary-directory": str(tmp_path)}), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=False, host="127.0.0.1",
                         protocol="tcp://", dashboard_address="127.0.0.1:0", silence_logs=50,
                         local_directory=str(tmp_path / "w")) as cluster:
        stem = tmp_path / "dask"
        assert main(["design", str(req), "--out", str(stem), "--json",
                     "--scheduler", cluster.scheduler_address]) == 0
    capsys.readouterr()
    for suffix in (".toml", "_front.csv"):
        assert (tmp_path / f"dask{suffix}").read_bytes() == \
            (local.parent / f"{local.name}{suffix}").read_bytes()


def test_a_ramp_ended_at_its_bracket_judges_as_the_whole_ramp(monkeypatch):
    """The ramp stops at the first row past the tip angle (``until``): every field of
    the judged design equals the one judged on all its rows, bit for bit (designs
    of the colon example's box that reach the angle cleanly, at rest, after a
    snap-through, after a row that is not stable and feasible, or never; in the
    last four the failed design reports its largest bend, found after the row
    the stop would take if it ignored that)."""
    from tenstack.design import candidate

    req = load_requirements(Path(__file__).parents[1] / "examples" / "colon.toml")
    designs = [(12.2979, 2.47719, 3.11828, 2.03264, 1.0, 0.05, 0.275516, 3),  # the chosen
               (12.375, 1.297, 6.046, 4.978, 0.868, 1.681, 0.438, 3),  # past it cleanly
               (6.38, 2.721, 7.809, 3.02, 0.906, 0.178, 0.207, 3),  # past it at rest
               (5.965, 3.779, 15.086, 4.71, 0.836, 0.742, 0.462, 3),  # ... and further on
               (7.148, 1.162, 11.985, 4.767, 0.824, 1.425, 0.407, 3),  # past after a snap
               (5.161, 4.863, 11.646, 4.103, 0.785, 1.268, 0.377, 3),  # past after a bad row
               (4.449, 3.592, 7.302, 4.405, 0.995, 1.036, 0.699, 3)]  # never past it
    short = [candidate.evaluate(req, x) for x in designs]
    calls: list[int] = []
    real = candidate.trajectory

    def whole(*args, until=None, **kw):
        calls.append(0 if until is None else 1)
        return real(*args, **kw)

    monkeypatch.setattr(candidate, "trajectory", whole)
    full = [candidate.evaluate(req, x) for x in designs]
    assert calls == [1] * len(designs)
    assert any(c.meets for c in short) and not all(c.meets for c in short)
    for a, b in zip(short, full, strict=True):
        assert repr(a) == repr(b)


def test_a_trajectory_until_keeps_the_rows_it_has():
    """``until`` ends a trajectory at the row it names; the rows before are the
    whole trajectory's, bit for bit."""
    from tenstack.statics import trajectory

    req = load_requirements(Path(__file__).parents[1] / "examples" / "colon.toml")
    stack = stack_for((12.2979, 2.47719, 3.11828, 2.03264, 1.0, 0.05, 0.275516, 3))
    cmds = np.column_stack([np.linspace(0.0, 1.0, 9), np.zeros(9)])
    seen: list[tuple[int, bool, int]] = []

    def until(i, alphas, tip, good, snaps):
        seen.append((i, good, snaps))
        return i == 4

    part = trajectory(stack, cmds, "tension", req.tip_load, until=until)
    whole = trajectory(stack, cmds, "tension", req.tip_load)
    assert [s[0] for s in seen] == [0, 1, 2, 3, 4]
    assert len(part.ok) == 5 and len(whole.ok) == 9
    assert np.array_equal(part.commands, cmds[:5])
    for name in ("alphas", "tips", "tensions", "lengths", "energy", "stable", "ok",
                 "radius", "feasible", "min_clearance"):
        assert np.array_equal(getattr(part, name), getattr(whole, name)[:5], equal_nan=True)
    assert [g for _, g, _ in seen] == list(whole.stable[:5])
