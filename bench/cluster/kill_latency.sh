#!/usr/bin/env bash
# kill_latency.sh [BUILD_DIR] [ROUNDS]: how long a cluster job takes to end after one of its ranks
# is SIGKILLed, and after the service manager's SIGTERM, through cluster/fogscreen-mpirun — the
# run-kill and run-stop cases of tests/cluster/run_fogscreen.sh (3 ranks of `fogscreen run
# --cluster --offscreen` on the three-film site). Interleaved, ROUNDS (default 5) of each setup:
#   liveness  the default: liveness connections, Open MPI's 1 s SIGKILL grace
#   deadline  "liveness": false, 1 s: survivors learn of the death from mpirun's abort
#   previous  "liveness": false, 3 s: the setup before the liveness connections
# Prints every time and the medians (seconds from the kill / the SIGTERM to the job's exit).
set -uo pipefail
build="$(cd "${1:-build/release}" && pwd)" rounds="${2:-5}"
here="$(cd "$(dirname "$0")" && pwd)"
script="$here/../../tests/cluster/run_fogscreen.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
one() {  # one CASE LIVENESS GRACE: prints the seconds, or "failed"
  local out
  out=$(FOG_TEST_LIVENESS="$2" OMPI_MCA_odls_base_sigkill_timeout="$3" bash "$script" "$(command -v mpiexec)" \
    "$build/apps/fogscreen/fogscreen" "$build/content/default" "$1" "$work/$1" 2>&1)
  if ! grep -q "$1 passed" <<<"$out"; then echo failed; return; fi
  grep -o "after [0-9.]* s" <<<"$out" | tail -1 | grep -o "[0-9.]*"
}
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "-"; else if (NR % 2) print v[(NR + 1) / 2]; else printf "%.2f\n", (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
declare -A times
setups=("liveness true 1" "deadline false 1" "previous false 3")
for ((i = 1; i <= rounds; ++i)); do
  for s in "${setups[@]}"; do
    read -r name live grace <<<"$s"
    t=$(one run-kill "$live" "$grace")
    times[$name]+="$t "
    echo "round $i: $name: killed rank -> job exit: $t s"
  done
  t=$(one run-stop true 1)
  times[stop]+="$t "
  echo "round $i: SIGTERM -> job exit: $t s"
done
for name in liveness deadline previous stop; do
  m=$(tr ' ' '\n' <<<"${times[$name]}" | grep -v '^$' | grep -v failed | median)
  echo "median $name: $m s (${times[$name]% })"
done
