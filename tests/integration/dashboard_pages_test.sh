#!/usr/bin/env bash
# Every page of the dashboard (xrld --http) read as a user reads it: a server holding one job of
# every kind (train, collect, tree and logistic-regression distills, evaluate, pipeline with its
# children, upload, import), each job's page and the jobs tables opened in one headless Chromium
# (tests/integration/dashboard_probe.py), and the visible text checked: no "undefined", no "NaN",
# no raw enum names (STUDENT_TREE, METHOD_BC, ...); evaluate rows name their policy, distill rows
# their depth, the explain form the environment's feature names, an evaluate page its returns.
# Usage: dashboard_pages_test.sh XRLD XRLCTL TESTDATA
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

free_port() { /usr/bin/python3 -c "import socket; s=socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])"; }
hport=$(free_port)
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" --workers 2 \
  --http "127.0.0.1:$hport" >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
[[ -s "$work/port" ]] || { echo "FAIL: xrld did not start"; cat "$work/xrld.log"; exit 1; }
port=$(cat "$work/port")
base="http://127.0.0.1:$hport"
id_of() { json "$1" "d['id']"; }
# xrlctl's complaints are kept for the failure report.
ctl() { "$XRLCTL" --server "127.0.0.1:$port" "$@" 2>>"$work/ctl.err"; }

# One job of every kind, small.
ctl -o json submit train --env CartPole-v1 --timesteps 5120 --seed 3 --wait >"$work/train.json"
train=$(id_of "$work/train.json")
ctl -o json submit collect --teacher "$train" --steps 600 --wait >"$work/collect.json"
dataset=$(id_of "$work/collect.json")
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --wait >"$work/tree.json"
tree=$(id_of "$work/tree.json")
ctl -o json submit distill --dataset "$dataset" --student logreg --wait >"$work/logreg.json"
logreg=$(id_of "$work/logreg.json")
ctl -o json submit evaluate --policy "$tree" --episodes 12 --wait >"$work/evaluate.json"
evaluate=$(id_of "$work/evaluate.json")
head -n 31 "$DATA/reference/CartPole-v1_ppo_10k.csv" >"$work/small.csv"
ctl -o json datasets upload "$work/small.csv" --env CartPole-v1 >"$work/upload.json"
upload=$(id_of "$work/upload.json")
ctl rules get "$train" --format onnx --out "$work/teacher.onnx" >/dev/null
ctl -o json teachers import "$work/teacher.onnx" --env CartPole-v1 >"$work/import.json"
import=$(id_of "$work/import.json")
ctl -o json pipeline --env CartPole-v1 --timesteps 4096 --steps 400 --episodes 2 --depths 1 \
  >"$work/pipeline.json"
pipeline=$(id_of "$work/pipeline.json")
ctl jobs watch "$pipeline" >/dev/null 2>&1
ctl -o json jobs list --page-size 100 >"$work/all.json"
kinds=$(json "$work/all.json" "' '.join(sorted({j['kind'] for j in d['jobs']}))")
check '[[ "$kinds" == "collect distill evaluate import pipeline train upload" ]]' "the server holds a job of every kind ($kinds)"
check '[[ "$(json "$work/all.json" "all(j[\"state\"] == \"SUCCEEDED\" for j in d[\"jobs\"])")" == True ]]' \
  "every job succeeded"

# The pages: the jobs table, a filtered one, then every job's page, each read once it has drawn.
read_page='JSON.stringify({hash: location.hash, text: document.body.innerText,
  labels: [...document.querySelectorAll("#explain-inputs label")].map((l) => l.textContent.trim()),
  bins: Number((document.getElementById("returns") || {dataset: {}}).dataset.bins || 0),
  episodes: Number((document.getElementById("returns") || {dataset: {}}).dataset.episodes || 0)})'
/usr/bin/python3 - "$work/all.json" "$read_page" >"$work/steps.json" <<'PY'
import json, sys
jobs = json.load(open(sys.argv[1]))["jobs"]
read = sys.argv[2]
steps = [[2, read], [0, "void (location.hash = 'kind=distill')"], [2, read]]
for j in jobs:
    steps += [[0, f"void (location.hash = 'job={j['id']}')"], [2.5, read]]
print(json.dumps(steps))
PY
/usr/bin/python3 "$(dirname "$0")/dashboard_probe.py" "$work/chrome" "$base/#" "$(cat "$work/steps.json")" \
  >"$work/pages.json" 2>"$work/probe.err"
probe_rc=$?
check '[[ $probe_rc -eq 0 ]]' "Chromium read every page ($(cat "$work/probe.err"))"

# check_pages: one line per failed expectation.
/usr/bin/python3 - "$work/pages.json" "$work/all.json" "$tree" "$logreg" "$evaluate" >"$work/page_failures.txt" <<'PY'
import json, re, sys
reads = [json.loads(r) for r in json.load(open(sys.argv[1])) if r is not None]
jobs = {j["id"]: j for j in json.load(open(sys.argv[2]))["jobs"]}
tree, logreg, evaluate = sys.argv[3:6]
pages = {}
for r in reads:
    pages[r["hash"] or "#"] = r
enum = re.compile(r"\b(STUDENT|METHOD|Q_ESTIMATOR|JOB_STATE|JOB_VIEW)_[A-Z_]+\b")
def bad(where, text):
    for word in ("undefined", "NaN", "[object Object]", "null"):
        if word in text:
            at = text.index(word)
            print(f"{where}: shows {word!r}: ...{text[max(0, at - 60):at + 20]!r}")
    m = enum.search(text)
    if m:
        print(f"{where}: shows the raw enum name {m.group(0)}")
expected = ["#", "#kind=distill"] + [f"#job={i}" for i in jobs]
for h in expected:
    if h not in pages:
        print(f"{h}: page not read")
for h, r in pages.items():
    bad(h, r["text"])
table = pages.get("#", {"text": ""})["text"]
distills = pages.get("#kind=distill", {"text": ""})["text"]
if f"episodes of {tree}" not in table:
    print(f"jobs table: the evaluate row does not name its policy {tree}")
if "tree, depth 2" not in distills:
    print("distill table: the tree row does not show its depth")
if "logistic regression" not in distills:
    print("distill table: the logistic regression row does not name its student")
for job in (tree, logreg):
    labels = pages.get(f"#job={job}", {"labels": []})["labels"]
    if labels[:4] != ["Cart Position", "Cart Velocity", "Pole Angle", "Pole Angular Velocity"]:
        print(f"{job}: the explain form's labels are {labels}, not CartPole's feature names")
ev = pages.get(f"#job={evaluate}", {"text": "", "bins": 0, "episodes": 0})
if ev["bins"] < 1 or ev["episodes"] != 12:
    print(f"evaluate page: the returns histogram has {ev['bins']} bins of {ev['episodes']} episodes, not 12")
for word in ("Evaluation", "mean return", "Returns", f"12"):
    if word not in ev["text"]:
        print(f"evaluate page: no {word!r} in its summary")
print(f"read {len(pages)} pages", file=sys.stderr)
PY
check_rc=$?
check '[[ $check_rc -eq 0 ]]' "the pages' checks ran"
while IFS= read -r line; do fail "$line"; done <"$work/page_failures.txt"
check '[[ $(json "$work/pages.json" "len(d)") -ge 10 ]]' "the probe read the pages"

kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""
if ((failures > 0)); then tail -n 20 "$work/xrld.log"; tail -n 20 "$work/ctl.err"; fi
finish
