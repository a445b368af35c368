#!/usr/bin/env bash
# run-fuzzer.sh FUZZER WORKDIR SECONDS [SEED_DIR]: runs a libFuzzer target for SECONDS over a
# working corpus (seeded from SEED_DIR) and fails on any crash, leak or sanitizer report.
set -euo pipefail
fuzzer="$1"; work="$2"; seconds="$3"; seeds="${4:-}"
mkdir -p "$work" "$work/artifacts"
dirs=("$work")
if [ -n "$seeds" ] && [ -d "$seeds" ]; then dirs+=("$seeds"); fi
exec "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "${dirs[@]}"
