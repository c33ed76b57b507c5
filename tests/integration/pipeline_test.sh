#!/usr/bin/env bash
# End-to-end pipeline test: the real xrld driven by the real xrlctl runs the paper's pipeline on
# all three environments with the paper's budgets, downloads the report, and real headless
# Chromium renders index.html and reports every figure's rendered size; then bad input,
# cancellation and run-to-run determinism.
# Usage: pipeline_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

start_server

# The whole pipeline, followed live.
ctl pipeline --env all --watch --out "$work/report" >"$work/out.txt" 2>"$work/watch.err"
check '[[ $? -eq 0 ]]' "pipeline --env all --watch exits 0"
pipeline=$(sed -n 's/^pipeline \(j[0-9a-f]*\): .*/\1/p' "$work/out.txt")
check '[[ -n "$pipeline" ]]' "the pipeline's id is printed"
check '[[ $(grep -c "^\(CartPole-v1\|MountainCar-v0\|Acrobot-v1\) .*return" "$work/out.txt") -eq 18 ]]' \
  "a result line per agent as it finishes (18)"
check 'grep -q "^CartPole-v1 *tree d3 *[0-9]" "$work/out.txt"' "the final results table"
check 'grep -q "report: $work/report/index.html" "$work/out.txt"' "says where the report is"
check 'grep -q "CartPole-v1/train/teacher *SUCCEEDED" "$work/watch.err"' "child jobs shown on stderr"

r="$work/report"
check '[[ "$(json "$r/results.json" "len(d[\"envs\"])")" == 3 ]]' "results.json has 3 environments"
check '[[ "$(json "$r/results.json" "[len(e[\"agents\"]) for e in d[\"envs\"]]")" == "[6, 6, 6]" ]]' \
  "6 agents per environment"
check '[[ "$(json "$r/results.json" "[a[\"name\"] for a in d[\"envs\"][0][\"agents\"]]")" == "['"'"'teacher'"'"', '"'"'tree-d1'"'"', '"'"'tree-d2'"'"', '"'"'tree-d3'"'"', '"'"'tree-d4'"'"', '"'"'logreg'"'"']" ]]' \
  "teacher, trees d1-d4, logreg"
# Seeded teachers with the paper's budgets; bounds with margin below what seed 0 reaches.
check '[[ "$(json "$r/results.json" "d[\"envs\"][0][\"agents\"][0][\"mean_return\"] >= 475")" == True ]]' \
  "CartPole-v1 teacher solves it"
check '[[ "$(json "$r/results.json" "d[\"envs\"][1][\"agents\"][0][\"mean_return\"] >= -130")" == True ]]' \
  "MountainCar-v0 teacher reaches the flag quickly"
check '[[ "$(json "$r/results.json" "d[\"envs\"][2][\"agents\"][0][\"mean_return\"] >= -100")" == True ]]' \
  "Acrobot-v1 teacher solves it"
check '[[ "$(json "$r/results.json" "all(a[\"fidelity\"] is not None and 0 <= a[\"fidelity\"] <= 1 for e in d[\"envs\"] for a in e[\"agents\"][1:])")" == True ]]' \
  "every student has a fidelity in [0, 1]"
check '[[ $(wc -l <"$r/results.csv") -eq 19 ]]' "results.csv: header + 18 rows"
for env in cartpole-v1 mountaincar-v0 acrobot-v1; do
  for fig in returns importances-d3 logreg-weights tree-d3; do
    for ext in svg png; do
      check '[[ -s "$r/figures/$env-$fig.$ext" ]]' "figure $env-$fig.$ext"
    done
  done
  for d in 1 2 3 4; do
    check '[[ -s "$r/rules/$env-tree-d$d.json" && -s "$r/rules/$env-tree-d$d.txt" ]]' \
      "rules of $env tree d$d"
  done
done
check 'grep -q "|--- " "$r/rules/cartpole-v1-tree-d3.txt"' "text rules in export_text layout"
for agent in tree-d1 tree-d3 logreg; do
  check '[[ -s "$r/rules/acrobot-v1-$agent.onnx" && -s "$r/rules/acrobot-v1-$agent.c" ]]' \
    "acrobot-v1 $agent as ONNX and C"
done
check 'grep -q "int xrl_policy_cartpole_v1_tree_d3(const float obs\[4\])" "$r/rules/cartpole-v1-tree-d3.c"' \
  "the bundle's C function is named after environment and agent"

