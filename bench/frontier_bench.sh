#!/usr/bin/env bash
# The tree-size frontier through the real server: for each seed, a fresh xrld (2 workers) runs
# `xrlctl pipeline --env all --frontier --wait` (trees of depth 1-6 by behaviour cloning, DAgger
# and VIPER, plus logistic regressions, all evaluated over 100 episodes) and the table of mean
# return per method and depth is printed as Markdown, with the smallest tree that solves each
# environment and the depth-2 / depth-3 figures against the issue's targets.
# Usage: bench/frontier_bench.sh [BUILD_DIR] [SEED...]   (default: build, seeds 0 1 2)
set -euo pipefail
build=${1:-build}
shift || true
seeds=("$@")
((${#seeds[@]})) || seeds=(0 1 2)
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"

for seed in "${seeds[@]}"; do
  timed_pipeline "$work/report-$seed" --env all --frontier --seed "$seed"
  python3 - "$work/report-$seed/results.json" "$seed" "$wall" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
seed, wall = sys.argv[2], float(sys.argv[3])
solved = {"CartPole-v1": 475, "MountainCar-v0": -110, "Acrobot-v1": -100}
print(f"\nseed {seed}: {wall:.1f} s for the whole frontier\n")
print("| env | teacher | method | d1 | d2 | d3 | d4 | d5 | d6 | smallest solving (leaves) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for e in d["envs"]:
    agents = e["agents"]
    teacher = agents[0]["mean_return"]
    for method in ["bc", "dagger", "viper"]:
        trees = sorted((a for a in agents if a["method"] == method and a["n_leaves"] > 0),
                       key=lambda a: a["max_depth"])
        small = next((a for a in trees if a["mean_return"] >= solved[e["env_id"]]), None)
        cells = " | ".join(f"{a['mean_return']:.1f}" for a in trees)
        verdict = f"d{small['max_depth']} ({small['n_leaves']})" if small else "none"
        print(f"| {e['env_id']} | {teacher:.1f} | {method} | {cells} | {verdict} |")
PY
done
