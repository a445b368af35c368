#!/usr/bin/env bash
# run.sh [BUILD_DIR] [FRAMES] [WORK_MS]: bench_cluster_sync with 2 and 4 ranks on this machine.
set -euo pipefail
build="${1:-build/release}" frames="${2:-2000}" work="${3:-2}"
args=(--oversubscribe --mca btl self,vader)
if [ "$(id -u)" -eq 0 ]; then args+=(--allow-run-as-root); fi
for np in 2 4; do
  mpirun "${args[@]}" -np "$np" "$build/bench/cluster/bench_cluster_sync" "$frames" "$work" 2>&1 | grep -v " info "
done
