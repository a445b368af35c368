#!/usr/bin/env bash
# Touch calibration end to end, as on site: the LMS200 emulator's finger visits the nine default
# targets (3x3 at 10/50/90 % of the film, row by row from the top-left) while
# `fogscreen-calibrate touch --headless` runs on the pty; the calibration file it writes is then
# used by `fogscreen touch`, and touches at three other points of the film must land within a few
# millimetres of the truth. The installation's placement is deliberately off (3 cm, 3 deg) from
# where the emulated scanner really is: the calibration must recover the truth.
# Usage: touch_calibration_e2e.sh FOGSCREEN FOGSCREEN_CALIBRATE WORKDIR
set -euo pipefail
app="$1"; calibrate="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }

# True scanner placement in S: position (0.03, -0.88), straight-ahead axis at 93 deg from +x.
# S = p + R(rot - 90) s  =>  s = R(90 - rot) (S - p).
to_scanner() {  # S x y -> scanner-frame "x, y"
  awk -v X="$1" -v Y="$2" 'BEGIN { a = (90 - 93) * atan2(0, -1) / 180; dx = X - 0.03; dy = Y + 0.88;
    printf "%.5f, %.5f", cos(a) * dx - sin(a) * dy, sin(a) * dx + cos(a) * dy }'
}
finger() {  # t0 t1 S-x S-y
  local p; p=$(to_scanner "$3" "$4")
  printf '{"radius_m": 0.01, "keys": [{"t": %s, "pos_m": [%s]}, {"t": %s, "pos_m": [%s]}]}' "$1" "$p" "$2" "$p"
}
world() {  # fingers...
  local IFS=,
  printf '{"walls": [[[-2.5, -0.3], [-2.5, 2.6], [2.5, 2.6], [2.5, -0.3]]], "fingers": [%s], "noise_m": 0.005, "duration_s": 0, "variant": {"fov_deg": 180, "resolution_deg": 0.5}}\n' "$*"
}
installation() {  # calibration_file or empty
  local cal=""
  [ -n "$1" ] && cal=", \"calibration_file\": \"$1\""
  cat <<JSON
{"version": 1, "screen": {"width_m": 2.0, "height_m": 1.5},
 "viewer": {"ipd_m": 0.064, "default_eye_front": [0, 0, 2], "default_eye_back": [0, 0, -2], "other_side": "spectator"},
 "outputs": [{"name": "front", "view": "front", "size_px": [320, 240], "mirror_x": false, "stereo": "mono"}],
 "scene": "scene.json",
 "touch": {"scanner": {"port": "$work/lms200"}, "placement": {"position_m": [0.0, -0.85], "rotation_deg": 90}$cal}}
JSON
}
echo '{"version": 1, "background": [0, 0, 0], "models": []}' > scene.json

# 1. Calibration: targets at x = -0.8, 0, 0.8 and y = 0.6, 0, -0.6 (top row first), each held
#    for 1.8 s, 0.8 s apart, from t = 5 s (after the driver's start-up and the background learning).
fingers=()
t=5
for y in 0.6 0 -0.6; do
  for x in -0.8 0 0.8; do
    fingers+=("$(finger "$t" "$(awk -v t="$t" 'BEGIN { print t + 1.8 }')" "$x" "$y")")
    t=$(awk -v t="$t" 'BEGIN { print t + 2.6 }')
  done
done
world "${fingers[@]}" > calibration_world.json
installation "" > installation.json
"$app" emulate-lms200 --world calibration_world.json --link "$work/lms200" --duration 40 > emulator1.out 2> emulator1.err &
emulator=$!
trap 'kill $emulator 2>/dev/null || true' EXIT
sleep 0.5
"$calibrate" touch --installation installation.json --out touch_calibration.json --headless --timeout-s 60 \
  > calibrate.out 2> calibrate.err || { cat calibrate.out calibrate.err; fail "fogscreen-calibrate touch failed"; }
kill $emulator 2>/dev/null || true
wait $emulator 2>/dev/null || true
cat calibrate.out
rms=$(tail -1 calibrate.out | awk '$1 == "rms_mm" { print $2 }')
[ -n "$rms" ] || fail "the last line does not give the RMS residual in mm: $(tail -1 calibrate.out)"
awk -v r="$rms" 'BEGIN { exit !(r < 10) }' || fail "RMS residual $rms mm"
[ -s touch_calibration.json ] || fail "no calibration file written"

# 2. The runtime with the calibration: three touches at other points of the film.
checks=("0.4 0.3" "-0.5 -0.4" "0.7 -0.1")
fingers=()
t=4
for c in "${checks[@]}"; do
  set -- $c
  fingers+=("$(finger "$t" "$(awk -v t="$t" 'BEGIN { print t + 2 }')" "$1" "$2")")
  t=$(awk -v t="$t" 'BEGIN { print t + 3 }')
done
world "${fingers[@]}" > check_world.json
installation "touch_calibration.json" > installation_calibrated.json
"$app" emulate-lms200 --world check_world.json --link "$work/lms200" --duration 16 > emulator2.out 2> emulator2.err &
emulator=$!
sleep 0.5
"$app" touch --installation installation_calibrated.json --print --duration 14 > events.txt 2> touch.err
wait $emulator 2>/dev/null || true
i=0
worst=0
for c in "${checks[@]}"; do
  set -- $c
  i=$((i + 1))
  err=$(awk -F'[ =]' -v id="$i" -v X="$1" -v Y="$2" '$3 == id { sx += $5; sy += $7; n++ }
    END { if (n == 0) { print "none"; exit } printf "%.1f", 1000 * sqrt((sx/n - X)^2 + (sy/n - Y)^2) }' events.txt)
  [ "$err" != none ] || { grep -v move events.txt || true; fail "no touch $i at ($1, $2)"; }
  echo "touch $i at ($1, $2): mean position error $err mm"
  worst=$(awk -v a="$worst" -v b="$err" 'BEGIN { print (b > a ? b : a) }')
done
awk -v w="$worst" 'BEGIN { exit !(w < 8) }' || fail "worst mean position error $worst mm (limit 8 mm)"
echo "PASS: calibration RMS $rms mm, worst touch error after calibration $worst mm"
