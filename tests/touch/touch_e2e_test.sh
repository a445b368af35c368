#!/usr/bin/env bash
# End to end, as on site: `fogscreen emulate-lms200` with two scripted fingers (a hold, then a
# drag) on a pseudo-terminal, `fogscreen touch` streaming from it at 500 kbaud and sending TUIO to
# loopback, and liblo's `oscdump` as an independent TUIO client. Checks the events against the
# scripted fingers (positions in S and normalised) and that the TUIO client saw the same touches.
# Usage: touch_e2e_test.sh FOGSCREEN WORKDIR
set -euo pipefail
app="$1"; work="$2"
command -v oscdump >/dev/null || { echo "SKIP: oscdump (Debian liblo-tools) absent"; exit 77; }
rm -rf "$work"; mkdir -p "$work"; cd "$work"
port=$((20000 + RANDOM % 20000))
# Scanner frame: 0 deg to the right, 90 deg ahead. The scanner sits 0.85 m below the film's centre
# looking up the film, so scanner (x, y) is S (x, y - 0.85).
cat > world.json <<JSON
{
  "walls": [[[-2.0, -0.2], [-2.0, 2.4], [2.0, 2.4], [2.0, -0.2]]],
  "fingers": [
    {"radius_m": 0.01, "keys": [{"t": 5.0, "pos_m": [0.3, 0.9]}, {"t": 7.0, "pos_m": [0.3, 0.9]}]},
    {"radius_m": 0.01, "keys": [{"t": 8.0, "pos_m": [-0.6, 0.4]}, {"t": 10.0, "pos_m": [0.2, 1.2]}]}
  ],
  "noise_m": 0.005, "duration_s": 0,
  "variant": {"fov_deg": 180, "resolution_deg": 0.5}
}
JSON
cat > installation.json <<JSON
{"version": 1, "screen": {"width_m": 2.0, "height_m": 1.5},
 "viewer": {"ipd_m": 0.064, "default_eye_front": [0, 0, 2], "default_eye_back": [0, 0, -2], "other_side": "spectator"},
 "outputs": [{"name": "front", "view": "front", "size_px": [320, 240], "mirror_x": false, "stereo": "mono"}],
 "scene": "scene.json",
 "touch": {"scanner": {"port": "$work/lms200"}, "placement": {"position_m": [0, -0.85], "rotation_deg": 90}}}
JSON
echo '{"version": 1, "background": [0, 0, 0], "models": []}' > scene.json

"$app" emulate-lms200 --world world.json --link "$work/lms200" --duration 14 > emulator.out 2> emulator.err &
emulator=$!
oscdump "$port" > tuio.txt 2> oscdump.err &
client=$!
trap 'kill $client $emulator 2>/dev/null || true' EXIT
sleep 0.5
# --uinput too: where /dev/uinput is missing (CI containers) it must fail clearly while TUIO and
# the events keep running; where it exists the device is created alongside.
"$app" touch --installation installation.json --tuio "127.0.0.1:$port" --uinput --print --duration 12 > events.txt 2> touch.err
sleep 0.3
kill $client 2>/dev/null || true
wait $emulator || true
cat touch.err

fail() { echo "FAIL: $*"; echo "--- events"; grep -v move events.txt || true; exit 1; }
downs=$(grep -c '^down' events.txt || true)
ups=$(grep -c '^up' events.txt || true)
[ "$downs" -eq 2 ] && [ "$ups" -eq 2 ] || fail "expected 2 downs and 2 ups, got $downs and $ups"
ids=$(grep -oE '^(down|move|up) id=[0-9]+' events.txt | awk '{print $2}' | sort -u | wc -l)
[ "$ids" -eq 2 ] || fail "expected 2 touch ids, got $ids"
# The held finger: S (0.3, 0.05), normalised (0.65, 0.4667). Every event of id 1 within 2 cm.
awk -F'[ =]' '$3 == 1 { dx = $5 - 0.3; dy = $7 - 0.05; e = sqrt(dx*dx + dy*dy); if (e > m) m = e; s += e; n++ }
  END { printf "hold: %d events, mean error %.1f mm, max %.1f mm\n", n, 1000*s/n, 1000*m; exit !(n > 20 && m < 0.02) }' events.txt \
  || fail "held finger off its scripted position"
# The drag starts at S (-0.6, -0.45) and ends at (0.2, 0.35): down and up within 3 cm of them.
awk -F'[ =]' '$3 == 2 && $1 == "down" { e = sqrt(($5+0.6)^2 + ($7+0.45)^2); printf "drag down error %.1f mm\n", 1000*e; exit !(e < 0.03) }' events.txt \
  || fail "drag down off its start"
awk -F'[ =]' '$3 == 2 && $1 == "up" { e = sqrt(($5-0.2)^2 + ($7-0.35)^2); printf "drag up error %.1f mm\n", 1000*e; exit !(e < 0.03) }' events.txt \
  || fail "drag up off its end"
# The TUIO client (liblo) decoded set messages for both ids, at the normalised positions.
grep -q '/tuio/2Dcur .* "set" 1 0\.6[45]' tuio.txt || fail "TUIO client saw no set for id 1 near x = 0.65"
grep -q '/tuio/2Dcur .* "set" 2 ' tuio.txt || fail "TUIO client saw no set for id 2"
grep -q '/tuio/2Dcur .* "fseq"' tuio.txt || fail "TUIO client saw no fseq"
if [ ! -e /dev/uinput ]; then
  grep -q 'uinput: cannot open /dev/uinput.*modprobe uinput.*other touch outputs keep running' touch.err \
    || fail "no clear uinput error without /dev/uinput"
fi
echo "PASS: $(grep -c 2Dcur tuio.txt) TUIO messages decoded"
