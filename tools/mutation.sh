#!/usr/bin/env bash
# Mutation testing of the stable core (by hand, not in CI; energy + singularity
# take 5-10 min with one worker, statics/stability.py 2 min):
#
#     tools/mutation.sh            # mutmut 3 over [tool.mutmut] only_mutate
#     tools/mutation.sh --max-children 1 'tenstack.analysis.energy*'   # one module, one worker
#     tools/mutation.sh statics    # statics/stability.py (a copy in .mutmut-statics)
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
if [ "${1:-}" = "statics" ]; then
  # statics/stability.py, in a copy with its own [tool.mutmut] and the JIT on:
  # its tests need the compiled statics kernel, and mutating model/segment.py
  # (as the default run does) breaks numba's compilation of the batch kernels
  shift
  rm -rf .mutmut-statics && mkdir .mutmut-statics
  cp -r src tests pyproject.toml .mutmut-statics/
  python - .mutmut-statics/pyproject.toml <<'PY'
import sys
path = sys.argv[1]
text = open(path).read()
start = text.index("[tool.mutmut]")
end = text.find("\n[", start + 1)
end = len(text) if end < 0 else end
open(path, "w").write(text[:start] + """[tool.mutmut]
source_paths = ["src"]
only_mutate = ["src/tenstack/statics/stability.py"]
pytest_add_cli_args_test_selection = ["tests/test_statics.py", "tests/test_audit_statics.py"]
pytest_add_cli_args = ["-p", "no:cacheprovider", "-q", "-x"]
timeout_multiplier = 5.0
""" + text[end:])
PY
  cd .mutmut-statics
  export NUMBA_DISABLE_JIT=0
fi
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
