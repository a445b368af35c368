# Sourced by run_ranks.sh and run_fogscreen.sh: a job on this one machine as docs/cluster.md says
# to run one (--oversubscribe; --allow-run-as-root when root; shared memory), through
# cluster/fogscreen-mpirun, the wrapper that gives a lost rank exit status 75. Needs $mpiexec and
# $work; `mpi_args` may be extended before the first mpi_job.
mpi_wrapper="$(dirname "${BASH_SOURCE[0]}")/../../cluster/fogscreen-mpirun"
mpi_args=(--oversubscribe --mca btl self,vader --mca pml ob1)
if [ "$(id -u)" -eq 0 ]; then mpi_args+=(--allow-run-as-root); fi
log="$work/log.txt"
mpi_job() {  # mpi_job NP PROGRAM ARGS...: the job's output in $log, its exit status in $rc, its time in $secs
  local np="$1"; shift
  local t0; t0=$(date +%s.%N)
  FOG_MPIRUN="$mpiexec" "$mpi_wrapper" "${mpi_args[@]}" -np "$np" "$@" >"$log" 2>&1
  rc=$?
  secs=$(awk "BEGIN { printf \"%.2f\", $(date +%s.%N) - $t0 }")
}
mpi_job_background() {  # the same, started in the background: its pid in $job_pid
  local np="$1"; shift
  FOG_MPIRUN="$mpiexec" "$mpi_wrapper" "${mpi_args[@]}" -np "$np" "$@" >"$log" 2>&1 &
  job_pid=$!
}
fail() { echo "FAIL: $*"; exit 1; }
