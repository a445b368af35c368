#!/usr/bin/env bash
# accept-goldens.sh [BUILD_DIR]: after a deliberate change to what the renderer draws, re-renders
# the golden images of tests/viewer/golden/ with the current build and overwrites them. Look at
# the new images (and `git diff --stat tests/viewer/golden`) before committing them.
# BUILD_DIR defaults to build/release. See docs/rendering.md.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
cmake --build "$build" --target viewer_render_test
FOG_ACCEPT_GOLDENS=1 "$build/tests/viewer/viewer_render_test" --gtest_filter='RenderTest.GoldenImages'
echo "accept-goldens: wrote $(ls tests/viewer/golden/*.png | wc -l) goldens to tests/viewer/golden/; review them, then commit"
