#!/usr/bin/env bash
# Mutation testing of the stable core (by hand, not in CI):
#
#     tools/mutation.sh            # model/segment.py, analysis/singularity.py and
#                                  # analysis/energy.py ([tool.mutmut] in pyproject.toml)
#     tools/mutation.sh statics    # the statics core: statics/model.py (the kernel too),
#                                  # solvers.py, contact_newton.py, equilibria.py,
#                                  # loads.py, stability.py
#     tools/mutation.sh optimize   # design/optimize.py
#     tools/mutation.sh --max-children 1 'tenstack.analysis.energy*'   # one module, one worker
#     tools/mutation.sh statics --max-children 1 'tenstack.statics.loads*'   # one of a group
#     tools/mutation.sh statics --fresh ...                             # start the group over
#     tools/mutation.sh results    # list the surviving mutants afterwards
#     (cd .mutmut-statics && python -m mutmut results)                  # ... of a group
#
# statics and optimize run in a copy of src and tests (.mutmut-statics,
# .mutmut-optimize; git-ignored) with their own [tool.mutmut] (modules and the
# fast tests that must kill their mutants: tools/mutation_config.py). mutmut
# works in ./mutants of the copy and resumes where it stopped. On this 2-core
# machine, shared: optimize ~30 min, statics/model.py ~30 min, all of statics
# several hours (its 2,900 mutants rerun solver tests); use nice -n 15.
# Prints the kill ratio at the end, per module and overall: killed / (killed +
# survived); mutants no test reaches and ones not run are listed apart.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
# numba compiles some of the mutated functions (the batch kernels reuse eq. 7's
# coefficients): mutmut's trampolines cannot be compiled, so the kernels run as
# plain Python here (the tests selected take ~10 s that way)
export NUMBA_DISABLE_JIT=1
# every surviving mutant reruns its tests: 12 hypothesis examples, not 60
export HYPOTHESIS_PROFILE="${HYPOTHESIS_PROFILE:-mutation}"
case "${1:-}" in
  statics|optimize)
    # a module group in a copy (.mutmut-NAME) with its own [tool.mutmut]; the
    # copy keeps its mutants/ between runs (sources are synced with their
    # times, so mutmut resumes; --fresh starts over)
    group="$1"; shift
    if [ "${1:-}" = "--fresh" ]; then shift; rm -rf ".mutmut-$group"; fi
    mkdir -p ".mutmut-$group"
    python tools/mutation_config.py "$group" ".mutmut-$group"
    cd ".mutmut-$group"
    # the statics tests need the compiled kernels (capstan, batch) with the JIT
    # on; statics/model.py's own kernel runs as plain Python in the copy, so
    # that mutmut mutates it (it leaves decorated functions alone)
    export NUMBA_DISABLE_JIT=0
    # mutmut forks a worker per mutant: GNU OpenMP (numba's default layer for the
    # parallel batch kernels) aborts a forked child, the workqueue layer does not
    export NUMBA_THREADING_LAYER=workqueue
    ;;
esac
if [ "${1:-}" = "results" ]; then
  exec python -m mutmut results
fi
python -m mutmut run "$@" || true
python - "$root/tools/mutation_equivalent.txt" <<'PY'
import subprocess
import sys
from collections import Counter, defaultdict

# mutants judged equivalent (no input changes a result), with the reason why
equivalent = {line.split()[0] for line in open(sys.argv[1])
              if line.strip() and not line.startswith("#")}
out = subprocess.run(["python", "-m", "mutmut", "results", "--all", "true"],
                     capture_output=True, text=True).stdout
by_module = defaultdict(Counter)
for line in out.splitlines():
    if "__mutmut_" in line and ":" in line:
        name, status = (part.strip() for part in line.rsplit(":", 1))
        counts = by_module[name.split("__mutmut_")[0].rsplit(".", 1)[0]]
        counts[status] += 1
        counts["equivalent"] += status == "survived" and name in equivalent
total = Counter()
for module, counts in sorted(by_module.items()):
    total.update(counts)
    killed, survived, eq = counts["killed"], counts["survived"], counts["equivalent"]
    ratio = f"{killed / (killed + survived):.1%}" if killed + survived else "-"
    real = f"{killed / (killed + survived - eq):.1%}" if killed + survived - eq else "-"
    print(f"{module}: kill ratio {ratio} ({killed} of {killed + survived}), {real} without "
          f"the {eq} judged equivalent; {dict(counts)}")
killed, survived = total["killed"], total["survived"]
if killed + survived:
    print(f"overall: kill ratio {killed / (killed + survived):.1%} ({killed} of {killed + survived})")
PY
