#!/usr/bin/env bash
# fogscreen-calibrate tracker, projector and camera headless, as an installer runs them, and the
# files they write fed to the runtime's tools:
#  - tracker: a head recording in the tracker frame (written here: a tracker mounted 30 deg turned
#    about y and shifted, a target held at the film's corners and centre with 1 mm noise) -> the
#    tracker calibration file -> `fogscreen track` replaying the same recording with it lands the
#    held points on their places in S;
#  - projector: corners written into the installation, a folded corner pin refused with a message,
#    and `fogscreen render` accepting the result;
#  - camera: OpenCV's own chessboard photos (Debian's opencv-doc) -> FileStorage YAML.
# Usage: calibrate_cli_test.sh FOGSCREEN FOGSCREEN_CALIBRATE WORKDIR
set -euo pipefail
app="$1"; calibrate="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"; cd "$work"
fail() { echo "FAIL: $*"; exit 1; }

cat > installation.json <<'JSON'
{"version": 1, "screen": {"width_m": 2.0, "height_m": 1.5},
 "viewer": {"ipd_m": 0.064, "default_eye_front": [0, 0, 2], "default_eye_back": [0, 0, -2], "other_side": "spectator"},
 "outputs": [{"name": "front", "view": "front", "size_px": [320, 240], "mirror_x": true, "stereo": "mono"}],
 "scene": "scene.json",
 "tracking": {"source": "replay", "replay": {"file": "holds.rec", "realtime": false}}}
JSON
echo '{"version": 1, "background": [0, 0, 0], "models": []}' > scene.json

# --- tracker: p_T = R^T (p_S - t), R = rot_y(30 deg), t = (0.2, -0.1, 0.5).
awk 'BEGIN {
  srand(7); pi = atan2(0, -1); a = 30 * pi / 180; c = cos(a); s = sin(a);
  n = split("-1 0.75 1|1 0.75 1|1 -0.75 1|-1 -0.75 1|0 0 1", P, "|");
  print "{\"format\": \"fogscreen-head-recording\", \"version\": 1, \"frame\": \"tracker\", \"source\": \"test tracker\"}";
  t = 0; dt = 1e9 / 60;
  for (i = 1; i <= n; i++) {
    split(P[i], q, " "); split(P[i < n ? i + 1 : i], r, " ");
    for (k = 0; k < 150; k++) {   # 1.5 s hold, then 0.5 s moving to the next point
      f = k < 90 ? 0 : (k - 90) / 60;
      x = q[1] + f * (r[1] - q[1]); y = q[2] + f * (r[2] - q[2]); z = q[3] + f * (r[3] - q[3]);
      x += (rand() - 0.5) * 0.002; y += (rand() - 0.5) * 0.002; z += (rand() - 0.5) * 0.002;
      dx = x - 0.2; dy = y + 0.1; dz = z - 0.5;        # p_S - t
      tx = c * dx - s * dz; ty = dy; tz = s * dx + c * dz;  # R^T for rot_y
      printf "{\"t_ns\": %.0f, \"p\": [%.6f, %.6f, %.6f], \"c\": 1}\n", t, tx, ty, tz; t += dt;
    }
  }
}' > holds.rec
"$calibrate" tracker --installation installation.json --out tracker_calibration.json --recording holds.rec --headless \
  > tracker.out 2> tracker.err || { cat tracker.out tracker.err; fail "fogscreen-calibrate tracker failed"; }
cat tracker.out
[ -s tracker_calibration.json ] || fail "no tracker calibration file"
# The runtime's tool with the calibration: the held centre point must come out at (0, 0, 1) in S.
sed 's/"tracking": {/"tracking": {"calibration_file": "tracker_calibration.json", /' installation.json > installation_calibrated.json
"$app" track --installation installation_calibrated.json --json --duration 4 > track.jsonl 2> track.err || { cat track.err; fail "fogscreen track failed"; }
# Samples 5*150 - 60 + 10 .. +80: inside the last hold (the centre point).
line=$(sed -n '710p' track.jsonl)
[ -n "$line" ] || fail "fogscreen track replayed only $(wc -l < track.jsonl) samples"
echo "centre hold through the calibration: $line"
echo "$line" | grep -oE '"position_m":\[[^]]*\]' | awk -F'[][,]' '{ e = sqrt($2^2 + $3^2 + ($4 - 1)^2); printf "tracker error at the centre %.1f mm\n", 1000 * e; exit !(e < 0.005) }' \
  || fail "calibrated centre hold is off"

# --- projector
"$calibrate" projector --installation installation.json --headless --corners "12,6 310,0 320,240 0,232" > projector.out 2>&1 \
  || { cat projector.out; fail "projector --corners failed"; }
grep -q warp_corners_px installation.json || fail "warp_corners_px not written"
if "$calibrate" projector --installation installation.json --headless --corners "320,0 0,0 0,240 320,240" > folded.out 2>&1; then
  fail "a mirrored/folded corner pin was accepted"
fi
grep -qi convex folded.out || fail "no clear message for a folded corner pin: $(cat folded.out)"
"$app" render --installation installation.json --eye 0,0,2 --out render > render.out 2>&1 || { cat render.out; fail "render refused the calibrated installation"; }
[ -s render/front.png ] || fail "no render/front.png"

# --- camera (real photos from Debian's opencv-doc, when installed)
samples=/usr/share/doc/opencv-doc/examples/data
if [ -f "$samples/left01.jpg" ]; then
  "$calibrate" camera --squares 10x7 --square-mm 25 --headless --out camera.yml "$samples"/left0[1-9].jpg "$samples"/left1[1-4].jpg \
    > camera.out 2> camera.err || { cat camera.out camera.err; fail "camera calibration failed"; }
  rep=$(tail -1 camera.out | awk '$1 == "reprojection_px" { print $2 }')
  echo "camera: reprojection error $rep px"
  awk -v r="$rep" 'BEGIN { exit !(r > 0 && r < 0.5) }' || fail "reprojection error $rep px"
  grep -q camera_matrix camera.yml || fail "camera.yml has no camera_matrix"
else
  echo "camera part skipped: $samples absent (install Debian's opencv-doc)"
fi
echo PASS
