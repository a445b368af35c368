#!/usr/bin/env bash
# run_fogscreen.sh MPIEXEC FOGSCREEN CONTENT CASE WORKDIR [SECONDS]: `fogscreen run --cluster`
# and `fogscreen demo --cluster` as real MPI jobs on this machine (docs/cluster.md), through
# cluster/fogscreen-mpirun with --oversubscribe (and --allow-run-as-root when root), every output
# line tagged with its rank ([1,R]<stdout>:).
#   run-images   3 ranks of the three-film site for SECONDS (a path-tracked visitor, emulated
#                LMS200 fingers, a scene switch every 4 s): every rank's PNGs equal, byte for byte,
#                those of one process replaying the recorded frame states, and every rank drew the
#                same frames and switched on the same ones.
#   demo-lockstep 2 ranks of the demo for SECONDS (touches, a switch every 4 s): every rank
#                switched on the same frames and handed the exhibits the same touches.
#   run-kill     rank 2 killed (SIGKILL) mid-run: the job exits 75, the survivors name rank 2.
#   run-stop     SIGTERM to the job mid-run (the service manager stopping it): every rank stops
#                on its own, writes its summary and exits; the job exits 0.
set -uo pipefail
mpiexec="$1" fogscreen="$2" content="$3" case="$4" work="$5" seconds="${6:-12}"
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "$0")/mpi_job.sh"
mpi_args+=(--tag-output)
rank_lines() { grep -a "^\[1,$1\]" "$log" | sed 's/^\[[0-9,]*\]<[a-z]*>://'; }

# write_site TIMEOUT_S: the three-film site of tests/viewer/three_film_site.hpp, live: tracking and
# touch. FOG_TEST_LIVENESS=false turns the liveness connections off (bench/cluster/kill_latency.sh).
write_site() {
  cat >"$work/eye.json" <<JSON
{"keys": [{"t": 0, "eye_m": [0.2, 0.1, 2.4]}, {"t": 3, "eye_m": [1.6, -0.1, -0.9]},
          {"t": 6, "eye_m": [-0.6, 0.2, -2.3]}, {"t": 9, "eye_m": [0.2, 0.1, 2.4]}], "loop": true}
JSON
  cat >"$work/site.json" <<JSON
{
  "version": 1,
  "name": "three films (cluster test)",
  "films": [
    {"name": "left", "width_m": 2.0, "height_m": 1.5, "position_m": [-1.0, 0, 0]},
    {"name": "right", "width_m": 2.0, "height_m": 1.5, "position_m": [1.0, 0, 0]},
    {"name": "side", "width_m": 1.6, "height_m": 1.5, "position_m": [2.6, 0, -1.0], "rotation_deg": [0, -90, 0]}
  ],
  "viewer": {"near_m": 0.02},
  "outputs": [
    {"name": "left-front", "film": "left", "view": "front", "size_px": [160, 120]},
    {"name": "left-back", "film": "left", "view": "back", "size_px": [160, 120], "mirror_x": true},
    {"name": "right-front", "film": "right", "view": "front", "size_px": [160, 120]},
    {"name": "right-back", "film": "right", "view": "back", "size_px": [160, 120], "mirror_x": true},
    {"name": "side-front", "film": "side", "view": "front", "size_px": [128, 120]},
    {"name": "side-back", "film": "side", "view": "back", "size_px": [128, 120], "mirror_x": true}
  ],
  "cluster": {"ranks": [{"films": ["left"]}, {"films": ["right"]}, {"films": ["side"]}], "frame_timeout_s": $1,
              "liveness": ${FOG_TEST_LIVENESS:-true}},
  "scene": "$content/scene.json",
  "scenes": ["$content/building.json"],
  "tracking": {"source": "path", "path": {"file": "eye.json"}},
  "touch": {
    "scanner": {"port": "$work/lms200", "baud": 500000, "fov_deg": 180, "resolution_deg": 0.5},
    "placement": {"position_m": [0.0, -0.85], "rotation_deg": 90}
  },
  "runtime": {"watch_scene": false}
}
JSON
}
start_scanner() {
  # The booth of the demo and two fingers on the left film (film 0, whose section is `touch`),
  # in the scanner's frame (the placement below: 90 deg, 0.85 m under the film's centre).
  cat >"$work/world.json" <<JSON
{"walls": [[[-0.15, 1.6], [2.25, 1.6], [2.25, -1.6], [-0.15, -1.6]]],
 "fingers": [{"radius_m": 0.008, "keys": [{"t": 6.0, "pos_m": [1.05, -0.3]}, {"t": 8.5, "pos_m": [1.15, -0.1]}]},
             {"radius_m": 0.008, "keys": [{"t": 9.5, "pos_m": [0.75, 0.4]}, {"t": 11.0, "pos_m": [0.8, 0.2]}]}],
 "noise_m": 0.004, "duration_s": 0}
JSON
  "$fogscreen" emulate-lms200 --world "$work/world.json" --link "$work/lms200" >"$work/lms200.log" 2>&1 &
  scanner=$!
  for _ in $(seq 50); do [ -e "$work/lms200" ] && break; sleep 0.1; done
  [ -e "$work/lms200" ] || fail "the LMS200 emulator did not start: $(cat "$work/lms200.log")"
}
signal_and_wait() {  # signal_and_wait SIGNAL TARGET JOB_PID: the job's status in $rc, the seconds from the signal to its end in $secs
  t0=$(date +%s.%N)
  kill -"$1" "$2"
  wait "$3"
  rc=$?
  secs=$(awk "BEGIN { printf \"%.2f\", $(date +%s.%N) - $t0 }")
  kill "$scanner" 2>/dev/null; wait "$scanner" 2>/dev/null
  cat "$log"
}
job() {  # job NP ARGS...: fogscreen as a job
  mpi_job "$1" "$fogscreen" "${@:2}"
  echo "run_fogscreen: exit status $rc after $secs s"
}