# The pipeline is a job with its children.
ctl -o json jobs list --parent "$pipeline" >"$work/children.json"
check '[[ "$(json "$work/children.json" "len(d[\"jobs\"])")" == 39 ]]' "39 child jobs (13 per environment)"
check '[[ "$(json "$work/children.json" "sorted(set(j[\"state\"] for j in d[\"jobs\"]))")" == "['"'"'SUCCEEDED'"'"']" ]]' \
  "every child succeeded"
check '[[ "$(json "$work/children.json" "all(j[\"parent\"] == \"$pipeline\" for j in d[\"jobs\"])")" == True ]]' \
  "every child names its pipeline"
ctl -o json jobs list --parent "$pipeline" --page-size 5 >"$work/children-paged.json"
check '[[ "$(json "$work/children-paged.json" "[j[\"id\"] for j in d[\"jobs\"]]")" == "$(json "$work/children.json" "[j[\"id\"] for j in d[\"jobs\"]]")" ]]' \
  "the children over pages of 5: the same 39 in the same order"
ctl -o json jobs get "$pipeline" >"$work/pipeline.json"
check '[[ "$(json "$work/pipeline.json" "d[\"kind\"], d[\"state\"]")" == "pipeline SUCCEEDED" ]]' \
  "the pipeline job SUCCEEDED"
# The typed result agrees with the report's results.json, agent by agent (float(): proto JSON
# prints 500.0 as 500).
check '[[ "$(json "$work/pipeline.json" "[(a[\"name\"], float(a[\"mean_return\"]), a[\"n_leaves\"]) for e in d[\"response\"][\"pipeline\"][\"envs\"] for a in e[\"agents\"]]")" == "$(json "$r/results.json" "[(a[\"name\"], float(a[\"mean_return\"]), a[\"n_leaves\"]) for e in d[\"envs\"] for a in e[\"agents\"]]")" ]]' \
  "PipelineResult agents = results.json agents"
check '[[ "$(json "$work/pipeline.json" "(p := d[\"response\"][\"pipeline\"])[\"files\"][0], len(p[\"files\"]) == sum(1 for _ in __import__(\"pathlib\").Path(\"$r\").rglob(\"*\") if _.is_file())")" == "index.html True" ]]' \
  "PipelineResult lists the bundle's files, index.html first"
check '[[ "$(json "$work/pipeline.json" "len(d[\"metrics\"][\"pipeline\"][\"agents\"]), len(d[\"metrics\"][\"pipeline\"][\"children\"])")" == "18 39" ]]' \
  "pipeline metrics: every agent and every child"
ctl report download "$pipeline" --out "$work/report2" >"$work/download.txt"
check '[[ $? -eq 0 ]] && cmp -s "$r/results.json" "$work/report2/results.json"' "report download gives the same bundle"
check 'grep -q "^CartPole-v1 *tree d3 *[0-9]" "$work/download.txt" && grep -q "report: $work/report2/index.html" "$work/download.txt"' \
  "report download prints the results table from the typed result"
ctl -o json report download "$pipeline" --out "$work/report3" >"$work/download.json" 2>/dev/null
check '[[ "$(json "$work/download.json" "d[\"report\"], len(d[\"envs\"])")" == "$pipeline 3" ]]' \
  "report download -o json prints the PipelineResult"

# Real headless Chromium renders the page; its script records each figure's rendered size.
chrome=(chromium --headless --no-sandbox --disable-gpu --disable-background-networking
  --user-data-dir="$work/chrome" --virtual-time-budget=10000)
"${chrome[@]}" --dump-dom "file://$r/index.html" >"$work/dom.html" 2>"$work/chrome.log"
check '[[ -s "$work/dom.html" ]]' "chromium dumped the DOM"
figures=$(sed -n 's/.*data-figures="\([0-9]*\)".*/\1/p' "$work/dom.html")
rendered=$(sed -n 's/.*data-figures-rendered="\([0-9]*\)".*/\1/p' "$work/dom.html")
# Per environment: returns, importances, depth-3 tree, logistic-regression weights (and the
# smallest solving tree when it is not the depth-3 one).
check '[[ "${figures:-0}" -ge 12 ]]' "at least 12 figures in the page ($figures)"
check '[[ "$rendered" == "$figures" ]]' "all $figures figures rendered"
check '[[ $(grep -o "data-rendered=\"[1-9][0-9]*x[1-9][0-9]*\"" "$work/dom.html" | wc -l) -eq "$figures" ]]' \
  "every figure has a non-zero size"
