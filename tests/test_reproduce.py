"""The reproduction: every promised file, computed verdicts, idempotence, the CLI."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from tenstack.cli import main
from tenstack.design.optimize import grid_search, tie_break
from tenstack.design.space import paper_space
from tenstack.paper import claims as cl
from tenstack.paper import equations as eqm
from tenstack.paper import reproduce as rep
from tenstack.paper.lambda_study import SMALLEST_L1
from tenstack.paper.results import Claim, LambdaStudy, PaperResults

SMALL = rep.Config(grid_points=7, lambdas=6, study_points=(3, 11, 61), samples_per_lambda=3)
FILES = ["results.json", "lambda_study.csv", "report.md", "report.html"] + [
    f"{n}.{ext}" for n in ("fig1_stack", "fig2_singular", "fig3_energy", "fig4_lambda",
                           "fig5_contact") for ext in ("png", "pdf")]


@pytest.fixture(scope="module")
def results() -> PaperResults:
    return rep.compute(SMALL)


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory, results: PaperResults) -> Path:
    out = tmp_path_factory.mktemp("repro")
    rep.write_outputs(results, out)
    return out


def test_writes_every_promised_file(written: Path) -> None:
    assert sorted(p.name for p in written.iterdir()) == sorted(FILES)
    for name in FILES:
        assert (written / name).stat().st_size > 0
    assert (written / "fig1_stack.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (written / "fig4_lambda.pdf").read_bytes()[:5] == b"%PDF-"
    data = json.loads((written / "results.json").read_text())
    assert data["claims"] and data["equations"]


def test_html_is_self_contained(written: Path) -> None:
    page = (written / "report.html").read_text()
    assert page.count("src='data:image/png;base64,") == 5
    assert "http://" not in page and "https://" not in page and ".png'" not in page


def test_report_lists_every_equation_and_claim(results: PaperResults, written: Path) -> None:
    eqs = [e.equation for e in results.equations]
    assert eqs == [f"({i})" for i in range(1, 14)]
    md = (written / "report.md").read_text()
    for e in eqs:
        assert f"| {e} |" in md
    for c in results.claims:
        assert f"| ({c.id}) |" in md
        assert c.verdict in ("reproduced", "differs", "partly")
    assert "h2 = 2" in md    # the report says what "l2 = 2" must mean


def test_model_matches_the_printed_equations(results: PaperResults) -> None:
    for e in results.equations:
        assert e.verdict == "reproduced", e


def test_equation_verdicts_are_computed(monkeypatch: pytest.MonkeyPatch) -> None:
    real = eqm.rho_squared
    monkeypatch.setattr(eqm, "rho_squared", lambda *a, **k: real(*a, **k) + 1e-6)
    verdicts = {e.equation: e.verdict for e in eqm.check_equations()}
    assert verdicts["(7)"] == verdicts["(8)"] == verdicts["(9)"] == "differs"
    assert verdicts["(4)"] == "reproduced"


def _claims(results: PaperResults, study: LambdaStudy) -> dict[str, Claim]:
    return {c.id: c for c in cl.evaluate_claims(results.search, study, SMALL)}


def _set_total_energy(study: LambdaStudy, rule: str, e_t: Callable[[float], float]
                      ) -> LambdaStudy:
    """The study with E_t of every ``rule`` design set to ``e_t(lambda)``."""
    rows = []
    for row in study.rows:
        d = row.designs[rule]
        d = replace(d, report=replace(d.report, total_energy=e_t(row.lambda_)))
        rows.append(replace(row, designs={**row.designs, rule: d}))
    return replace(study, rows=tuple(rows))


def test_claim_verdicts_follow_the_numbers(results: PaperResults) -> None:
    study = results.lambda_study
    base = _claims(results, study)
    assert base["iii"].verdict == "differs"          # E(pi/2) - E(0) varies with lambda
    # make E_t decrease everywhere and E(a_s) - E(0) constant: the verdicts must flip
    rows = []
    for i, row in enumerate(study.rows):
        d = row.designs["largest_l1"]
        d = replace(d, report=replace(d.report, total_energy=10.0 - i), delta_E=4.0)
        rows.append(replace(row, designs={**row.designs, "largest_l1": d}))
    study = replace(study, rows=tuple(rows))
    flipped = _claims(results, study)
    assert flipped["iii"].verdict == "reproduced"
    assert flipped["iv"].verdict == "reproduced"
    # an unstable optimal design must break claim (ii)
    row0 = study.rows[0]
    s0 = replace(row0.optimal_sample[0],
                 report=replace(row0.optimal_sample[0].report, home="unstable"))
    row0 = replace(row0, optimal_sample=(s0, *row0.optimal_sample[1:]))
    study = replace(study, rows=(row0, *study.rows[1:]))
    assert _claims(results, study)["ii"].verdict == "differs"


def test_claims_v_and_vi_follow_the_numbers(results: PaperResults) -> None:
    study = results.lambda_study
    assert cl.total_energy_minimal_at_1(study).verdict != "reproduced"
    # E_t smallest at lambda = 1 under one rule: partly; under every rule: reproduced
    one = _set_total_energy(study, "largest_l1", lambda lam: 2.0 - lam)
    assert cl.total_energy_minimal_at_1(one).verdict == "partly"
    every = one
    for rule in study.rules:
        every = _set_total_energy(every, rule, lambda lam: 2.0 - lam)
    assert cl.total_energy_minimal_at_1(every).verdict == "reproduced"
    assert cl.alpha_range_half_pi(results.search, SMALL.tol).verdict == "reproduced"
    off = replace(results.search, global_=replace(results.search.global_, value=1.5))
    assert cl.alpha_range_half_pi(off, SMALL.tol).verdict == "differs"


def test_optimum_and_lambda_study(results: PaperResults) -> None:
    assert results.search.grid.best_value == pytest.approx(math.pi / 2, abs=1e-9)
    assert results.search.agree
    for row in results.lambda_study.rows:
        assert row.alpha_sing_max == pytest.approx(math.pi / 2, abs=1e-9)
        assert row.ranges["h1"] == (0.0, 0.0)
        # the refined edge of the band is the closed form (1 + lambda) / (2 lambda)
        if not row.l1_sup_clipped_by_bound:
            assert row.l1_sup == pytest.approx(row.l1_sup_closed_form, rel=1e-9)
        assert row.l1_grid_max <= row.l1_sup
        d = row.designs["largest_l1"]
        assert d.report.alpha_sing == pytest.approx(math.pi / 2, abs=1e-6)


def test_study_uses_the_grid_search_tie_break() -> None:
    space = paper_space({"h1": 3, "h2": 5, "l1": 9, "lambda": 3})
    r = grid_search(space, keep=10**7)
    j = tie_break(r.optimal)                       # the default rule: as grid_search chose
    assert {k: float(r.optimal[k][j]) for k in r.best} == r.best
    k = tie_break(r.optimal, SMALLEST_L1)
    assert r.optimal["l1"][k] == r.optimal["l1"].min()
    at_min = r.optimal["l1"] == r.optimal["l1"].min()
    assert r.optimal["h2"][k] == r.optimal["h2"][at_min].max()


def test_results_json_is_the_typed_results(results: PaperResults, written: Path) -> None:
    data = json.loads((written / "results.json").read_text())
    assert data == json.loads(json.dumps(results.as_dict()))
    assert sorted(data) == ["claims", "config", "contact", "energy_examples", "equations",
                            "lambda_study", "search", "singular_example", "tenstack", "units"]
    row = data["lambda_study"]["rows"][0]
    assert row["lambda"] == results.lambda_study.rows[0].lambda_
    assert "global" in data["search"] and "global" in data["claims"][5]["computed"]
    assert set(row["optimal_sample"][0]) == {"h1", "h2", "h3", "l1", "l2", "alpha_sing", "home",
                                             "stable_up_to_singularity", "delta_E",
                                             "total_energy"}


def test_figures_touch_no_global_state(tmp_path: Path) -> None:
    """Drawing and saving the paper figures selects no backend, uses no pyplot,
    sets no environment variable, and writes a fixed PDF date."""
    code = (
        "import os, sys, pathlib\n"
        "from tenstack.paper.figures import figure_stack, FIG1_SEGMENT\n"
        "from tenstack.model.segment import Segment\n"
        "from tenstack.plotting import mpl\n"
        "env = dict(os.environ)\n"
        f"mpl.save(figure_stack(Segment(*FIG1_SEGMENT)), pathlib.Path({str(tmp_path)!r}) / 'f')\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
        "assert dict(os.environ) == env, 'environment changed'\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "SOURCE_DATE_EPOCH")}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    pdf = (tmp_path / "f.pdf").read_bytes()
    assert b"/CreationDate (D:19700101000000Z)" in pdf
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_idempotent_byte_for_byte(results: PaperResults, tmp_path: Path) -> None:
    rep.write_outputs(results, tmp_path, figures=True)
    first = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    rep.write_outputs(results, tmp_path, figures=True)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == first
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp files


@pytest.mark.slow
def test_compute_is_deterministic(results: PaperResults) -> None:
    again = rep.compute(SMALL)
    assert json.dumps(again.as_dict(), sort_keys=True) == json.dumps(results.as_dict(),
                                                                     sort_keys=True)


def test_csv_has_one_line_per_lambda(written: Path, results: PaperResults) -> None:
    lines = (written / "lambda_study.csv").read_text().splitlines()
    assert len(lines) == 1 + SMALL.lambdas
    head = lines[0].split(",")
    lam = [float(x.split(",")[0]) for x in lines[1:]]
    np.testing.assert_allclose(lam, results.lambda_study.lambdas)
    assert "largest_l1.total_energy" in head


def test_cli_reproduce_small(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r"
    code = main(["reproduce", "--out", str(out), "--grid-points", "5", "--lambdas", "4",
                 "--l1-points", "31", "--no-figures", "--json"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert {c["id"] for c in summary["claims"]} == {"i", "ii", "iii", "iv", "v", "vi", "vii"}
    assert (out / "report.html").exists() and (out / "results.json").exists()


def test_cli_bad_input_one_line_exit_2(tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["reproduce", "--out", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    out = tmp_path / "new"
    assert main(["reproduce", "--out", str(out), "--grid-points", "1"]) == 2
    assert not out.exists()                                     # nothing half-written


def test_cli_optimize(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    csv = tmp_path / "opt.csv"
    assert main(["optimize", "--points", "7", "--method", "both", "--json", "--csv",
                 str(csv), "-q"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["agree"] and out["grid"]["ranges"]["h1"] == [0.0, 0.0]
    rows = csv.read_text().splitlines()
    assert rows[0].startswith("h1,h2,l1,lambda") and len(rows) == 1 + out["grid"][
        "optimal_count"]
    assert main(["optimize", "--axis", "l1=(0,4.5]:5", "--axis", "h1=0", "--points", "5",
                 "-q", "--json"]) == 0
    fixed = json.loads(capsys.readouterr().out)
    assert fixed["grid"]["space"]["size"] == 125
    for bad in (["--axis", "h1=2:1"], ["--link", "h3=nope"], ["--objective", "energy"],
                ["--method", "x"]):
        assert main(["optimize", "-q", *bad]) == 2
    capsys.readouterr()


# ------------------------------------------------------------ contact


def test_contact_facts_are_computed(results: PaperResults) -> None:
    ct = results.contact
    u = ct.unit_design
    assert u.holds
    zero = sorted(p.alpha for p in u.roots if p.zero_length)
    assert zero == pytest.approx([-2.717561614099053, 1.146765287304156], abs=1e-12)
    assert u.contact.alpha == pytest.approx(1.146765287304156, abs=1e-15)
    assert [m for _a, m in u.zero_length] == [2, 2]     # double roots of rho1^2
    far = min(u.roots, key=lambda p: p.alpha)
    assert not far.feasible and far.gap < 0              # beyond the first contact
    assert ct.optimum.holds and ct.optimum.uncut == ct.optimum.checked > 0
    assert all(c.alpha == math.pi / 2 for c in ct.optimum.certified.values())
    free, thick = ct.searches
    assert free.clearance == 0 and thick.clearance == ct.clearance == SMALL.clearance
    assert free.best_value == thick.best_value == pytest.approx(math.pi / 2, abs=1e-15)
    assert thick.optimal_count < free.optimal_count
    assert free.global_.value == pytest.approx(math.pi / 2, abs=1e-6)


def test_contact_lambda_study_edges(results: PaperResults) -> None:
    c = f"{SMALL.clearance:g}"
    for row in results.contact.rows:
        lam = row.lambda_
        assert row.edge_checked[c] and row.edge_checked["0"]
        assert row.l1_sup[c] == pytest.approx((2 - SMALL.clearance) / (1 + lam), rel=1e-15)
        assert row.ranges[c]["l1"][1] <= row.l1_sup[c] <= row.ranges["0"]["l1"][1] + 1e-12 \
            or row.l1_sup[c] <= row.l1_sup["0"]
        assert row.usable_max[c] == pytest.approx(math.pi / 2, abs=1e-12)
        assert row.widest_usable[c] == pytest.approx(math.pi / 2, abs=1e-6)
        # the widest design of Fig. 4 lands its plate on the base plate: it loses pi/2
        assert row.paper_designs_usable[c]["largest_l1"] < math.pi / 2 - 1e-6


def test_contact_notes_never_touch_a_verdict(results: PaperResults) -> None:
    plain = cl.evaluate_claims(results.search, results.lambda_study, results.config)
    noted = {c.id for c in results.claims if c.note}
    assert noted == {"i", "iv", "v", "vi"}
    for a, b in zip(plain, results.claims, strict=True):
        assert replace(b, note="") == a


def test_contact_section_in_the_report(written: Path, results: PaperResults) -> None:
    md = (written / "report.md").read_text()
    assert "## Contact between the bodies (not in the paper)" in md
    assert "![fig5_contact](fig5_contact.png)" in md
    for f in results.contact.findings:
        assert f in md
    data = json.loads((written / "results.json").read_text())
    assert data["config"]["clearance"] == SMALL.clearance
    assert data["contact"]["unit_design"]["holds"] is True
    assert "note" in data["claims"][0] and "note" not in data["claims"][1]


def test_cli_reproduce_refuses_a_bad_clearance(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", "--out", str(tmp_path / "x"), "--clearance", "-1"]) == 2
    assert "clearance" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_cli_optimize_usable_range(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["optimize", "--objective", "usable", "--clearance", "0.05", "--points", "5",
                 "--method", "both", "--json", "-q"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["objective"] == "usable_range" and out["agree"]
    assert out["grid"]["clearance"] == out["global"]["clearance"] == 0.05
    assert out["grid"]["best_value"] == pytest.approx(math.pi / 2, abs=1e-12)
    assert main(["optimize", "--objective", "usable", "--points", "5", "-q"]) == 0
    assert "usable range max (clearance 0)" in capsys.readouterr().out
    assert main(["optimize", "--objective", "usable", "--clearance", "-1", "-q"]) == 2
    assert "clearance" in capsys.readouterr().err
