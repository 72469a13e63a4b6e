"""The segment commands: JSON contract, tables, design files and error paths."""

import json
import math
import subprocess
import sys

import pytest

from tenstack.cli import main

PAPER = ["--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1", "--l2", "1"]
OPTIMUM = ["--h1", "0", "--h2", "2", "--h3", "0", "--l1", "2.5", "--l2", "0.5"]
CONTACT_KEYS = {"clearance", "alpha_contact", "contact_bodies", "contact_feature",
                "contact_point", "usable_range"}


def run(args, capsys):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_singularities_json_contract(capsys):
    code, out, err = run(["singularities", *PAPER, "--json"], capsys)
    assert code == 0 and err == ""
    data = json.loads(out)
    # the keys of before, unchanged, and where the bodies first touch
    assert set(data) == {"alpha_sing", "loop1", "loop2", *CONTACT_KEYS}
    assert data["alpha_sing"] == pytest.approx(math.pi / 4, abs=1e-15)
    assert data["loop1"] == sorted(data["loop1"]) and len(data["loop1"]) == 4
    assert data["loop2"] == pytest.approx(sorted(-x for x in data["loop1"]))


def test_singularities_certified_and_exact(capsys):
    code, out, _ = run(["singularities", *PAPER, "--json", "--certified", "--exact"], capsys)
    data = json.loads(out)
    assert code == 0
    for x, (lo, hi) in zip(data["loop1"], data["loop1_intervals"], strict=True):
        assert lo <= x <= hi
    assert "-pi/4" in data["loop1_exact"]


def test_singularities_table_shows_radians_and_degrees(capsys):
    code, out, _ = run(["singularities", *PAPER], capsys)
    assert code == 0
    assert "alpha_sing = 0.785398163397448 rad = 45 deg" in out


def test_energy_json_contract(capsys):
    code, out, _ = run(["energy", "--h1", "0", "--h2", "1", "--h3", "0", "--l1", "1", "--l2", "1",
                        "--json"], capsys)
    data = json.loads(out)
    assert code == 0
    assert {"alpha_sing", "home", "stable_up_to_singularity", "E_home", "E_sing",
            "total_energy", "free_length"} <= set(data)
    assert data["home"] == "stable" and data["stable_up_to_singularity"] is True
    code, out, _ = run(["energy", *PAPER[:-1], "0.5", "--json", "--free-length", "0.2"], capsys)
    data = json.loads(out)
    assert data["home"] == "unstable" and data["free_length"] == 0.2


def test_kinematics_alpha_and_rho(capsys):
    code, out, _ = run(["kinematics", *PAPER, "--alpha", "0.3", "--json"], capsys)
    data = json.loads(out)
    assert code == 0 and set(data["points"]) == {"a0", "a1", "a2", "b0", "c0", "d0", "d1", "d2"}
    code, out, _ = run(["kinematics", *PAPER, "--rho1", str(data["rho1"]), "--json"], capsys)
    back = json.loads(out)
    assert min(abs(a - 0.3) for a in back["alphas"]) < 1e-9
    code, out, _ = run(["kinematics", *PAPER, "--alpha", "30", "--deg", "--json"], capsys)
    assert json.loads(out)["alpha"] == pytest.approx(math.pi / 6)
    code, out, _ = run(["kinematics", *PAPER, "--rho2", "100", "--json"], capsys)
    assert json.loads(out)["alphas"] == []


def test_design_file_and_flag_override(tmp_path, capsys):
    f = tmp_path / "d.toml"
    f.write_text("[segment]\nh1 = 1.0\nh2 = 1.0\nh3 = 1.0\nl1 = 1.0\nlambda = 1.0\n"
                 "[springs]\nk1 = 2.0\nk2 = 2.0\nfree_length_ratio = 0.4\n")
    code, out, _ = run(["singularities", "--design", str(f), "--json"], capsys)
    assert code == 0 and json.loads(out)["alpha_sing"] == pytest.approx(math.pi / 4)
    code, out, _ = run(["singularities", "--design", str(f), "--h1", "0", "--h3", "0",
                        "--h2", "2", "--json"], capsys)
    assert json.loads(out)["alpha_sing"] == math.pi / 2
    code, out, _ = run(["energy", "--design", str(f), "--json"], capsys)
    assert code == 0


