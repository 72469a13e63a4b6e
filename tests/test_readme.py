"""The README is a test: its Python runs as printed, and every command it shows
runs, its output compared with the one printed where that is deterministic.

Commands come from the ``sh`` blocks (each line, ``\\`` continuations joined,
``#`` comments dropped) and from the console blocks (lines ``$ tenstack ...``,
followed by the output shown). A shown output matches when its lines appear in
the real one in order, with runs of blanks as one blank, ``...`` standing for
anything and the run time of ``reproduce`` free. :data:`HOW` says, for the few
commands that do not simply run, what is done instead; a new README command
must appear there or run as shown, so the README cannot drift from the CLI.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"

#: Commands not run as printed -> the arguments run instead, or None (with why).
HOW: dict[str, list[str] | str] = {
    # the set-up commands: what CI (.ci/run) itself runs on a fresh clone
    'pip install -e . && tenstack reproduce': "set-up: .ci/run installs; `reproduce` runs below",
    'pip install -e ".[test]" && python -m pytest': "set-up: .ci/run runs exactly this",
    'pip install -e ".[docs]" && mkdocs serve': "tests/test_docs.py builds the site (strict)",
    # 10^8 designs take tens of seconds: the same command on a small grid
    "tenstack sweep --out sweep-100 --points 100 --energy":
        ["sweep", "--out", "sweep-100", "--points", "6", "--energy", "-q"],
    "tenstack sweep --out sweep-100 --points 100 --energy --resume":
        ["sweep", "--out", "sweep-100", "--points", "6", "--energy", "--resume", "-q"],
    "tenstack sweep --out big --points 100 --scheduler tcp://HOST:8786":
        "needs a Dask scheduler at HOST; tests/test_distributed.py runs one",
    "tenstack sweep --out big --points 100 --workers 2":
        ["sweep", "--out", "big", "--points", "6", "--workers", "2", "-q"],
    # a server that runs until stopped: tests/test_explorer.py drives it
    "tenstack explore": "a server; tests/test_explorer.py drives it in a browser",
}


def fenced_blocks(text: str) -> list[tuple[str, str]]:
    """(info string, body) of every fenced block of a Markdown text, in order."""
    blocks, info, body = [], None, []
    for line in text.splitlines():
        if info is None and line.startswith("```"):
            info, body = line[3:].strip(), []
        elif info is not None and line.startswith("```"):
            blocks.append((info, "\n".join(body) + "\n"))
            info = None
        elif info is not None:
            body.append(line)
    return blocks


def _blocks(kind: str) -> list[str]:
    return [body for info, body in fenced_blocks(README.read_text()) if info == kind]


def shell_commands() -> list[str]:
    """Every command of the ``sh`` blocks, continuations joined, comments dropped."""
    out = []
    for block in _blocks("sh"):
        for line in block.replace("\\\n", " ").splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line and not line.startswith("#"):
                out.append(" ".join(line.split()))
    return out


def console_commands() -> list[tuple[str, list[str]]]:
    """Every ``$ command`` of the console blocks with the output lines shown after it."""
    out: list[tuple[str, list[str]]] = []
    for block in _blocks(""):
        lines = block.replace("\\\n", " ").splitlines()
        for line in lines:
            if line.startswith("$ "):
                cmd = re.sub(r"\s+#.*$", "", line[2:]).strip()
                out.append((" ".join(cmd.split()), []))
            elif out and line.strip():
                out[-1][1].append(line)
    return out


def _norm(text: str) -> str:
    """Text without table rules and with every run of blanks one blank, so that a
    table cell wrapped over lines reads as one line (as the README shows it)."""
    text = re.sub(r"in \d+(\.\d+)? s\b", "in N s", text)   # reproduce's run time
    text = re.sub("[\u2500-\u257f]", " ", text)               # box drawing
    return re.sub(r"\s+", " ", text)


def assert_shown(shown: list[str], actual: str) -> None:
    """Each shown line's fragments (split at "...") occur in ``actual``, in order."""
    text, pos = _norm(actual), 0
    for line in shown:
        for piece in _norm(line).split("..."):
            piece = piece.strip()
            if not piece:
                continue
            at = text.find(piece, pos)
            assert at >= 0, f"README shows {piece!r}, not found after:\n{text[pos:pos + 2000]}"
            pos = at + len(piece)


def run(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "tenstack", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600, check=False)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder with the README's relative paths (examples/) in place."""
    d = tmp_path_factory.mktemp("readme")
    (d / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    return d


def test_python_examples_run():
    blocks = _blocks("python")
    assert blocks
    for block in blocks:
        exec(compile(block, str(README), "exec"), {})


def test_every_exception_is_still_in_the_readme():
    shown = set(shell_commands()) | {c for c, _ in console_commands()}
    assert set(HOW) <= shown, set(HOW) - shown


def test_design_file_examples_load_and_run(tmp_path: Path):
    """The README's TOML blocks are design files every command reads (the second,
    the segments one by one, under the first one's [segment] table)."""
    blocks = _blocks("toml")
    assert len(blocks) == 2
    segment = blocks[0].split("[springs]")[0]
    for i, text in enumerate([blocks[0], segment + blocks[1]]):
        f = tmp_path / f"design{i}.toml"
        f.write_text(text)
        p = run(["stack", "equilibrium", "--design", str(f), "--tensions", "0.1", "0",
                 "--json"], tmp_path)
        assert p.returncode == 0, p.stderr
        assert '"success": true' in p.stdout


def _cases() -> list[tuple[str, list[str] | None, list[str]]]:
    cases: list[tuple[str, list[str] | None, list[str]]] = []
    for cmd, shown in [*((c, []) for c in shell_commands()), *console_commands()]:
        how = HOW.get(cmd)
        if isinstance(how, str):
            continue
        if how is None:
            words = shlex.split(cmd)
            assert words[0] == "tenstack", f"README command not run by this test: {cmd}"
            how = words[1:]
        cases.append((cmd, how, shown))
    return cases


@pytest.mark.slow
@pytest.mark.parametrize("cmd, args, shown", _cases(), ids=[c for c, _, _ in _cases()])
def test_readme_command(workdir: Path, cmd: str, args: list[str], shown: list[str]):
    p = run(args, workdir)
    expect_failure = any(line.startswith("tenstack: error:") for line in shown)
    if expect_failure:
        assert p.returncode == 2 and p.stdout == "", (cmd, p.stdout, p.stderr)
        assert_shown(shown, p.stderr)
    else:
        assert p.returncode == 0, (cmd, p.stderr)
        assert_shown(shown, p.stdout)
