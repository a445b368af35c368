#!/usr/bin/env bash
# `fogscreen track` as an operator runs it: a simulated viewer path with --json and --record, the
# replay of that recording, and opentrack datagrams sent over loopback UDP by bash itself (an
# emulated sender: 48 bytes of six little-endian doubles), including malformed ones that must be
# rejected. Usage: track_cli_test.sh FOGSCREEN WORKDIR
set -euo pipefail
app="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }

cat > walk.json <<'JSON'
{"version": 1, "interpolation": "linear", "loop": false,
 "keys": [{"t": 0, "eye_m": [0, 0, 2]}, {"t": 1, "eye_m": [0.5, 0.1, 0.5]}, {"t": 2, "eye_m": [0.5, 0.1, -1.0]}]}
JSON
"$app" track --source path --path walk.json --json --record walk.rec --duration 2.6 > path.jsonl 2> path.err
n=$(wc -l < path.jsonl)
[ "$n" -gt 100 ] || fail "path: only $n samples in 2.6 s at 60 Hz"
head -1 path.jsonl | grep -q '"position_m":\[0.0,0.0,2.0\]' || fail "path: first sample not at the first key: $(head -1 path.jsonl)"
for key in '"t":' '"confidence":' '"side":"front"'; do grep -q "$key" path.jsonl || fail "path: no $key"; done
tail -1 path.jsonl | grep -q '"side":"back"' || fail "path: the viewer did not end up behind the film: $(tail -1 path.jsonl)"
head -1 walk.rec | grep -q '"fogscreen-head-recording"' || fail "record: no header"

"$app" track --source replay --replay walk.rec --json --duration 2.8 > replay.jsonl 2> replay.err
m=$(wc -l < replay.jsonl)
[ "$m" -eq "$((n))" ] || [ "$m" -ge "$((n - 2))" ] || fail "replay: $m samples, recorded $n"
tail -1 replay.jsonl | grep -q '"side":"back"' || fail "replay: does not end behind the film"

# Two simulated visitors, one on each side: every sample names its viewer, its side and the side it
# owns, and the replay of the recording keeps the ids.
cat > front.json <<'JSON'
{"version": 1, "interpolation": "linear", "loop": true,
 "keys": [{"t": 0, "eye_m": [-0.3, 0, 1.5]}, {"t": 2, "eye_m": [0.3, 0, 1.2]}]}
JSON
cat > back.json <<'JSON'
{"version": 1, "interpolation": "linear", "loop": true,
 "keys": [{"t": 0, "eye_m": [0.2, 0.1, -1.4]}, {"t": 2, "eye_m": [-0.2, 0.1, -1.8]}]}
JSON
"$app" track --source path --path front.json --path back.json --json --record two.rec --duration 1.5 \
  > two.jsonl 2> two.err
for v in 0 1; do
  grep -q "\"viewer\":$v" two.jsonl || fail "two viewers: no samples of viewer $v"
done
grep '"viewer":0' two.jsonl | tail -1 | grep -q '"side":"front"' \
  || fail "two viewers: viewer 0 is not in front: $(grep '"viewer":0' two.jsonl | tail -1)"
grep '"viewer":1' two.jsonl | tail -1 | grep -q '"side":"back"' || fail "two viewers: viewer 1 is not behind"
# Each owns its side by the runtime's ownership rules.
grep '"viewer":0' two.jsonl | tail -1 | grep -q '"owns":"front"' \
  || fail "two viewers: viewer 0 does not own the front: $(grep '"viewer":0' two.jsonl | tail -1)"
grep '"viewer":1' two.jsonl | tail -1 | grep -q '"owns":"back"' || fail "two viewers: viewer 1 does not own the back"
grep -q '"id": 1' two.rec || fail "two viewers: the recording lost the ids"
"$app" track --source replay --replay two.rec --json --duration 1.8 > two_replay.jsonl 2> two_replay.err
[ "$(grep -c '"viewer":1' two_replay.jsonl)" -ge "$(($(grep -c '"viewer":1' two.jsonl) - 2))" ] \
  || fail "two viewers: the replay lost viewer 1"

port=$((20000 + RANDOM % 20000))
"$app" track --source opentrack --port "$port" --json --duration 6 > ot.jsonl 2> ot.err &
tracker=$!
# Wait until the listener is bound (it logs its address), then send.
for _ in $(seq 1 100); do grep -q 'opentrack UDP' ot.err 2>/dev/null && break; sleep 0.1; done
# x = 10 cm, y = 5 cm, z = 150 cm, yaw = pitch = roll = 0 (identity tracker -> S transform).
good='\x00\x00\x00\x00\x00\x00\x24\x40\x00\x00\x00\x00\x00\x00\x14\x40\x00\x00\x00\x00\x00\xc0\x62\x40'
zeros='\x00\x00\x00\x00\x00\x00\x00\x00'
nan='\x00\x00\x00\x00\x00\x00\xf8\x7f'
for i in $(seq 1 30); do
  exec 3>/dev/udp/127.0.0.1/$port
  printf "$good$zeros$zeros$zeros" >&3 || true        # a valid datagram
  printf "$good$zeros" >&3 || true                     # 32 bytes: wrong size
  printf "$nan$good$zeros$zeros" >&3 || true           # 48 bytes, x is NaN: rejected
  exec 3>&-
  sleep 0.02
done
wait $tracker
cat ot.err
k=$(wc -l < ot.jsonl)
[ "$k" -ge 25 ] || fail "opentrack: $k samples accepted of 30 valid datagrams"
tail -1 ot.jsonl | grep -qE '"position_m":\[0\.1[0-9]*,0\.05[0-9]*,1\.5[0-9]*\]|"position_m":\[0\.09999[0-9]*,0\.04999[0-9]*,1\.49999[0-9]*\]' \
  || fail "opentrack: last sample not at (0.1, 0.05, 1.5): $(tail -1 ot.jsonl)"
grep -qE '[0-9]+ rejected' ot.err || fail "opentrack: no rejection count in the log"
grep -qE 'stopped after [0-9]+ filtered samples \([0-9]+ received, ([1-9][0-9]*) rejected \([^)]*\)\)' ot.err \
  || fail "opentrack: malformed datagrams were not counted as rejected"
# The count per reason: both kinds of bad datagram, each named.
grep -E 'stopped after' ot.err | grep -qE 'size [1-9]' || fail "opentrack: no count of wrong-size datagrams"
grep -E 'stopped after' ot.err | grep -qE 'not-finite [1-9]' || fail "opentrack: no count of NaN datagrams"
echo "PASS: path $n samples, replay $m, two viewers $(wc -l < two.jsonl), opentrack $k"