@pytest.mark.parametrize("args, word", [
    (["singularities", "--h1", "-1", *PAPER[2:]], "h1"),
    (["singularities", "--h1", "nan", *PAPER[2:]], "h1"),
    (["singularities", "--h1", "abc", *PAPER[2:]], "--h1"),
    (["singularities", *PAPER, "--bogus"], "--bogus"),
    (["singularities", "--h1", "1"], "--h2"),
    (["singularities", "--design", "/no/such/file.toml"], "not found"),
    (["energy", *PAPER, "--free-length-ratio", "2"], "free_length_ratio"),
    (["energy", *PAPER, "--free-length-ratio", "0.3", "--free-length", "1"], "not both"),
    (["energy", *PAPER, "--k1", "-3"], "k1"),
    (["kinematics", *PAPER], "exactly one"),
    (["kinematics", *PAPER, "--rho1", "-1"], "cable length"),
    (["kinematics", *PAPER, "--alpha", "inf"], "alpha"),
    (["singularities", *PAPER, "--clearance", "-1"], "--clearance"),
    (["kinematics", *PAPER, "--alpha", "0.1", "--clearance", "nan"], "--clearance"),
])
def test_bad_input_is_one_line_and_exit_2(args, word, capsys):
    code, out, err = run(args, capsys)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and word in lines[0] and "Traceback" not in err


