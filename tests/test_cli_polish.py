"""The command line as a newcomer meets it (issue 13, items 1, 3 and 4).

A missing optional module is one line naming the extra, exit 2, no file; the
top-level help lists every command in workflow order, none cut short; value
pairs take "T1 T2" or "T1,T2"; ``--version``; ``--lambda``; ``--deg`` leaves
the default ``--workspace-tol`` in radians and a failed search says what to
widen; single-segment commands import no numba (the stack commands run
its compiled potential, statics.model).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from tenstack import __version__
from tenstack.cli import COMMANDS, main

UNIT = ["--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1", "--l2", "1"]


def run_without(module: str, args: list[str], cwd) -> subprocess.CompletedProcess[str]:
    """``tenstack ARGS`` in a fresh process where ``module`` cannot be imported."""
    code = (f"import sys\nsys.modules[{module!r}] = None\nfrom tenstack.cli import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    return subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300, check=False)


@pytest.mark.parametrize("module, args, extra", [
    ("pyarrow", ["sweep", "--out", "sw", "--points", "3", "-q"], "scale"),
    ("distributed", ["sweep", "--out", "sw", "--points", "3", "--workers", "2", "-q"], "scale"),
    ("dask", ["optimize", "--points", "3", "--workers", "2", "-q"], "scale"),
    ("distributed", ["optimize", "--points", "3", "--scheduler", "tcp://127.0.0.1:1", "-q"],
     "scale"),
    ("dash", ["explore", "--no-browser"], "explore"),
    ("plotly", ["explore", "--no-browser"], "explore"),
])
def test_a_missing_optional_module_names_its_extra(tmp_path, module, args, extra):
    p = run_without(module, args, tmp_path)
    assert p.returncode == 2, p.stderr
    # (dash imports plotly: without plotly, dash itself is the module missing)
    named = ("dash", "plotly") if module == "plotly" else (module,)
    assert p.stderr in [f"tenstack: error: this needs the optional module {m!r}: "
                        f"pip install \"tenstack[{extra}]\"\n" for m in named]
    assert list(tmp_path.iterdir()) == []


def test_top_level_help_lists_every_command_in_workflow_order(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    lines = [line.split() for line in out.split("Commands:")[1].strip().splitlines()]
    assert [w[0] for w in lines] == list(COMMANDS)
    assert "..." not in out.split("Commands:")[1]
    for words in lines:
        assert " ".join(words[1:]) == COMMANDS[words[0]][1]


def test_every_command_in_the_table_is_registered_by_its_module():
    import importlib

    import typer

    from tenstack.cli import app
    for module in dict.fromkeys(m for m, _ in COMMANDS.values()):  # stable order
        importlib.import_module(f"tenstack.cli.{module}")
    group = typer.main.get_command(app)
    assert set(group.commands) == set(COMMANDS)  # type: ignore[attr-defined]


def test_version(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out == f"tenstack {__version__}\n"


STACK = ["stack", "equilibrium", "--h1", "0.2", "--h2", "1", "--h3", "0.2", "--l1", "1",
         "--l2", "0.8", "--json"]


def test_value_pairs_take_spaces_or_a_comma(capsys):
    outs = []
    for pair in (["--tensions", "0.6", "0.2"], ["--tensions", "0.6,0.2"],
                 ["--tensions=0.6,0.2"]):
        assert main([*STACK, *pair, "--tip-force", "0,-0.1"]) == 0
        outs.append(json.loads(capsys.readouterr().out))
    assert outs[0] == outs[1] == outs[2]
    assert outs[0]["tensions"] == [0.6, 0.2]


def test_pair_options_show_their_value_names(capsys):
    assert main(["stack", "equilibrium", "--help"]) == 0
    out = capsys.readouterr().out
    assert "--tensions T_left T_right" in out
    assert "<float, float>" not in out and "<float,float>" not in out


def test_a_malformed_pair_is_one_line(capsys):
    assert main([*STACK, "--tensions", "0.6,x"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tenstack: error: ") and err.count("\n") == 1


def test_lambda_sets_l2(capsys):
    assert main(["singularities", "--h1", "1", "--h2", "1", "--h3", "1", "--l1", "2",
                 "--lambda", "0.5", "--json"]) == 0
    by_lambda = json.loads(capsys.readouterr().out)
    assert main(["singularities", "--h1", "1", "--h2", "1", "--h3", "1", "--l1", "2",
                 "--l2", "1", "--json"]) == 0
    assert by_lambda == json.loads(capsys.readouterr().out)


@pytest.mark.parametrize("extra, message", [
    (["--l2", "1", "--lambda", "0.5"], "give --l2 or --lambda, not both"),
    (["--lambda", "0"], "--lambda must be finite and > 0"),
    (["--lambda", "nan"], "--lambda must be finite and > 0"),
])
def test_bad_lambda_is_one_line(capsys, extra, message):
    assert main(["singularities", "--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1",
                 *extra]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_lambda_from_the_command_line_with_l1_from_a_file(tmp_path, capsys):
    f = tmp_path / "d.toml"
    f.write_text("[segment]\nh1 = 1\nh2 = 1\nh3 = 1\nl1 = 2\nl2 = 2\n")
    assert main(["singularities", "--design", str(f), "--lambda", "0.5", "--json"]) == 0
    a = json.loads(capsys.readouterr().out)["alpha_sing"]
    assert main(["singularities", *UNIT[:6], "--l1", "2", "--l2", "1", "--json"]) == 0
    assert a == json.loads(capsys.readouterr().out)["alpha_sing"]


def test_deg_keeps_the_default_workspace_tolerance_in_radians(capsys):
    args = ["optimize", "--objective", "energy", "--points", "5", "--quiet", "--json"]
    assert main([*args, "--target", "0.6"]) == 0
    rad = json.loads(capsys.readouterr().out)
    assert main([*args, "--target", repr(0.6 * 180 / 3.141592653589793), "--deg"]) == 0
    deg = json.loads(capsys.readouterr().out)
    assert rad["grid"]["success"] and deg["grid"]["success"]
    assert rad["grid"]["best_value"] == pytest.approx(deg["grid"]["best_value"], rel=1e-12)


def test_a_failed_energy_search_says_what_to_widen(capsys):
    assert main(["optimize", "--objective", "energy", "--points", "5", "--quiet",
                 "--target", "60", "--deg", "--workspace-tol", "1e-9"]) == 1
    out = capsys.readouterr().out
    assert "grid search failed" in out and "widen --workspace-tol" in out
    assert "target 60 deg" in out


@pytest.mark.parametrize("args", [
    ["--help"],
    ["singularities", *UNIT],
    ["kinematics", *UNIT, "--alpha", "0.3"],
    ["energy", *UNIT],
])
def test_single_design_commands_import_no_numba(args):
    code = ("import sys\nfrom tenstack.cli import main\nrc = main(sys.argv[1:])\n"
            "print('numba' in sys.modules, file=sys.stderr)\nsys.exit(rc)\n")
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                       timeout=300, check=False)
    assert p.returncode == 0, p.stderr
    assert p.stderr.strip().splitlines()[-1] == "False"


def test_a_compiled_stage_at_zero_says_it_is_compiling():
    from rich.progress import Progress

    from tenstack.cli.common import COMPILE_NOTE_AFTER, CompileNote

    now = [0.0]
    bar = Progress(CompileNote(), get_time=lambda: now[0], disable=True)
    kernels = bar.add_task("grid search", total=10, kernels=True)
    plain = bar.add_task("figures", total=10)
    note = CompileNote()
    task = {t.id: t for t in bar.tasks}
    assert note.render(task[kernels]).plain == ""          # not yet: a warm cache is fast
    now[0] = COMPILE_NOTE_AFTER + 1.0
    assert note.render(task[kernels]).plain == "compiling kernels (first run only)"
    assert note.render(task[plain]).plain == ""
    bar.update(kernels, completed=1)
    assert note.render(task[kernels]).plain == ""


def test_pareto_writes_the_front_as_csv_and_figure(tmp_path, capsys):
    stem = tmp_path / "front"
    assert main(["optimize", "--objective", "pareto", "--points", "5", "--axis", "l1=1",
                 "--quiet", "--out", str(stem), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["files"] == [f"{stem}.csv", f"{stem}.png", f"{stem}.pdf"]
    lines = (tmp_path / "front.csv").read_text().splitlines()
    header = lines[0].split(",")
    a = [float(r.split(",")[header.index("alpha_sing")]) for r in lines[1:]]
    assert len(a) == out["grid"]["optimal_count"] and min(a) > 0     # no degenerate design
    assert (tmp_path / "front.png").read_bytes().startswith(b"\x89PNG")


def test_out_is_only_for_the_pareto_front(tmp_path, capsys):
    assert main(["optimize", "--points", "3", "--quiet", "--out", str(tmp_path / "x")]) == 2
    assert "--out is for --objective pareto" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def _leaves() -> list[list[str]]:
    import importlib

    import typer

    from tenstack.cli import app
    for module in dict.fromkeys(m for m, _ in COMMANDS.values()):  # stable order
        importlib.import_module(f"tenstack.cli.{module}")
    out: list[list[str]] = []

    def walk(cmd, path):
        subs = getattr(cmd, "commands", None)
        if subs is None:
            out.append(path)
        else:
            for name, sub in subs.items():
                walk(sub, [*path, name])

    walk(typer.main.get_command(app), [])
    return out


@pytest.mark.parametrize("path", _leaves(), ids=" ".join)
def test_every_option_of_several_values_shows_their_names(path, capsys):
    assert main([*path, "--help"]) == 0
    out = capsys.readouterr().out
    assert "<float, float" not in out and "<int, int" not in out and "<float," not in out
    assert not re.search(r"<\w+>\.\.\.", out)
