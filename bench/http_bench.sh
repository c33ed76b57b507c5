#!/usr/bin/env bash
# The cost of xrld --http: the paper's pipeline (--env all, paper budgets) on a fresh xrld with and
# without the HTTP port, alternating, the HTTP runs scraped every second as Prometheus would (and
# one dashboard-style event stream following the pipeline); then the latency of GET /metrics on
# the server holding the finished pipeline's jobs. Prints Markdown.
# Usage: bench/http_bench.sh [BUILD_DIR] [RUNS]   (default: build, 3 runs of each)
set -euo pipefail
build=${1:-build}
runs=${2:-3}
work=$(mktemp -d)
server=""
trap 'kill -TERM $server 2>/dev/null || true; rm -rf "$work"' EXIT
free_port() { /usr/bin/python3 -c "import socket; s=socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])"; }

# run_pipeline http|plain: sets `wall` (submission to report on disk, seconds); leaves the server
# running (pid `server`, HTTP port `hport` for the http variant).
run_pipeline() {
  rm -rf "$work/data" "$work/port" "$work/report"
  local extra=()
  hport=""
  if [[ $1 == http ]]; then hport=$(free_port); extra=(--http "127.0.0.1:$hport"); fi
  "$build/bin/xrld" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" \
    --workers 2 "${extra[@]}" >"$work/xrld.log" 2>&1 &
  server=$!
  for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  local scraper="" start end
  if [[ -n "$hport" ]]; then
    (while true; do curl -s -o /dev/null "http://127.0.0.1:$hport/metrics"; sleep 1; done) &
    scraper=$!
  fi
  start=$(date +%s.%N)
  "$build/bin/xrlctl" --server "127.0.0.1:$(cat "$work/port")" -o json pipeline --env all \
    >"$work/p.json"
  local id
  id=$(/usr/bin/python3 -c "import json; print(json.load(open('$work/p.json'))['id'])")
  if [[ -n "$hport" ]]; then
    curl -s -N -o /dev/null "http://127.0.0.1:$hport/api/v1/jobs/$id/events" &
  fi
  "$build/bin/xrlctl" --server "127.0.0.1:$(cat "$work/port")" jobs watch "$id" >/dev/null 2>&1
  "$build/bin/xrlctl" --server "127.0.0.1:$(cat "$work/port")" report download "$id" \
    --out "$work/report" >/dev/null
  end=$(date +%s.%N)
  [[ -n "$scraper" ]] && kill "$scraper"
  wall=$(echo "$end - $start" | bc)
}
stop_server() { kill -TERM "$server"; wait "$server" 2>/dev/null || true; server=""; }

plain=()
http=()
for _ in $(seq 1 "$runs"); do
  run_pipeline plain; plain+=("$wall"); stop_server
  run_pipeline http; http+=("$wall")
  [[ ${#http[@]} -lt $runs ]] && stop_server
done
# The last HTTP server still runs, holding one finished pipeline (40 jobs).
lat=$(for _ in $(seq 1 200); do
  curl -s -o /dev/null -w '%{time_total}\n' "http://127.0.0.1:$hport/metrics"; done)
size=$(curl -s "http://127.0.0.1:$hport/metrics" | wc -c)
jobs=$(curl -s "http://127.0.0.1:$hport/metrics" | awk '/^xrl_jobs\{/ {s += $2} END {print s}')
stop_server
/usr/bin/python3 - "${plain[*]}" "${http[*]}" "$lat" "$size" "$jobs" <<'PY'
import statistics as st, sys
plain = [float(x) for x in sys.argv[1].split()]
http = [float(x) for x in sys.argv[2].split()]
lat = sorted(float(x) * 1000 for x in sys.argv[3].split())
print("| xrld | runs | pipeline wall (s), each | median |")
print("|---|---|---|---|")
print(f"| without --http | {len(plain)} | {', '.join(f'{x:.2f}' for x in plain)} | {st.median(plain):.2f} |")
print(f"| --http, /metrics scraped every 1 s + an event stream | {len(http)} | {', '.join(f'{x:.2f}' for x in http)} | {st.median(http):.2f} |")
print()
print(f"GET /metrics with {sys.argv[5]} jobs in the store ({sys.argv[4]} bytes), 200 requests: "
      f"median {st.median(lat):.2f} ms, p90 {lat[int(0.9 * len(lat))]:.2f} ms, max {lat[-1]:.2f} ms")
PY
