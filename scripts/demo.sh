#!/usr/bin/env bash
# The main job on a fresh machine: installs the missing Debian packages, builds the release tree
# (both only when needed, so a second run is fast) and runs the demo exhibit on the bundled default
# installation. Until the live runtime (`fogscreen run` / `fogscreen demo`) lands, the demo is:
# `fogscreen info` on the bundled models, then off-screen renders of both projector outputs and of
# what a viewer sees on each side, from a viewer in front of the film, one close to it off-centre,
# and one behind it. Images go to ./fogscreen-demo/ (or the folder given as the first argument).
# Works as root and as a user with sudo.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$(realpath -m "${1:-fogscreen-demo}")"
"$root/scripts/setup.sh" release
app="$root/build/release/viewer/app/fogscreen"
content="$root/build/release/content/default"

echo "== fogscreen info: the bundled models"
"$app" info "$content/room.ply" "$content/sculpture.obj"

mkdir -p "$out"
# name : eye midpoint X,Y,Z in the screen frame S (metres; +z is the front side)
for shot in "front-centre:0,0.1,2.2" "front-close-left:-0.6,0.2,0.8" "back-right:0.5,0.1,-1.8"; do
  name="${shot%%:*}"
  eye="${shot#*:}"
  echo "== fogscreen render: viewer at $eye ($name)"
  "$app" render --eye "$eye" --views --out "$out/$name"
done
echo "demo: wrote the projector outputs and both views of each viewer position to $out/"
ls "$out"/*
