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
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"

echo "| seed | wall (s) | env | teacher | tree d1 | d2 | d3 | d4 | logreg | d3 vs teacher |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for seed in "${seeds[@]}"; do
  timed_pipeline "$work/report-$seed" --env all --seed "$seed"
  python3 - "$work/report-$seed/results.json" "$seed" "$wall" <<'PY'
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
