#!/usr/bin/env bash
# Mutation testing of the stable core (by hand, not in CI; about an hour on 2 cores):
#
#     tools/mutation.sh            # mutmut 3 over [tool.mutmut] only_mutate
#     tools/mutation.sh --max-children 1 'tenstack.analysis.energy*'   # one module, one worker
#     tools/mutation.sh results    # list the surviving mutants afterwards
#
# The modules and the tests that must kill their mutants are in pyproject.toml
# ([tool.mutmut]); mutmut works in ./mutants (git-ignored) and can be resumed.
# Prints the kill ratio at the end, per module and overall: killed / (killed +
# survived); mutants no test reaches and ones not run are listed apart.
set -euo pipefail
cd "$(dirname "$0")/.."
# numba compiles some of the mutated functions (the batch kernels reuse eq. 7's
# coefficients): mutmut's trampolines cannot be compiled, so the kernels run as
# plain Python here (the tests selected take ~10 s that way)
export NUMBA_DISABLE_JIT=1
# every surviving mutant reruns its tests: 12 hypothesis examples, not 60
export HYPOTHESIS_PROFILE="${HYPOTHESIS_PROFILE:-mutation}"
if [ "${1:-}" = "results" ]; then
  exec python -m mutmut results
fi
python -m mutmut run "$@" || true
python - <<'PY'
import subprocess
from collections import Counter, defaultdict

out = subprocess.run(["python", "-m", "mutmut", "results", "--all", "true"],
                     capture_output=True, text=True).stdout
by_module = defaultdict(Counter)
for line in out.splitlines():
    if "__mutmut_" in line and ":" in line:
        name, status = (part.strip() for part in line.rsplit(":", 1))
        by_module[name.split("__mutmut_")[0].rsplit(".", 1)[0]][status] += 1
total = Counter()
for module, counts in sorted(by_module.items()):
    total.update(counts)
    killed, survived = counts["killed"], counts["survived"]
    ratio = f"{killed / (killed + survived):.1%}" if killed + survived else "-"
    print(f"{module}: kill ratio {ratio} ({killed} of {killed + survived}); {dict(counts)}")
killed, survived = total["killed"], total["survived"]
if killed + survived:
    print(f"overall: kill ratio {killed / (killed + survived):.1%} ({killed} of {killed + survived})")
PY
