#!/usr/bin/env bash
# What an idle xrld costs: starts a fresh server (SQLite store, default flags, and once with
# --http), submits nothing, and reads its user + system CPU time from /proc over SECONDS.
# Prints a Markdown table. Usage: bench/idle_bench.sh [BUILD_DIR] [SECONDS]   (default: build, 20)
set -euo pipefail
build=${1:-build}
seconds=${2:-20}
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"
ticks_per_second=$(getconf CLK_TCK)

echo "| server | CPU seconds in ${seconds} s | cores |"
echo "|---|---|---|"
for http in "" "--http 127.0.0.1:0"; do
  rm -rf "$work/data" "$work/port"
  # shellcheck disable=SC2086
  "$build/bin/xrld" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" \
    $http >"$work/xrld.log" 2>&1 &
  server=$!
  for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  sleep 2  # start-up done
  before=$(awk '{print $14 + $15}' "/proc/$server/stat")
  sleep "$seconds"
  after=$(awk '{print $14 + $15}' "/proc/$server/stat")
  kill -TERM "$server"
  wait "$server" 2>/dev/null || true
  python3 -c "t=($after-$before)/$ticks_per_second; print(f'| xrld ${http:-(gRPC only)} | {t:.2f} | {t/$seconds:.4f} |')"
done
