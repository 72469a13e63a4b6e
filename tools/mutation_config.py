"""Set up the copy in which ``tools/mutation.sh GROUP`` mutates a module group.

``python tools/mutation_config.py GROUP DIR`` copies ./src and ./tests to DIR,
writes DIR/pyproject.toml's
[tool.mutmut] for GROUP (the modules to mutate and the fast tests that must
kill their mutants) and, for the statics group, DIR/src/tenstack/statics/model.py
without the ``numba.njit`` of its kernel: mutmut leaves decorated functions
alone, so only the plain-Python kernel gets mutants. A file is written only
when its text changes, so mutmut keeps the results of an unchanged module.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

#: The statics core: the potential and its derivatives (model.py, the kernel
#: included), the Newton/KKT/active-set solvers, the equilibrium solve and its
#: search over starts, the loads (compliance, critical load) and stability.
STATICS = {
    "only_mutate": ["src/tenstack/statics/model.py", "src/tenstack/statics/solvers.py",
                    "src/tenstack/statics/contact_newton.py",
                    "src/tenstack/statics/equilibria.py", "src/tenstack/statics/loads.py",
                    "src/tenstack/statics/stability.py"],
    "tests": ["tests/test_mutation_kills_statics.py", "tests/test_mutation_kills_equilibria.py",
              "tests/test_mutation_kills_loads.py", "tests/test_mutation_kills_contact.py",
              "tests/test_mutation_kills_solvers.py",
              "tests/test_statics.py", "tests/test_statics_length.py",
              "tests/test_audit_statics.py", "tests/test_statics_contact.py"],
    # 6-17 s each with the plain-Python kernel, and about trajectories, contact
    # events and workspaces (continuation.py, contacts.py), not the core: every
    # surviving mutant would rerun them
    "deselect": [
        "tests/test_statics_contact.py::test_all_searches_the_whole_range_in_mirror_pairs",
        "tests/test_statics.py::test_trajectory_through_three_snap_throughs_and_back",
        "tests/test_statics_contact.py::test_contact_events_are_located_to_the_bisection_tolerance",
        "tests/test_statics_contact.py::test_no_reported_feasible_pose_passes_through_a_body",
        "tests/test_statics_contact.py::test_readme_trajectory_released_stays_above_the_base_plate",
        "tests/test_statics.py::test_one_stability_test_near_the_limit",
        "tests/test_statics_length.py::test_length_workspace_is_driven_from_the_long_end_of_each_row",
        "tests/test_statics_length.py::test_a_reversed_range_gives_the_same_workspace",
    ],
}
OPTIMIZE = {
    "only_mutate": ["src/tenstack/design/optimize.py"],
    "tests": ["tests/test_mutation_kills_optimize.py", "tests/test_mutation_kills_search.py",
              "tests/test_optimize.py", "tests/test_tie_break.py"],
}
GROUPS: dict[str, dict[str, list[str]]] = {"statics": STATICS, "optimize": OPTIMIZE}
KERNEL_JIT = '@numba.njit(cache=True, nogil=True, error_model="numpy")\ndef _kernel('


def _write(path: Path, text: str) -> None:
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def _sync(root: Path, own: Path) -> None:
    """DIR/src and DIR/tests made equal to ./src and ./tests; an unchanged file keeps
    its time (mutmut regenerates the mutants of a changed source only)."""
    for top in ("src", "tests"):
        wanted = {p.relative_to(top) for p in Path(top).rglob("*")
                  if p.is_file() and "__pycache__" not in p.parts}
        for p in sorted((root / top).rglob("*")) if (root / top).exists() else []:
            if (p.is_file() and "__pycache__" not in p.parts
                    and p.relative_to(root / top) not in wanted):
                p.unlink()
        for rel in sorted(wanted - {own.relative_to(top)} if own.parts[0] == top else wanted):
            src, dst = Path(top) / rel, root / top / rel
            if not dst.exists() or dst.read_bytes() != src.read_bytes():
                dst.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dst)


def _list(items: list[str]) -> str:
    return "[" + ", ".join(f'"{s}"' for s in items) + "]"


def main(group: str, where: str) -> None:
    conf, root = GROUPS[group], Path(where)
    _sync(root, Path("src/tenstack/statics/model.py"))
    deselect = [a for t in conf.get("deselect", []) for a in ("--deselect", t)]
    text = Path("pyproject.toml").read_text()
    start = text.index("[tool.mutmut]")
    end = text.find("\n[", start + 1)
    end = len(text) if end < 0 else end
    _write(root / "pyproject.toml", text[:start] + f"""[tool.mutmut]
source_paths = ["src"]
only_mutate = {_list(conf["only_mutate"])}
pytest_add_cli_args_test_selection = {_list(conf["tests"])}
pytest_add_cli_args = {_list(["-p", "no:cacheprovider", "-q", "-x", "-n", "0", *deselect])}
timeout_multiplier = 5.0
""" + text[end:])
    kernel = Path("src/tenstack/statics/model.py").read_text()
    if group == "statics":
        if KERNEL_JIT not in kernel:
            raise SystemExit("statics/model.py: the kernel's njit line changed; update KERNEL_JIT")
        kernel = kernel.replace(KERNEL_JIT, "def _kernel(")
    _write(root / "src/tenstack/statics/model.py", kernel)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