for id in returns importances tree-d3 logreg-weights; do
  check 'grep -q "id=\"fig-acrobot-v1-$id\"" "$work/dom.html"' "figure $id of Acrobot-v1"
done
"${chrome[@]}" --window-size=1200,3000 --screenshot="$work/shot.png" "file://$r/index.html" \
  >>"$work/chrome.log" 2>&1
# The screenshot is a PNG with many distinct colours (figures, not a blank page).
colours=$(python3 - "$work/shot.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
pos, idat, width, height = 8, b"", 0, 0
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
        channels = {2: 3, 6: 4}[ctype]
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw = zlib.decompress(idat)
stride = width * channels + 1
colours = set()
for y in range(0, height, 7):
    row = raw[y * stride + 1:(y + 1) * stride]  # filtered bytes: enough to tell blank from not
    for x in range(0, width * channels, channels * 5):
        colours.add(row[x:x + 3])
print(len(colours))
PY
)
check '[[ "${colours:-0}" -gt 50 ]]' "the screenshot is not blank ($colours colours)"

# Bad input: usage errors exit 2, server refusals exit 1 and name the field.
ctl pipeline --env Pong-v5 --wait >/dev/null 2>"$work/err.txt"
check '[[ $? -eq 1 ]] && grep -q -- "--env: " "$work/err.txt"' "unknown environment: exit 1 naming --env"
ctl pipeline --env all --depths 0 >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "depth 0: usage error"
ctl pipeline --seed 3 >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "--env missing: usage error"
train=$(json "$work/children.json" "[j[\"id\"] for j in d[\"jobs\"] if j[\"kind\"] == \"train\"][0]")
ctl report download "$train" --out "$work/nope" >/dev/null 2>"$work/err.txt"
check '[[ $? -eq 1 ]] && grep -q "report bundle" "$work/err.txt"' "a train job has no report"
check '[[ ! -e "$work/nope/index.html" ]]' "nothing written for a bad download"

# Cancelling a pipeline from another client cancels its children.
# (Seeds are any uint64: this one is 2^64-1.)
ctl -o json pipeline --env all --seed 18446744073709551615 >"$work/p2.json"
p2=$(json "$work/p2.json" "d['id']")
check '[[ "$(json "$work/p2.json" "d[\"spec\"][\"pipeline\"][\"seed\"]")" == 18446744073709551615 ]]' \
  "a pipeline seed of 2^64-1 is stored as is"
wait_state "$p2" RUNNING
check '[[ $? -eq 0 ]]' "second pipeline running"
ctl jobs cancel "$p2" >/dev/null
wait_state "$p2" CANCELLED
check '[[ $? -eq 0 ]]' "pipeline cancelled"
stopped=False
for _ in $(seq 1 100); do
  ctl -o json jobs list --parent "$p2" >"$work/c2.json"
  stopped=$(json "$work/c2.json" "len(d[\"jobs\"]) > 0 and all(j[\"done\"] for j in d[\"jobs\"])")
  [[ "$stopped" == True ]] && break
  sleep 0.1
done
check '[[ "$stopped" == True ]]' "its children are stopped"
check '[[ "$(json "$work/c2.json" "any(j[\"state\"] == \"CANCELLED\" for j in d[\"jobs\"])")" == True ]]' \
  "its children were cancelled"

