"""Every bad input is one line and exit 2, within bounded time, leaving no file.

Regression tests of the hardening issue's items 2-10 at the command line. The
cases that used to hang (or take minutes) run in a subprocess with a timeout,
so a regression fails instead of stopping the suite.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from tenstack.cli import main

UNIT = ["--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1", "--l2", "1"]


def one_line_error(err: str, message: str) -> None:
    assert err.count("\n") == 1 and err.startswith("tenstack: error: "), err
    assert message in err, err
    assert "Traceback" not in err and "Warning" not in err


def design(**kw: str) -> list[str]:
    values = {"h1": "1", "h2": "1", "h3": "1", "l1": "1", "l2": "1", **kw}
    return [x for k, v in values.items() for x in (f"--{k}", v)]


@pytest.mark.parametrize("args, message", [
    (["kinematics", *design(h2="1e308"), "--rho1", "2.5"], "h2 = 1e+308 is the largest length"),
    (["kinematics", *design(h2="1e200"), "--rho1", "2.5"], "h2 = 1e+200 is the largest length"),
    (["singularities", *design(h1="5e-324")], "h1 = 5e-324 is too small beside"),
    (["kinematics", *design(h1="1e40", h2="1e40", h3="1e40", l1="1e40", l2="1e40"), "--rho1",
      "1e-300"], "cable length 1e-300 is too small"),
    (["optimize", "--points", "100000", "--quiet"], "100,000,000,000,000,000,000 designs"),
    (["export", "mjcf", *UNIT, "--segments", "10000000", "--out", "m.xml"], "--segments"),
])
def test_what_used_to_hang_is_refused_at_once(tmp_path, args, message):
    r = subprocess.run([sys.executable, "-m", "tenstack", *args], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    one_line_error(r.stderr, message)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, message", [
    # 2, 6: the range policy, named
    (["energy", *design(l1="1e308")], "l1 = 1e+308 is the largest length"),
    (["energy", *design(h3="1e300"), "--json"], "h3 = 1e+300"),
    (["animate", "segment", *design(l1="1e308"), "--out", "a.gif"], "l1 = 1e+308"),
    (["singularities", *design(l2="1e-14")], "l2 = 1e-14 is too small"),
    (["energy", *UNIT, "--k1", "1e308"], "k1 must lie in [0, 1e+100]"),
    (["energy", *UNIT, "--free-length", "1e300"], "free_length must lie in"),
    # 8: validated before computing
    (["kinematics", *UNIT, "--alpha", "1e308", "--json"], "alpha must be finite with"),
    (["kinematics", *UNIT, "--alpha", "1e308", "--deg"], "alpha must be finite with"),
    # 3, 4: sizes and counts
    (["sweep", "--out", "s", "--points", "60000", "--quiet"],
     "12,960,000,000,000,000,000 designs"),
    (["sweep", "--out", "s", "--points", "100000000", "--quiet"], "--points must be at most"),
    (["export", "mjcf", *UNIT, "--segments", "100000", "--out", "m.xml"],
     "--segments must be a whole number in [1, 100], got 100000"),
    (["export", "mjcf", *UNIT, "--segments", "0", "--out", "m.xml"], "--segments"),
    (["animate", "stack", *UNIT, "--segments", "101", "--tensions-path", "1,0", "--out",
      "s.gif"], "--segments"),
    (["animate", "segment", *UNIT, "--frames", "100000000", "--out", "a.gif"], "--frames"),
    (["animate", "stack", *UNIT, "--frames", "100000", "--tensions-path", "1,0", "--out",
      "s.gif"], "--frames"),
    (["sweep", "--out", "s", "--points", "3", "--workers", "100000", "--quiet"], "--workers"),
    # 7: arithmetic in the axis syntax
    (["optimize", "--axis", "h2=1/0", "--quiet"], "divides by zero"),
    (["sweep", "--out", "s", "--axis", "h2=0:1/0:3", "--quiet"], "divides by zero"),
    # 9: mistakes accepted silently
    (["sweep", "--out", "s", "--axis", "foo=1", "--quiet"], "--axis foo: foo is not"),
    (["optimize", "--axis", "foo=1", "--quiet"], "--axis foo: foo is not"),
    (["optimize", "--link", "none", "--axis", "lambda=0.5", "--axis", "l2=1", "--axis",
      "h3=0", "--quiet"], "--axis lambda: lambda is not"),
    (["optimize", "--objective", "energy", "--target", "0.5", "--workspace-tol", "-1",
      "--quiet"], "--workspace-tol must be finite and >= 0, got -1.0"),
    (["optimize", "--objective", "energy", "--target", "0.5", "--workspace-tol", "nan",
      "--quiet"], "--workspace-tol must be finite and >= 0, got nan"),
    (["optimize", "--objective", "energy", "--target", "nan", "--quiet"], "--target"),
    (["optimize", "--tol", "-1", "--quiet"], "--tol must be finite and >= 0"),
    (["optimize", "--seed", "-1", "--method", "de", "--quiet"], "--seed"),
    # 10: refused before anything is written
    (["sweep", "--out", "s", "--axis", "h1=-1:1:3", "--quiet"], "h1 must be finite and >= 0"),
    (["explore", "--no-browser", "--port", "70000"], "--port"),
])
def test_bad_options_are_one_line(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    one_line_error(capsys.readouterr().err, message)
    assert list(tmp_path.iterdir()) == []


def _file(tmp_path, text: str) -> str:
    p = tmp_path.parent / f"{tmp_path.name}-design.toml"
    p.write_text(text, encoding="utf-8")
    return str(p)


SEG = "[segment]\nh1 = 1\nh2 = 1\nh3 = 1\nl1 = 1\n"


@pytest.mark.parametrize("text, command, message", [
    (SEG + "lambda = 1e308\n", ["energy"], "l2 = 1e+308 is the largest length"),
    (SEG + "l2 = 1\n[stack]\nscale = 1e200\n", ["export", "mjcf", "--out", "m.xml"],
     "scale 1e+200 over 3 segments"),
    (SEG + "l2 = 1\n[stack]\nsegments = 400\nscale = 10\n", ["export", "mjcf", "--out",
                                                              "m.xml"], "segments"),
    (SEG + "l2 = 1\n[stack]\nsegments = \"3\"\n", ["export", "mjcf", "--out", "m.xml"],
     "[stack]: segments must be a whole number"),
    ("[segment]\nh1=1\nh2=1\nh3=1\nl1=1\nl2=1\n[[stack.segment]]\nh1 = \"0.2\"\nh2 = 1\n"
     "h3 = 0.2\nl1 = 1\nl2 = 1\n", ["export", "mjcf", "--out", "m.xml"],
     "stack.segment[0]: h1 must be a number"),
    ("[segment]\nh1=1\nh2=1\nh3=1\nl1=1\nl2=1\n[[stack.segment]]\nh1 = true\nh2 = 1\n"
     "h3 = 0.2\nl1 = 1\nl2 = 1\n", ["export", "mjcf", "--out", "m.xml"],
     "stack.segment[0]: h1 must be a number"),
    ("[segment]\nh1=1\nh2=1\nh3=1\nl1=1\nl2=1\n[[stack.segment]]\nh1 = 0.2\nh2 = 1\n"
     "h3 = 0.2\nl1 = 1\nl2 = 1\nk1 = \"3\"\n", ["export", "mjcf", "--out", "m.xml"],
     "stack.segment[0]: k1 must be a number"),
    ("a = " + "[" * 5000 + "]" * 5000 + "\n", ["energy"], "nested too deeply"),
])
def test_bad_design_files_are_one_line(tmp_path, monkeypatch, capsys, text, command, message):
    path = _file(tmp_path, text)
    monkeypatch.chdir(tmp_path)
    assert main([*command, "--design", path]) == 2
    one_line_error(capsys.readouterr().err, message)
    assert list(tmp_path.iterdir()) == []


def test_a_fifo_given_as_design_is_refused_without_blocking(tmp_path):
    import os

    fifo = tmp_path / "d.toml"
    os.mkfifo(fifo)
    r = subprocess.run([sys.executable, "-m", "tenstack", "energy", "--design", str(fifo)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    one_line_error(r.stderr, "is not a regular file")


@pytest.mark.parametrize("manifest", ["null", "[1, 2]"])
def test_resume_of_a_manifest_that_is_not_an_object_is_one_line(tmp_path, monkeypatch, capsys,
                                                               manifest):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--out", "s", "--points", "3", "--quiet"]) == 0
    (tmp_path / "s" / "manifest.json").write_text(manifest)
    assert main(["sweep", "--out", "s", "--points", "3", "--quiet", "--resume"]) == 2
    one_line_error(capsys.readouterr().err, "is not a tenstack-sweep v1 manifest")


def test_the_corrected_sweep_runs_after_a_refused_one(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", "--out", "s", "--axis", "h1=-1:1:3", "--quiet"]) == 2
    assert main(["sweep", "--out", "s", "--axis", "h1=0:1:3", "--points", "3", "--quiet"]) == 0
    assert main(["sweep", "--out", "s", "--axis", "h1=0:1:3", "--points", "3", "--quiet",
                 "--resume"]) == 0
    capsys.readouterr()


def test_validators_for_the_stack_commands():
    """The checks cli/common.py offers the stack commands (item 8)."""
    from tenstack.cli.common import check_count, check_direction, check_numbers

    assert check_numbers("--tensions", (0.5, 0)) == (0.5, 0.0)
    assert check_numbers("--tip-moment", None) is None
    for values, message in (((float("inf"), 0.0), "--to must be finite, got inf 0.0"),
                            ((1e300,), "--to must lie within +-1e+100, got 1e+300"),
                            ((True, 1.0), "--to takes numbers")):
        with pytest.raises(ValueError, match=message.replace("+", r"\+")):
            check_numbers("--to", values)
    with pytest.raises(ValueError, match="--tensions must be >= 0"):
        check_numbers("--tensions", (-1.0, 0.0), nonnegative=True)
    with pytest.raises(ValueError, match="--direction must have a length of at least 1e-100"):
        check_direction("--direction", (1e-320, 0.0, 0.0))
    assert check_direction("--direction", (0.0, -1.0, 0.0)) == (0.0, -1.0, 0.0)
    with pytest.raises(ValueError, match=r"--steps must be a whole number in \[2, 1,000\]"):
        check_count("--steps", 10**8, 2, 1000)
