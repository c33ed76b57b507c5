#!/usr/bin/env bash
# The paper's pipeline through the real server, timed from the client: for each seed, starts a
# fresh xrld (2 workers, new data dir), runs `xrlctl pipeline --env all --wait` with the paper's
# budgets (teachers 100k / 1M / 1M steps), and records the wall time from submission to the report
# on disk, plus the results table. Prints a Markdown summary.
# Usage: bench/pipeline_bench.sh [BUILD_DIR] [SEED...]   (default: build, seeds 0)
set -euo pipefail
build=${1:-build}
shift || true
seeds=("$@")
((${#seeds[@]})) || seeds=(0)
work=$(mktemp -d)
trap 'kill -TERM $server 2>/dev/null || true; rm -rf "$work"' EXIT
server=""

echo "| seed | wall (s) | env | teacher | tree d1 | d2 | d3 | d4 | logreg | d3 vs teacher |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for seed in "${seeds[@]}"; do
  rm -rf "$work/data" "$work/port"
  "$build/bin/xrld" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" \
    --workers 2 >"$work/xrld.log" 2>&1 &
  server=$!
  for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  start=$(date +%s.%N)
  "$build/bin/xrlctl" --server "127.0.0.1:$(cat "$work/port")" pipeline --env all --seed "$seed" \
    --wait --out "$work/report-$seed" >/dev/null
  end=$(date +%s.%N)
  kill -TERM "$server"
  wait "$server" 2>/dev/null || true
  python3 - "$work/report-$seed/results.json" "$seed" "$(echo "$end - $start" | bc)" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for e in d["envs"]:
    r = {a["name"]: a["mean_return"] for a in e["agents"]}
    t, d3 = r["teacher"], r["tree-d3"]
    gap = (t - d3) / abs(t) * 100
    cells = " | ".join(f"{r[k]:.1f}" for k in ["teacher", "tree-d1", "tree-d2", "tree-d3", "tree-d4", "logreg"])
    print(f"| {sys.argv[2]} | {float(sys.argv[3]):.1f} | {e['env_id']} | {cells} | {gap:+.1f}% |")
PY
done
