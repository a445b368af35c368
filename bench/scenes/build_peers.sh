#!/bin/sh
# Builds the peer PLY readers' adapters (bench/scenes/peers/*_load.cpp) against their checkouts:
#   bench/scenes/build_peers.sh PEER_DIR [OUT_DIR]
# PEER_DIR holds miniply/, tinyply/ and happly/ (their public repositories, cloned outside this
# one; nothing of theirs is copied here). A peer that is absent or does not build is skipped with a
# message. Binaries go to OUT_DIR (default build/peers): miniply_load, tinyply_load, happly_load.
set -u
here=$(cd "$(dirname "$0")" && pwd)
peers=${1:?usage: build_peers.sh PEER_DIR [OUT_DIR]}
out=${2:-build/peers}
mkdir -p "$out"
cxx=${CXX:-g++}
flags="-O3 -DNDEBUG -std=c++17 -w -I$here/peers"
build() {
  name=$1; shift
  if [ ! -d "$peers/$name" ]; then
    echo "skip $name: $peers/$name is absent"
    return
  fi
  if "$cxx" $flags "$@" -o "$out/${name}_load" 2>"$out/${name}_build.log"; then
    echo "built $out/${name}_load"
  else
    echo "skip $name: build failed (see $out/${name}_build.log)"
  fi
}
build miniply -I"$peers/miniply" "$here/peers/miniply_load.cpp" "$peers/miniply/miniply.cpp"
printf '#define TINYPLY_IMPLEMENTATION\n#include "tinyply.h"\n' >"$out/tinyply_impl.cpp"
build tinyply -I"$peers/tinyply/source" "$here/peers/tinyply_load.cpp" "$out/tinyply_impl.cpp"
build happly -I"$peers/happly" "$here/peers/happly_load.cpp"