# Determinism: the same seed gives the same CartPole-v1 results, bit for bit.
ctl pipeline --env CartPole-v1 --wait --out "$work/again" >/dev/null 2>&1
check '[[ $? -eq 0 ]]' "CartPole-v1 pipeline again"
same=$(python3 -c "
import json
a = json.load(open('$r/results.json'))['envs'][0]
b = json.load(open('$work/again/results.json'))['envs'][0]
keys = ('mean_return', 'std_return', 'fidelity', 'n_leaves')
print([[x[k] for k in keys] for x in a['agents']] == [[x[k] for k in keys] for x in b['agents']]
      and a['tree_rules'] == b['tree_rules'])")
check '[[ "$same" == True ]]' "same seed, same results and trees"

# Beyond behaviour cloning: the frontier of methods and depths, with its plot and verdict.
ctl pipeline --env CartPole-v1 --methods bc,dagger,viper --depths 1,2 --no-logreg --wait \
  --out "$work/frontier" >"$work/frontier.txt" 2>&1
check '[[ $? -eq 0 ]]' "pipeline with --methods bc,dagger,viper"
f="$work/frontier"
check '[[ "$(json "$f/results.json" "[a[\"name\"] for a in d[\"envs\"][0][\"agents\"]]")" == "['"'"'teacher'"'"', '"'"'tree-d1'"'"', '"'"'tree-d2'"'"', '"'"'dagger-tree-d1'"'"', '"'"'dagger-tree-d2'"'"', '"'"'viper-tree-d1'"'"', '"'"'viper-tree-d2'"'"']" ]]' \
  "a tree per method and depth"
check '[[ -s "$f/figures/cartpole-v1-frontier.svg" && -s "$f/figures/cartpole-v1-frontier.png" ]]' \
  "return-against-depth figure"
check 'grep -q "Smallest tree that solves CartPole-v1" "$f/index.html"' "the report names the smallest solving tree"
check 'grep -q "DAgger tree d2" "$work/frontier.txt"' "DAgger rows in the results table"
"${chrome[@]}" --dump-dom "file://$f/index.html" >"$work/dom2.html" 2>>"$work/chrome.log"
check 'grep -q "id=\"fig-cartpole-v1-frontier\"[^>]*data-rendered=\"[1-9][0-9]*x[1-9]" "$work/dom2.html" || grep -q "data-rendered=\"[1-9][0-9]*x[1-9][0-9]*\"[^>]*id=\"fig-cartpole-v1-frontier\"" "$work/dom2.html"' \
  "chromium renders the frontier figure"
check '[[ "$(sed -n "s/.*data-figures=\"\([0-9]*\)\".*/\1/p" "$work/dom2.html")" == "$(sed -n "s/.*data-figures-rendered=\"\([0-9]*\)\".*/\1/p" "$work/dom2.html")" ]]' \
  "every figure of the frontier report rendered"

# Continuous control beside a discrete environment, on small budgets: the env set names, the
# continuous table and the policy maps, and the methods refused for continuous actions.
ctl pipeline --env MountainCar-v0,continuous --timesteps 2048 --steps 400 --episodes 2 \
  --depths 1,2 --wait --out "$work/continuous" >"$work/continuous.txt" 2>&1
check '[[ $? -eq 0 ]]' "pipeline --env MountainCar-v0,continuous"
c="$work/continuous"
check '[[ "$(json "$c/results.json" "[e[\"env_id\"] for e in d[\"envs\"]]")" == "['"'"'MountainCar-v0'"'"', '"'"'Pendulum-v1'"'"', '"'"'MountainCarContinuous-v0'"'"']" ]]' \
  "'continuous' stands for Pendulum-v1 and MountainCarContinuous-v0"
check '[[ "$(json "$c/results.json" "[a[\"name\"] for a in d[\"envs\"][1][\"agents\"]]")" == "['"'"'teacher'"'"', '"'"'tree-d1'"'"', '"'"'tree-d2'"'"', '"'"'linear'"'"']" ]]' \
  "Pendulum-v1: teacher, regression trees d1-d2, linear"
check '[[ "$(json "$c/results.json" "all(a[\"action_mae\"] >= 0 and a[\"fidelity\"] is None for e in d[\"envs\"][1:] for a in e[\"agents\"][1:])")" == True ]]' \
  "continuous students: action MAE, no fidelity"
check 'grep -q "mae [0-9.]* r2" "$work/continuous.txt"' "the results table shows MAE and R2"
check 'grep -q "action MAE (on-policy)" "$c/index.html"' "the report's continuous table"
for m in mountaincar-v0 pendulum-v1 mountaincarcontinuous-v0; do
  check '[[ -s "$c/figures/$m-policy-map-bc.svg" && -s "$c/figures/$m-policy-map-bc.png" ]]' \
    "policy map of $m"
done
check 'grep -q "Torque = " "$c/rules/pendulum-v1-tree-d2.txt"' "regression rules name the action"
"${chrome[@]}" --dump-dom "file://$c/index.html" >"$work/dom3.html" 2>>"$work/chrome.log"
check '[[ "$(sed -n "s/.*data-figures=\"\([0-9]*\)\".*/\1/p" "$work/dom3.html")" == "$(sed -n "s/.*data-figures-rendered=\"\([0-9]*\)\".*/\1/p" "$work/dom3.html")" ]]' \
  "every figure of the continuous report rendered"
ctl pipeline --env Pendulum-v1 --methods bc,tune >/dev/null 2>"$work/err.txt"
check '[[ $? -eq 1 ]] && grep -q -- "--methods tune does not apply" "$work/err.txt" && ! grep -q "METHOD_TUNE" "$work/err.txt"' \
  "tune with a continuous environment: exit 1 naming --methods tune"

finish
