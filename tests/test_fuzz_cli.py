"""Fuzzing the command line: random option values never give a traceback.

Every example runs ``python -m tenstack`` in a subprocess in an empty folder,
with a value drawn for one option of one command -- finite, huge, tiny,
subnormal, non-finite, negative, text, arithmetic -- and asserts what the
project promises of bad input: exit 0 or 2, at most one line on stderr (none
with a traceback or a numpy warning), no file left behind by a refused
command (and never a temporary), all within a time bound.

CI runs a few dozen examples with a fixed seed (the ``tenstack`` profile of
conftest.py); ``HYPOTHESIS_PROFILE=fuzz python -m pytest tests/test_fuzz_cli.py``
runs two thousand random ones.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

#: Seconds one command may take (the slowest valid one here takes ~5 s).
TIME_BOUND = 60
#: Examples: a few in CI (each is a subprocess, ~1-2 s); the fuzz profile's many by hand.
EXAMPLES = 2000 if os.environ.get("HYPOTHESIS_PROFILE") == "fuzz" else 20

NUMBERS = st.one_of(
    st.sampled_from(["0", "-0", "1", "-1", "0.5", "2", "1e-13", "1e-320", "5e-324", "1e50",
                     "1e51", "1e100", "1e200", "1e308", "1e309", "-1e308", "nan", "inf",
                     "-inf", "NaN", "1/0", "0/0", "1/3", "3/2", "1e-50", "2e-51", "x", "",
                     " ", "--", "1,2", "0x10", "1_000", "١", "1e", "9" * 400]),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10**30, 10**30).map(str),
    st.text(alphabet="0123456789.eE+-/:()[]x ", max_size=12),
)

UNIT = {"h1": "1", "h2": "1", "h3": "1", "l1": "1", "l2": "1"}


def _design_args(over: dict[str, str]) -> list[str]:
    values = {**UNIT, **over}
    return [x for k, v in values.items() for x in (f"--{k}", v)]


@st.composite
def commands(draw: st.DrawFn) -> list[str]:
    value = draw(NUMBERS)
    kind = draw(st.sampled_from(["singularities", "energy", "kinematics-alpha",
                                 "kinematics-rho", "optimize", "sweep", "export", "axis",
                                 "stack"]))
    name = draw(st.sampled_from(sorted(UNIT)))
    if kind == "singularities":
        return ["singularities", *_design_args({name: value}), "--json"]
    if kind == "energy":
        option = draw(st.sampled_from([name, "k1", "k2", "free-length-ratio", "free-length",
                                       "clearance"]))
        over = {name: value} if option == name else {}
        extra = [] if option == name else [f"--{option}", value]
        return ["energy", *_design_args(over), *extra, "--json"]
    if kind == "kinematics-alpha":
        return ["kinematics", *_design_args({}), "--alpha", value, "--json"]
    if kind == "kinematics-rho":
        over = {name: value} if draw(st.booleans()) else {}
        rho = "2.5" if over else value
        return ["kinematics", *_design_args(over), "--rho1", rho, "--json"]
    if kind == "optimize":
        option = draw(st.sampled_from(["points", "workspace-tol", "tol", "target", "seed",
                                       "chunk-size", "k", "free-length-ratio"]))
        # a valid --points asks for points^4 designs: keep it to what runs in seconds
        if option == "points" and value.strip().isdigit() and 30 < int(value) < 10**4:
            value = str(10**4 + int(value))
        base = ["optimize", "--quiet", "--points", "5", "--json"]
        if option in ("workspace-tol", "target"):
            base += ["--objective", "energy", "--axis", "l1=1"]
            if option == "workspace-tol":
                base += ["--target", "0.5"]
        return [*base, f"--{option}", value]
    if kind == "sweep":
        option = draw(st.sampled_from(["points", "chunk-size", "timeout", "workers", "k1"]))
        if option == "points" and value.strip().isdigit() and 30 < int(value) < 10**4:
            value = str(10**4 + int(value))
        if option in ("workers", "timeout") and value.strip().isdigit():
            return ["sweep", "--out", "s", "--quiet", "--points", "3", "--workers", "0"]
        return ["sweep", "--out", "s", "--quiet", "--points", "3", f"--{option}", value]
    if kind == "export":
        option = draw(st.sampled_from([name, "segments", "clearance", "k1"]))
        over = {name: value} if option == name else {}
        extra = [] if option == name else [f"--{option}", value]
        return ["export", "mjcf", *_design_args(over), *extra, "--out", "m.xml"]
    if kind == "axis":
        spec = draw(st.sampled_from(["{n}={v}", "{n}={v}:1:3", "{n}=0:{v}:3", "{n}=({v},2]:3",
                                     "{n}=0:1:{v}", "lambda={v}"]))
        return ["sweep", "--out", "s", "--quiet", "--points", "3", "--axis",
                spec.format(n=name, v=value)]
    option = draw(st.sampled_from(["segments", "tensions", "tip-moment", "tip-force"]))
    args = {"segments": [value], "tensions": [value, "0"], "tip-moment": [value],
            "tip-force": [value, "0"]}[option]
    extra = [] if option == "tensions" else ["--tensions", "0.1", "0"]
    return ["stack", "equilibrium", *_design_args({}), f"--{option}", *args, *extra]


@pytest.mark.slow
@settings(max_examples=EXAMPLES)
@given(commands())
def test_random_option_values_are_answered_or_refused_in_one_line(argv):
    with tempfile.TemporaryDirectory(prefix="tenstack-fuzz-") as d:
        folder = Path(d)
        r = subprocess.run([sys.executable, "-m", "tenstack", *argv], cwd=folder,
                           capture_output=True, text=True, timeout=TIME_BOUND,
                           env={**os.environ, "PYTHONWARNINGS": "default"})
        left = sorted(p.name for p in folder.iterdir())
        assert r.returncode in (0, 2), (argv, r.returncode, r.stderr[-2000:])
        assert "Traceback" not in r.stderr and "Warning" not in r.stderr, (argv, r.stderr)
        assert r.stderr.count("\n") <= 1, (argv, r.stderr)
        if r.returncode == 2:
            assert r.stderr.startswith("tenstack: error: "), (argv, r.stderr)
            assert left == [], (argv, left)
        assert not [n for n in left if n.startswith(".")], (argv, left)
