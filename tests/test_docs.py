"""The documentation site cannot rot: it builds strictly, its examples run.

* ``mkdocs build --strict`` (a broken link, a missing page, a docstring
  mkdocstrings cannot render: a failure);
* every ``python`` block of every page runs, a page's blocks in order in one
  namespace (as a reader runs them);
* every ``$ tenstack ...`` of a console block runs, its shown output matched
  as in the README test; every ``toml`` block is a design file a command reads;
* the notebook tutorial executes from top to bottom (nbclient), and its
  segment, stack and equilibrium display themselves;
* ``%load_ext tenstack`` registers those displays and ``%unload_ext`` removes them.
"""

from __future__ import annotations

import shlex
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from test_readme import assert_shown, fenced_blocks, run

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.rglob("*.md"))


def _ids(paths: list[Path]) -> list[str]:
    return [str(p.relative_to(DOCS)) for p in paths]


def test_site_builds_strictly(tmp_path: Path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("mkdocstrings")
    p = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d",
                        str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                       timeout=600, check=False, env={**_env(), "NO_MKDOCS_2_WARNING": "1"})
    assert p.returncode == 0, p.stderr
    for page in ("index.html", "tutorial/index.html", "assumptions/index.html",
                 "reference/statics/index.html", "howto/dask/index.html"):
        assert (tmp_path / "site" / page).is_file(), page
    api = (tmp_path / "site" / "reference" / "model" / "index.html").read_text()
    assert "Segment" in api and "alpha_sing" in (tmp_path / "site" / "reference" / "analysis"
                                                  / "index.html").read_text()


def _env() -> dict[str, str]:
    import os

    return dict(os.environ)


@pytest.mark.parametrize("page", PAGES, ids=_ids(PAGES))
def test_python_blocks_run(page: Path):
    blocks = [body for info, body in fenced_blocks(page.read_text()) if info == "python"]
    namespace: dict[str, object] = {}
    for body in blocks:
        exec(compile(body, str(page), "exec"), namespace)


def _console_cases() -> list[tuple[str, list[str], list[str]]]:
    cases = []
    for page in PAGES:
        for info, body in fenced_blocks(page.read_text()):
            if info != "":
                continue
            current: tuple[str, list[str], list[str]] | None = None
            for line in body.replace("\\\n", " ").splitlines():
                if line.startswith("$ "):
                    words = shlex.split(line[2:], comments=True)
                    assert words[0] == "tenstack", (page, line)
                    current = (f"{page.relative_to(DOCS)}: {line[2:]}", words[1:], [])
                    cases.append(current)
                elif current is not None and line.strip():
                    current[2].append(line)
    return cases


@pytest.mark.parametrize("name, args, shown", _console_cases(),
                         ids=[c[0] for c in _console_cases()])
def test_console_blocks_run(tmp_path: Path, name: str, args: list[str], shown: list[str]):
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    p = run(args, tmp_path)
    if any(line.startswith("tenstack: error:") for line in shown):
        assert p.returncode == 2, (name, p.stdout, p.stderr)
        assert_shown(shown, p.stderr)
    else:
        assert p.returncode == 0, (name, p.stderr)
        assert_shown(shown, p.stdout)


def _toml_blocks() -> list[tuple[str, str]]:
    return [(f"{page.relative_to(DOCS)}#{i}", body) for page in PAGES
            for i, (info, body) in enumerate(fenced_blocks(page.read_text())) if info == "toml"]


@pytest.mark.parametrize("name, text", _toml_blocks(), ids=[n for n, _ in _toml_blocks()])
def test_design_files_shown_are_read(tmp_path: Path, name: str, text: str):
    f = tmp_path / "design.toml"
    f.write_text(text)
    p = run(["stack", "equilibrium", "--design", str(f), "--tensions", "0.1", "0", "--json"],
            tmp_path)
    assert p.returncode == 0, (name, p.stderr)
    assert '"success": true' in p.stdout


def test_notebook_tutorial_executes():
    jupytext = pytest.importorskip("jupytext")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = jupytext.read(DOCS / "notebooks" / "tutorial.py")
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(ROOT)}}).execute()
    mimes = [set(o.get("data", {})) for c in nb.cells if c.cell_type == "code"
             for o in c.get("outputs", []) if o.get("output_type") == "execute_result"]
    assert sum("image/svg+xml" in m for m in mimes) == 3      # segment, stack, pose
    assert sum("text/html" in m for m in mimes) == 1          # the equilibrium
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors


def test_the_extension_registers_and_removes_the_displays():
    formatters = pytest.importorskip("IPython.core.formatters")
    import tenstack
    from tenstack import Segment, statics
    from tenstack.model.stack import Stack

    shell = SimpleNamespace(display_formatter=formatters.DisplayFormatter())
    seg = Segment(1, 1, 1, 1, 1)
    stack = Stack.regular(Segment(0.2, 1.0, 0.2, 1.0, 0.8), n=3)
    eq = statics.equilibrium(stack, tensions=(0.6, 0.2))
    tenstack.load_ipython_extension(shell)
    fmt = shell.display_formatter.format
    assert "image/svg+xml" in fmt(seg)[0] and "image/svg+xml" in fmt(stack)[0]
    html = fmt(eq)[0]["text/html"]
    assert "0.1323381568" in html and "stable" in html
    tenstack.unload_ipython_extension(shell)
    assert set(fmt(seg)[0]) == {"text/plain"} and set(fmt(eq)[0]) == {"text/plain"}
