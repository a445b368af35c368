#!/usr/bin/env bash
# The main job on a fresh machine: installs the missing Debian packages, builds the release tree
# (both only when needed, so a second run is fast), prints `fogscreen info` of the bundled models
# and runs the demo exhibit: `fogscreen demo` on the bundled default installation with an emulated
# LMS200 (a scripted finger turns and pinches the room's sculpture, taps the fog to walk through
# the acquired building that the build simulated and reconstructed, taps back and turns the
# sculpture from the back) and a simulated viewer who walks up to the film, moves side to
# side, walks through it and looks back. With a display it opens the preview window (Esc quits; arrows, +/-, R, H, Tab work);
# without one it renders ~20 s off-screen into an MJPG video and PNG frames of both outputs in
# ./fogscreen-demo/ (or the folder given as the first argument). Further arguments go to
# `fogscreen demo` (e.g. --offscreen, --duration 30). Works as root and as a user with sudo.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$(realpath -m "${1:-fogscreen-demo}")"
shift || true
# Only what the demo needs: the app, the bundled content and the demo's acquired building (the
# tests and benchmarks are built by scripts/test.sh).
"$root/scripts/setup.sh" release fogscreen fog_default_content fog_demo_acquisition
app="$root/build/release/apps/fogscreen/fogscreen"
content="$root/build/release/content/default"

echo "== fogscreen info: the bundled models"
models=("$content/room.ply" "$content/sculpture.obj")
[ -f "$content/acquisition/cache/laser.ply" ] && models+=("$content/acquisition/cache/laser.ply")
"$app" info "${models[@]}"

echo "== fogscreen demo: the bundled installation with an emulated scanner and viewer"
"$app" demo --out "$out" "$@"
if [ -d "$out" ]; then
  echo "demo: files in $out/:"
  ls "$out"
fi
