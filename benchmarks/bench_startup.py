"""Start-up time of the command line: wall time of whole ``tenstack`` processes.

Each command runs as a fresh subprocess (``python -m tenstack ...``, this
checkout's ``src``), best of N; printed beside its target and beside two
baselines measured in the same run: a bare ``python -c pass`` and ``python
-c "import numpy"`` (what no command of a numerical library can start
below). On a busy machine every figure grows; the margins over the
baselines say what tenstack itself costs. Also lists, per command, the
heavy packages it imports (numba, scipy, sympy, matplotlib: none of them
should be there unless the command computes with them).

    python benchmarks/bench_startup.py [N] [--against OTHER_SRC]

``--against`` times the same commands with another checkout's ``src`` (say
the commit before a start-up change) in the same run, and prints the ratio.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ["--h1", "1", "--h2", "1", "--h3", "1", "--l1", "1", "--l2", "1"]
#: name -> (arguments, target in seconds)
COMMANDS: dict[str, tuple[list[str], float]] = {
    "--help": (["--help"], 0.2),
    "singularities": (["singularities", *DESIGN], 0.2),
    "kinematics": (["kinematics", *DESIGN, "--alpha", "0.3"], 0.2),
    "energy": (["energy", "--design", str(ROOT / "examples" / "stable_example.toml")], 0.2),
    "stack equilibrium": (["stack", "equilibrium", "--h1", "0.2", "--h2", "1", "--h3", "0.2",
                           "--l1", "1", "--l2", "0.8", "--tensions", "0.6", "0.2"], 0.4),
}
#: the libraries' own import time, the floor under the targets
_TYPER = ("import importlib.util, numpy, typer, rich.table\n"
          "if importlib.util.find_spec('typer._adapters'): import typer._adapters\n")
FLOORS: dict[str, str] = {
    "numpy + typer + rich table": _TYPER,
    "+ python-flint (certified roots)": _TYPER + "import flint\n",
    "+ numba (compiled statics)": _TYPER + "import flint, numba\n",
}
HEAVY = ("numba", "scipy", "sympy", "matplotlib", "pyarrow", "dask", "dash")
PROBE = ("import runpy, sys\nsys.argv = ['tenstack', *sys.argv[1:]]\n"
         "try:\n    runpy.run_module('tenstack', run_name='__main__')\n"
         "except SystemExit:\n    pass\n"
         "print(' '.join(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)\n")


def _env(src: Path | None = None) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(src or ROOT / "src"), env.get("PYTHONPATH", "")])
    return env


def best_of(argv: list[str], n: int, src: Path | None = None) -> tuple[float, float]:
    """The least wall time and the least CPU time (user + system) of ``n`` runs of
    ``argv``; the first run is a warm-up. CPU time is what a busy machine
    inflates least."""
    env = _env(src)
    subprocess.run(argv, env=env, capture_output=True, check=False)
    wall = cpu = float("inf")
    for _ in range(n):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        subprocess.run(argv, env=env, capture_output=True, check=False)
        wall = min(wall, time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = min(cpu, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    return wall, cpu


def heavy_imports(args: list[str]) -> str:
    """The heavy packages a command imports (runs it once more, in-process probe)."""
    code = PROBE.format(heavy=HEAVY)
    p = subprocess.run([sys.executable, "-c", code, *args], env=_env(), capture_output=True,
                       text=True, check=False)
    return p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""


def main() -> None:
    args = sys.argv[1:]
    other = None
    if "--against" in args:
        k = args.index("--against")
        other = Path(args[k + 1]).resolve()
        del args[k:k + 2]
    n = int(args[0]) if args else 7
    bare, bare_cpu = best_of([sys.executable, "-c", "pass"], n)
    numpy, numpy_cpu = best_of([sys.executable, "-c", "import numpy"], n)
    print(f"baselines (best of {n}, wall / CPU): python -c pass {bare:.3f} / {bare_cpu:.3f} s, "
          f"import numpy {numpy:.3f} / {numpy_cpu:.3f} s")
    # what a single-design command cannot start below: the libraries it computes
    # and prints with, nothing of tenstack (typer >= 0.29 coerces every option
    # with pydantic, hence typer._adapters)
    for label, code in FLOORS.items():
        t, c = best_of([sys.executable, "-c", code], n)
        print(f"floor {label}: {t:.3f} / {c:.3f} s")
    print(f"{'command':<19} {'wall [s]':>8} {'CPU [s]':>8} {'target':>7} {'x numpy':>8}  "
          + ("  other CPU  speed-up  " if other else "") + "verdict  heavy imports")
    for name, (argv, target) in COMMANDS.items():
        t, cpu = best_of([sys.executable, "-m", "tenstack", *argv], n)
        verdict = "ok" if t <= target else ("ok (CPU)" if cpu <= target else "over")
        versus = ""
        if other is not None:
            _t, cpu_other = best_of([sys.executable, "-m", "tenstack", *argv], n, other)
            versus = f"  {cpu_other:9.3f}  {cpu_other / cpu:7.2f}x  "
        print(f"{name:<19} {t:8.3f} {cpu:8.3f} {target:7.2f} {t / numpy:8.2f}  {versus}"
              f"{verdict:<8} {heavy_imports(argv) or '-'}")


if __name__ == "__main__":
    main()
