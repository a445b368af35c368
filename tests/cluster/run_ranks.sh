#!/usr/bin/env bash
# run_ranks.sh MPIEXEC CLUSTER_RANKS CASE WORKDIR: one cluster test case, as docs/cluster.md says
# to run a job on one machine (--oversubscribe; --allow-run-as-root when root; shared memory),
# through cluster/fogscreen-mpirun, the wrapper that gives a lost rank exit status 75.
set -uo pipefail
mpiexec="$1" ranks="$2" case="$3" work="$4"
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/mpi_job.sh"
run() {  # run NP ARGS...: cluster_ranks as a job, its output shown
  mpi_job "$1" "$ranks" "${@:2}"
  cat "$log"
  echo "run_ranks: exit status $rc after $secs s"
}
case "$case" in
  lockstep)
    run 3 lockstep 600
    [ "$rc" -eq 0 ] || fail "lockstep exited $rc"
    grep -q "3 ranks, 600 frames in lockstep (.*), 4 scene switches, each on the same frame on every rank (first on frame 31)" "$log" || fail "no lockstep line"
    run 4 lockstep 200
    [ "$rc" -eq 0 ] || fail "lockstep with 4 ranks exited $rc" ;;
  soak)
    # 60 s at 60 Hz: 3600 frames, 24 scene switches, touches, 3 ranks.
    run 3 lockstep 3600 60
    [ "$rc" -eq 0 ] || fail "the soak exited $rc"
    grep -q "3 ranks, 3600 frames in lockstep (.*), 24 scene switches" "$log" || fail "no lockstep line" ;;
  kill)
    # Rank 2 dies at frame 40: the job ends with status 75 (kExitRankLost) and rank 0's log names it.
    run 3 kill 40 2
    [ "$rc" -eq 75 ] || fail "a killed rank: the job exited $rc, not 75"
    grep -q "rank 2: killing myself" "$log" || fail "the fault did not happen"
    # mpirun aborts the job (SIGTERM to the survivors) when a rank dies of a signal: the
    # survivors' roll call names it, they exit 75, and fogscreen-mpirun maps mpirun's 137 to 75.
    grep -q "rank 0: exiting with 75: .*lost rank(s) 2" "$log" || fail "rank 0 did not name the lost rank"
    grep -q "rank 1: exiting with 75" "$log" || fail "rank 1 did not log its exit" ;;
  hang)
    # Rank 1 sleeps 30 s at frame 40: the others time out after 0.5 s, name it and exit 75.
    run 3 hang 40 1 30
    [ "$rc" -eq 75 ] || fail "a hung rank: the job exited $rc, not 75"
    grep -q "lost rank(s) 1 (no answer to the roll call)" "$log" || fail "the hung rank was not named" ;;
  stop)
    # SIGTERM to mpirun (the service manager stopping the job): every rank alive, all exit 0.
    mpi_job_background 3 "$ranks" lockstep 100000 60
    pid=$job_pid
    for _ in $(seq 100); do grep -q "all 3 ranks started" "$log" && break; sleep 0.1; done
    sleep 0.5
    kill -TERM "$pid"
    wait "$pid"
    rc=$?
    cat "$log"
    [ "$rc" -eq 0 ] || fail "a stopped job exited $rc, not 0"
    grep -q "stopped by a signal, every rank alive" "$log" || fail "no stop line" ;;
  late)
    # Rank 2 starts 2 s late: rank 0 says it waits for it, then the job runs.
    run 3 late 2 2
    [ "$rc" -eq 0 ] || fail "a late rank: the job exited $rc"
    grep -q "waiting for rank(s) 2 to start" "$log" || fail "no waiting line"
    grep -q "all 3 ranks started" "$log" || fail "no start line" ;;
  render)
    run 3 render "$work" 12
    [ "$rc" -eq 0 ] || fail "render exited $rc"
    [ "$(ls "$work"/*.rgba | wc -l)" -eq 72 ] || fail "expected 6 outputs x 12 frames"
    "$ranks" reference "$work" 12 || fail "the cluster images differ from the single-process ones" ;;
  *) fail "unknown case $case" ;;
esac
echo "run_ranks: $case passed"