case "$case" in
  run-images)
    write_site 5  # frames of 3 software-rendering ranks on 2 shared cores: a generous deadline
    start_scanner
    job 3 run "$work/site.json" --cluster --offscreen --fps 5 --duration "$seconds" --switch-every 4 --out "$work/cluster" \
      --record-states "$work/states.fogr"
    kill "$scanner" 2>/dev/null; wait "$scanner" 2>/dev/null
    cat "$log"
    [ "$rc" -eq 0 ] || fail "the job exited $rc"
    "$fogscreen" run "$work/site.json" --offscreen --fps 5 --replay-states "$work/states.fogr" --out "$work/single" \
      >"$work/replay.txt" 2>&1 || { cat "$work/replay.txt"; fail "the replay failed"; }
    cat "$work/replay.txt"
    compared=0
    for r in 0 1 2; do
      for f in "$work/cluster/rank-$r"/frame_*.png; do
        name=$(basename "$f")
        case "$name" in *_preview.png) continue ;; esac
        cmp -s "$f" "$work/single/$name" || fail "rank $r's $name differs from the single-process one"
        compared=$((compared + 1))
      done
    done
    # One PNG a second of every output, 6 outputs over 3 ranks.
    [ "$compared" -eq $((seconds * 6)) ] || fail "compared $compared images, expected $((seconds * 6))"
    for r in 0 1 2; do rank_lines $r | grep -ao "frames: [0-9]* in" >"$work/frames-$r.txt"; done
    { cmp -s "$work/frames-0.txt" "$work/frames-1.txt" && cmp -s "$work/frames-0.txt" "$work/frames-2.txt"; } ||
      fail "the ranks drew different numbers of frames: $(cat "$work"/frames-*.txt)"
    for r in 0 1 2; do
      rank_lines $r | grep -ao 'scene: showing "[^"]*" .* at frame [0-9]*' | sed 's/ (.*) / /' >"$work/switches-$r.txt"
    done
    cmp -s "$work/switches-0.txt" "$work/switches-1.txt" && cmp -s "$work/switches-0.txt" "$work/switches-2.txt" ||
      fail "the ranks switched scenes on different frames: $(cat "$work"/switches-*.txt)"
    [ "$(wc -l <"$work/switches-0.txt")" -ge 3 ] || fail "expected the first scene and 2 switches"
    grep -aq "touch: [1-9][0-9]* events" "$work/replay.txt" || fail "no touch reached the exhibits"
    echo "run_fogscreen: $compared images of 3 ranks equal to one process; switches: $(tr '\n' ';' <"$work/switches-0.txt")" ;;
  demo-lockstep)
    # The bundled site's outputs are 1024 x 768: under load a software-rendered frame can pass the
    # default 1.5 s deadline, which would read as a lost rank.
    job 2 demo --cluster --frame-timeout 10 --offscreen --no-video --fps 10 --duration "$seconds" --switch-every 4 \
      --out "$work/demo"
    cat "$log"
    [ "$rc" -eq 0 ] || fail "the demo job exited $rc"
    for r in 0 1; do
      rank_lines $r | grep -ao 'scene: showing "[^"]*" .* at frame [0-9]*' | sed 's/ (.*) / /' >"$work/switches-$r.txt"
      rank_lines $r | grep -ao "frames: [0-9]* in" >"$work/frames-$r.txt"
      rank_lines $r | grep -ao "touch: [0-9]* events, [0-9]* touches, [0-9]* on a model" >"$work/touch-$r.txt"
    done
    cmp -s "$work/switches-0.txt" "$work/switches-1.txt" || fail "switches differ: $(cat "$work"/switches-*.txt)"
    cmp -s "$work/frames-0.txt" "$work/frames-1.txt" || fail "frame counts differ: $(cat "$work"/frames-*.txt)"
    cmp -s "$work/touch-0.txt" "$work/touch-1.txt" || fail "touches differ: $(cat "$work"/touch-*.txt)"
    grep -q "touch: [1-9]" "$work/touch-0.txt" || fail "no touch in the run"
    [ "$(wc -l <"$work/switches-0.txt")" -ge 3 ] || fail "expected at least 2 scene switches"
    echo "run_fogscreen: 2 ranks in lockstep: $(cat "$work/frames-0.txt"), $(cat "$work/touch-0.txt"), switches:" \
      "$(tr '\n' ';' <"$work/switches-0.txt")" ;;
  run-kill)
    write_site 1.5  # the default deadline: a lost rank is found within it
    start_scanner
    mpi_job_background 3 "$fogscreen" run "$work/site.json" --cluster --offscreen --fps 5 --duration 600 \
      --out "$work/cluster"
    pid=$job_pid
    victim=""
    for _ in $(seq 600); do
      victim=$(grep -ao "rank 2 on [^ ]* (pid [0-9]*)" "$log" | grep -o "pid [0-9]*" | grep -o "[0-9]*" | head -1)
      [ -n "$victim" ] && grep -aq "runtime: " "$log" && break
      sleep 0.1
    done
    [ -n "$victim" ] || { cat "$log"; fail "rank 2 never reported in"; }
    sleep 2
    echo "run_fogscreen: killing rank 2 at $(date +%T.%N)"
    signal_and_wait KILL "$victim" "$pid"
    echo "run_fogscreen: rank 2 (pid $victim) killed at $(date -d @"$t0" +%T.%N); the job exited $rc after $secs s"
    [ "$rc" -eq 75 ] || fail "a killed rank: the job exited $rc, not 75"
    rank_lines 0 | grep -aq "cluster: .*lost rank(s) 2" || fail "rank 0 did not name the lost rank" ;;
  run-stop)
    write_site 5
    start_scanner
    mpi_job_background 3 "$fogscreen" run "$work/site.json" --cluster --offscreen --fps 5 --duration 600 \
      --out "$work/cluster"
    pid=$job_pid
    for _ in $(seq 600); do
      [ "$(grep -ac "runtime: " "$log")" -ge 3 ] && break
      sleep 0.1
    done
    sleep 2
    signal_and_wait TERM "$pid" "$pid"
    echo "run_fogscreen: SIGTERM to the job; it exited $rc after $secs s"
    [ "$rc" -eq 0 ] || fail "a stopped job exited $rc, not 0"
    for r in 0 1 2; do
      # A rank stops at its next frame, or in the sync call it waits in ("stopped by a signal, every
      # rank alive"): either way it ends its loop as for SIGTERM alone.
      rank_lines $r | grep -aq "run: stopping (signal)" || fail "rank $r did not log the stop"
      rank_lines $r | grep -aq "run: [0-9]* PNG frames in" || fail "rank $r did not write its summary"
    done
    if grep -aq "lost rank\| error " "$log"; then fail "a stop was taken for a failure"; fi ;;
  *) fail "unknown case $case" ;;
esac
echo "run_fogscreen: $case passed"
