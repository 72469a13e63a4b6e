#!/usr/bin/env bash
# Mutation testing of the stable core (by hand, not in CI; about an hour on 2 cores):
#
#     tools/mutation.sh            # mutmut 3 over [tool.mutmut] paths_to_mutate
#     tools/mutation.sh results    # list the surviving mutants afterwards
#
# The modules and the tests that must kill their mutants are in pyproject.toml
# ([tool.mutmut]); mutmut works in ./mutants (git-ignored) and can be resumed.
# Prints the kill ratio at the end: killed / (killed + survived).
set -euo pipefail
cd "$(dirname "$0")/.."
# numba compiles some of the mutated functions (the batch kernels reuse eq. 7's
# coefficients): mutmut's trampolines cannot be compiled, so the kernels run as
# plain Python here (the tests selected take ~10 s that way)
export NUMBA_DISABLE_JIT=1
if [ "${1:-}" = "results" ]; then
  exec python -m mutmut results
fi
python -m mutmut run "$@" || true
python - <<'PY'
import json, subprocess
out = subprocess.run(["python", "-m", "mutmut", "results", "--all", "true"],
                     capture_output=True, text=True).stdout
counts = {}
for line in out.splitlines():
    if ":" in line:
        status = line.rsplit(":", 1)[1].strip()
        counts[status] = counts.get(status, 0) + 1
killed, survived = counts.get("killed", 0), counts.get("survived", 0)
print("mutants by status:", json.dumps(counts, sort_keys=True))
if killed + survived:
    print(f"kill ratio: {killed / (killed + survived):.1%} ({killed} of {killed + survived})")
PY