@pytest.mark.parametrize("text, word", [
    ("[segment\nh1 = 1", "malformed TOML"),
    ("[segment]\nh1 = 1.0\nh2 = 1.0\nh3 = 1.0\nl1 = 1.0\n", "segment.l2"),
    ("[segment]\nh1 = 1.0\nh2 = 1.0\nh3 = 1.0\nl1 = 1.0\nl2 = 1.0\nh4 = 2\n", "h4"),
    ("[segment]\nh1 = 'one'\nh2 = 1.0\nh3 = 1.0\nl1 = 1.0\nl2 = 1.0\n", "h1"),
    ("[segmnet]\nh1 = 1.0\n", "segmnet"),
    ("[segment]\nh1 = 1.0\nh2 = 1.0\nh3 = 1.0\nl1 = 1.0\nl2 = -1.0\n", "l2"),
    ("[segment]\nh1 = 1.0\nh2 = 1.0\nh3 = 1.0\nl1 = 1.0\nl2 = 1.0\n[springs]\nk3 = 1\n", "k3"),
])
def test_malformed_design_files(tmp_path, capsys, text, word):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    code, out, err = run(["singularities", "--design", str(f)], capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and word in err


def test_console_script_exit_status():
    proc = subprocess.run([sys.executable, "-m", "tenstack", "singularities", "--h1", "x"],
                          capture_output=True, text=True, check=False)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr


@pytest.mark.parametrize("command", [
    ["singularities", *PAPER, "--json"],
    ["energy", *PAPER, "--json"],
    ["kinematics", *PAPER, "--rho1", "2.5", "--json"],
])
def test_single_design_commands_do_not_import_numba(command):
    code = ("import sys\nfrom tenstack.cli import main\nrc = main(sys.argv[1:])\n"
            "assert rc == 0, rc\nprint(sorted(m for m in sys.modules if 'numba' in m))")
    proc = subprocess.run([sys.executable, "-c", code, *command], capture_output=True,
                          text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.rstrip().splitlines()[-1] == "[]"


# ------------------------------------------------------------ contact


def test_singularities_report_the_first_contact(capsys):
    code, out, _ = run(["singularities", *PAPER, "--json", "--certified"], capsys)
    data = json.loads(out)
    root = 2 * math.atan(math.sqrt(7) - 2)     # eq. (10): d1 lands on a1
    assert data["alpha_contact"] == pytest.approx(root, abs=1e-15)
    lo, hi = data["alpha_contact_interval"]
    assert lo <= root <= hi
    assert data["contact_bodies"] == ["base", "plate"]
    assert set(data["contact_feature"].split(" on ")) == {"a1", "d1"}
    assert data["contact_point"] == pytest.approx([-1, 0], abs=1e-12)
    assert data["usable_range"] == data["alpha_sing"] == pytest.approx(math.pi / 4)
    code, out, _ = run(["singularities", *PAPER], capsys)
    assert code == 0
    assert "alpha_contact = 1.14676528730416 rad = 65.70481105 deg (base and plate" in out
    assert "usable range = min(alpha_sing, alpha_contact) = 0.785398163397448 rad = 45 deg" in out


def test_the_clearance_takes_effect_from_the_flag_and_the_design_file(tmp_path, capsys):
    _, out, _ = run(["singularities", *OPTIMUM, "--json"], capsys)
    free = json.loads(out)
    assert free["alpha_contact"] == free["usable_range"] == pytest.approx(math.pi / 2)
    _, out, _ = run(["singularities", *OPTIMUM, "--clearance", "0.05", "--json"], capsys)
    thick = json.loads(out)
    assert thick["clearance"] == 0.05
    assert thick["usable_range"] == thick["alpha_contact"] < math.pi / 2 - 0.01
    f = tmp_path / "d.toml"
    f.write_text("[segment]\nh1 = 0.0\nh2 = 2.0\nh3 = 0.0\nl1 = 2.5\nl2 = 0.5\n"
                 "[contact]\nclearance = 0.05\n")
    _, out, _ = run(["singularities", "--design", str(f), "--json"], capsys)
    assert json.loads(out)["alpha_contact"] == thick["alpha_contact"]
    _, out, _ = run(["energy", "--design", str(f), "--clearance", "0", "--json"], capsys)
    assert json.loads(out)["alpha_contact"] == free["alpha_contact"]


def test_energy_reports_contact_law_and_slack_springs(capsys):
    stable = ["--h1", "0", "--h2", "1", "--h3", "0", "--l1", "1", "--l2", "1"]
    _, out, _ = run(["energy", *stable, "--json"], capsys)
    lin = json.loads(out)
    assert CONTACT_KEYS | {"spring_law", "slack_spring1", "slack_spring2"} <= set(lin)
    assert lin["spring_law"] == "linear"
    (lo, hi), = lin["slack_spring1"]             # rho1 falls below l0 = 0.4 before alpha_sing
    assert hi == lin["usable_range"] and 0 < lo < hi
    assert lin["slack_spring2"] == [[-hi, -lo]]
    _, out, _ = run(["energy", *stable, "--spring-law", "tension-only", "--json"], capsys)
    ten = json.loads(out)
    assert ten["spring_law"] == "tension-only" and ten["E_sing"] < lin["E_sing"]
    _, out, _ = run(["energy", *stable, "--deg"], capsys)
    assert "30 deg" in out


def test_kinematics_says_whether_the_pose_is_feasible(capsys):
    _, out, _ = run(["kinematics", *PAPER, "--alpha", "1.0", "--json"], capsys)
    ok = json.loads(out)
    assert ok["feasible"] is True and ok["gap"] > 0 and len(ok["gap_bodies"]) == 2
    _, out, _ = run(["kinematics", *PAPER, "--alpha", "1.2", "--json"], capsys)
    bad = json.loads(out)
    assert bad["feasible"] is False and bad["gap"] < 0   # the plate crosses the base plate
    _, out, _ = run(["kinematics", *PAPER, "--alpha", "-1.2"], capsys)
    assert "not feasible" in out
    _, out, _ = run(["kinematics", *OPTIMUM, "--alpha", "88", "--deg", "--json"], capsys)
    assert json.loads(out)["feasible"] is True
    _, out, _ = run(["kinematics", *OPTIMUM, "--alpha", "88", "--deg", "--clearance", "0.05",
                     "--json"], capsys)
    assert json.loads(out)["feasible"] is False
