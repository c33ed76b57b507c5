#!/usr/bin/env bash
# Idle memory of xrld after 10 and after N small finished jobs, and ListJobs latency (BASIC and
# FULL pages) at N jobs. Usage: bench/job_scale_bench.sh [BUILD_DIR] [N]   (default build 10000)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
n=${2:-10000}
cmake --build "$build" --target xrld job_scale_bench >/dev/null
source bench/lib.sh
"$build/bin/xrld" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" \
  --workers 2 --log-level warn >"$work/xrld.log" 2>&1 &
server=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
"$build/bin/job_scale_bench" --server "127.0.0.1:$(cat "$work/port")" --pid "$server" \
  --csv tests/testdata/reference/CartPole-v1_ppo_10k.csv --jobs "$n"
echo "jobs_db_bytes $(stat -c %s "$work/data/jobs.db")"
