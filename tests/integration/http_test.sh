#!/usr/bin/env bash
# xrld --http end to end: a real Prometheus (Debian's prometheus, temporary config and data dir,
# scraping 127.0.0.1 every second with the bearer token) scrapes /metrics while jobs run, and
# real headless Chromium opens the dashboard (jobs table, live training curve, tree picture,
# explanation form, login prompt, screenshot); then bad input over plain HTTP.
# Usage: http_test.sh XRLD XRLCTL
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=""
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"
prom_pid=""
stop_prometheus() {
  if [[ -n "$prom_pid" ]] && kill -0 "$prom_pid" 2>/dev/null; then kill "$prom_pid"; wait "$prom_pid"; fi
}
trap 'stop_prometheus; cleanup' EXIT

free_port() { /usr/bin/python3 -c "import socket; s=socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])"; }

token=t0k3n-$RANDOM$RANDOM
echo "$token" >"$work/token"
chmod 600 "$work/token"
hport=$(free_port)
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" --workers 2 \
  --auth-token-file "$work/token" --http "127.0.0.1:$hport" >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
[[ -s "$work/port" ]] || { echo "FAIL: xrld did not start"; cat "$work/xrld.log"; exit 1; }
port=$(cat "$work/port")
ctl() { "$XRLCTL" --server "127.0.0.1:$port" --token-file "$work/token" "$@"; }
base="http://127.0.0.1:$hport"
# get PATH [curl args...]: prints the HTTP status, the body goes to $work/body.
get() { local p=$1; shift; curl -s -o "$work/body" -w '%{http_code}' "$@" "$base$p"; }
auth=(-H "Authorization: Bearer $token")

check '[[ "$(get /healthz)" == 200 ]]' "/healthz open without a token"
check '[[ "$(get /metrics)" == 401 ]]' "/metrics refused without the token"
check '[[ "$(get /api/v1/jobs)" == 401 ]]' "the API refused without the token"
check '[[ "$(get /metrics -H "Authorization: Bearer wrong")" == 401 ]]' "/metrics refused with a wrong token"

# Prometheus, scraping this xrld only.
pport=$(free_port)
cat >"$work/prometheus.yml" <<YML
global:
  scrape_interval: 1s
  evaluation_interval: 1s
scrape_configs:
  - job_name: xrld
    authorization:
      type: Bearer
      credentials_file: $work/token
    static_configs:
      - targets: ["127.0.0.1:$hport"]
YML
prometheus --config.file="$work/prometheus.yml" --storage.tsdb.path="$work/prom" \
  --web.listen-address="127.0.0.1:$pport" >"$work/prometheus.log" 2>&1 &
prom_pid=$!
# promql EXPR: prints the query's result vector as JSON (empty list when none).
promql() {
  curl -s --get "http://127.0.0.1:$pport/api/v1/query" --data-urlencode "query=$1" |
    /usr/bin/python3 -c "import json,sys; d=json.load(sys.stdin); print(json.dumps(d['data']['result']))" 2>/dev/null
}

# Small finished jobs: a teacher, its dataset, a depth-2 tree.
ctl -o json submit train --env CartPole-v1 --timesteps 5120 --seed 3 --wait >"$work/train.json"
train=$(json "$work/train.json" "d['id']")
ctl -o json submit collect --teacher "$train" --steps 800 --wait >"$work/collect.json"
dataset=$(json "$work/collect.json" "d['id']")
ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --wait >"$work/tree.json"
tree=$(json "$work/tree.json" "d['id']")
check '[[ "$(json "$work/tree.json" "d[\"state\"]")" == SUCCEEDED ]]' "the tree job succeeded"
# A small pipeline: its report through the dashboard's link.
ctl -o json pipeline --env CartPole-v1 --timesteps 5120 --steps 800 --episodes 3 --depths 1 \
  --no-logreg >"$work/pipeline.json"
pipeline=$(json "$work/pipeline.json" "d['id']")
ctl jobs watch "$pipeline" >/dev/null 2>&1
check '[[ "$(get "/api/v1/jobs/$pipeline/report" "${auth[@]}")" == 200 ]] && grep -q "CartPole-v1" "$work/body" && grep -qi "<html" "$work/body"' \
  "the pipeline's report page is served"
check '[[ "$(get "/api/v1/jobs/$train/report" "${auth[@]}")" == 409 ]] && grep -q "no report" "$work/body"' \
  "a train job has no report: 409"
# A longer training run, followed live (cancelled at the end).
ctl -o json submit train --env CartPole-v1 --timesteps 50000000 --seed 1 >"$work/long.json"
long=$(json "$work/long.json" "d['id']")
wait_state "$long" RUNNING
check '[[ $? -eq 0 ]]' "the long training runs"

# /metrics itself.
check '[[ "$(get /metrics "${auth[@]}")" == 200 ]]' "/metrics with the token"
cp "$work/body" "$work/metrics.txt"
check 'grep -q "^xrl_jobs{kind=\"train\",state=\"SUCCEEDED\"} 2$" "$work/metrics.txt"' "xrl_jobs counts the finished train jobs"
check 'grep -q "^xrl_jobs{kind=\"pipeline\",state=\"SUCCEEDED\"} 1$" "$work/metrics.txt"' "xrl_jobs counts the pipeline"
check 'grep -q "^xrl_jobs{kind=\"train\",state=\"RUNNING\"} 1$" "$work/metrics.txt"' "xrl_jobs counts the running train job"
check 'grep -q "^# TYPE xrl_job_duration_seconds histogram$" "$work/metrics.txt"' "job durations are a histogram"
check 'grep -q "^xrl_job_duration_seconds_count{kind=\"collect\"} 2$" "$work/metrics.txt"' "the collect jobs' durations observed"
check 'grep -q "^xrl_workers{pool=\"compute\"} 2$" "$work/metrics.txt"' "two compute workers"
check 'grep -q "^xrl_workers_busy{pool=\"compute\"} 1$" "$work/metrics.txt"' "one compute worker busy"
check 'grep -q "^xrl_rpc_handled_total{method=\"xrl.v1.JobService/SubmitJob\",code=\"OK\"} [1-9]" "$work/metrics.txt"' "SubmitJob calls counted"
check 'grep -q "^xrl_rpc_duration_seconds_bucket{method=\"xrl.v1.JobService/GetJob\",code=\"OK\",le=\"+Inf\"} [1-9]" "$work/metrics.txt"' "GetJob latency histogram"
check 'grep -q "^process_resident_memory_bytes [1-9]" "$work/metrics.txt"' "process RSS"
check 'grep -q "^xrl_sessions_open 0$" "$work/metrics.txt"' "sessions open"
check 'grep -q "^xrl_artifacts_size_bytes [1-9]" "$work/metrics.txt"' "artifact sizes"

# Prometheus sees the finished jobs and a non-zero training speed while the long run trains.
found_jobs="[]"
found_speed="[]"
for _ in $(seq 1 60); do
  found_jobs=$(promql 'xrl_jobs{state="SUCCEEDED"} > 0')
  found_speed=$(promql "xrl_train_steps_per_second{job_id=\"$long\"} > 0")
  [[ "$found_jobs" != "[]" && -n "$found_jobs" && "$found_speed" != "[]" && -n "$found_speed" ]] && break
  sleep 0.5
done
check '[[ "$(echo "$found_jobs" | /usr/bin/python3 -c "import json,sys; print(sorted(r[\"metric\"][\"kind\"] for r in json.load(sys.stdin)))")" == "['"'"'collect'"'"', '"'"'distill'"'"', '"'"'evaluate'"'"', '"'"'pipeline'"'"', '"'"'train'"'"']" ]]' \
  "Prometheus has xrl_jobs samples for every kind of finished job ($found_jobs)"
check '[[ "$found_speed" != "[]" && -n "$found_speed" ]]' "Prometheus has a non-zero steps/s sample of the running training"
check '[[ "$(promql "up{job=\"xrld\"}" | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)[0][\"value\"][1])")" == 1 ]]' \
  "Prometheus' scrape target is up"

# Headless Chromium (flags as in pipeline_test.sh).
chrome=(chromium --headless --no-sandbox --disable-gpu --disable-background-networking
  --user-data-dir="$work/chrome" --virtual-time-budget=4000)
dom() { "${chrome[@]}" --dump-dom "$1" 2>>"$work/chrome.log"; }
ctl -o json jobs list >"$work/all.json"
dom "$base/#token=$token" >"$work/jobs.html"
for id in "$train" "$dataset" "$tree" "$long"; do
  check 'grep -q "data-id=\"$id\"" "$work/jobs.html"' "the jobs table lists $id"
done
check '[[ $(grep -o "class=\"job-row\"" "$work/jobs.html" | wc -l) -eq $(json "$work/all.json" "len(d[\"jobs\"])") ]]' \
  "the jobs table has a row per job"
dom "$base/#token=$token&kind=distill" >"$work/distill.html"
check '[[ $(grep -o "class=\"job-row\"" "$work/distill.html" | wc -l) -eq $(grep -o "data-kind=\"distill\"" "$work/distill.html" | wc -l) ]] && grep -q "data-id=\"$tree\"" "$work/distill.html" && ! grep -q "data-kind=\"train\"" "$work/distill.html"' \
  "the kind filter shows only distill jobs"

# The live curve: the page follows the job's event stream, so it never goes idle: read its DOM
# twice, seconds apart, over the DevTools protocol.
probe() { /usr/bin/python3 "$(dirname "$0")/dashboard_probe.py" "$work/chrome-$1" "${@:2}"; }
points='document.getElementById(\"curve\").dataset.points'
probe live "$base/#token=$token&job=$long" "[[4, \"$points\"], [3, \"$points\"], [0, \"document.getElementById('job-state').textContent\"]]" \
  >"$work/live.json" 2>>"$work/chrome.log"
p1=$(json "$work/live.json" "d[0]")
p2=$(json "$work/live.json" "d[1]")
check '[[ "$(json "$work/live.json" "d[2]")" == RUNNING ]]' "the job page shows the run as RUNNING"
check '[[ "${p1:-0}" -ge 1 && "${p2:-0}" -gt "${p1:-0}" ]]' "the training curve gains points while it trains ($p1 then $p2)"
# Done with live figures: the long run stops (and leaves the cores to the browser).
ctl jobs cancel "$long" >/dev/null
wait_state "$long" CANCELLED
check '[[ $? -eq 0 ]]' "the long training is cancelled"

# The tree and the explanation form against xrlctl explain.
obs="0.01,0.2,-0.03,-0.4"
dom "$base/#token=$token&job=$tree" >"$work/tree.html"
check 'grep -q "id=\"tree\" data-rendered=\"[1-9][0-9]*x[1-9][0-9]*\"" "$work/tree.html"' "the tree SVG has a non-zero size"
check 'grep -q "|--- " "$work/tree.html"' "the rules are shown"
ctl -o json explain "$tree" --obs="$obs" >"$work/explain.json"
want=$(json "$work/explain.json" "d.get('action', 0)")
probe explain "$base/#token=$token&job=$tree&obs=$obs" "[[4, \"document.getElementById('explain-out').dataset.action\"], [0, \"document.getElementById('explain-out').textContent\"]]" \
  >"$work/explain-page.json" 2>"$work/probe.err"
got=$(json "$work/explain-page.json" "d[0]")
check '[[ -n "$got" && "$got" == "$want" ]]' "the explanation form gives xrlctl explain's action ($got vs $want)"
check 'grep -q "counterfactuals" "$work/explain-page.json"' "the form shows counterfactuals"

# No token: the login prompt, no data.
rm -rf "$work/chrome"
dom "$base/#job=$tree" >"$work/nologin.html"
check 'grep -q "<section id=\"login\">" "$work/nologin.html"' "without the token the login prompt shows"
check '! grep -q "job-row\|data-rendered=\"[1-9]\|$tree</h2>" "$work/nologin.html" && ! grep -q "distill job" "$work/nologin.html"' \
  "without the token no data shows"

# A screenshot of the tree's page is not blank.
"${chrome[@]}" --window-size=1200,1600 --screenshot="$work/shot.png" "$base/#token=$token&job=$tree" \
  >>"$work/chrome.log" 2>&1
colours=$(/usr/bin/python3 - "$work/shot.png" <<'PY'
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
check '[[ "${colours:-0}" -gt 20 ]]' "the screenshot is not blank ($colours colours)"

# Bad input.
check '[[ "$(get /no/such/page "${auth[@]}")" == 404 ]]' "unknown path: 404"
check '[[ "$(get /api/v1/nothing "${auth[@]}")" == 404 ]]' "unknown API path: 404"
check '[[ "$(get "/api/v1/jobs?page_size=abc" "${auth[@]}")" == 400 ]] && grep -q "page_size" "$work/body"' \
  "malformed page_size: 400 naming it"
check '[[ "$(get "/api/v1/jobs?state=DONE" "${auth[@]}")" == 400 ]] && grep -q "\"state: " "$work/body"' \
  "unknown state: 400 naming it"
check '[[ "$(get "/api/v1/jobs?page_size=5000" "${auth[@]}")" == 400 ]] && grep -q "page_size = 5000 is out of range" "$work/body"' \
  "page_size 5000: 400 with ListJobs' message"
check '[[ "$(get "/api/v1/jobs?colour=red" "${auth[@]}")" == 400 ]] && grep -q "colour: unknown query parameter" "$work/body"' \
  "unknown parameter: 400 naming it"
check '[[ "$(get "/api/v1/jobs/$tree?view=huge" "${auth[@]}")" == 400 ]] && grep -q "view" "$work/body"' \
  "bad view: 400 naming it"
check '[[ "$(get "/api/v1/jobs/../etc" "${auth[@]}" --path-as-is)" == 404 || "$(get "/api/v1/jobs/../etc" "${auth[@]}" --path-as-is)" == 400 ]]' \
  "a dotted job path is refused"
check '[[ "$(get /api/v1/jobs/jnothere "${auth[@]}")" == 400 ]] && grep -q "INVALID_ARGUMENT" "$work/body"' "malformed job id: 400"
check '[[ "$(get /api/v1/jobs/j0123456789abcdef "${auth[@]}")" == 404 ]]' "unknown job: 404"
head -c $((10 * 1024 * 1024)) /dev/zero | tr '\0' 'a' >"$work/big"
code=$(curl -s -o "$work/body" -w '%{http_code}' "${auth[@]}" -H "Content-Type: application/json" \
  --data-binary @"$work/big" "$base/api/v1/explain")
check '[[ "$code" == 413 ]]' "a 10 MB request is refused ($code)"
check '[[ "$(curl -s -o /dev/null -w "%{http_code}" "${auth[@]}" -X POST -d "{\"id\": 3" "$base/api/v1/explain")" == 400 ]]' \
  "malformed JSON: 400"
for p in "/static/../../../../etc/passwd" "/static/%2e%2e/%2e%2e/%2e%2e/etc/passwd" "/static/..%2f..%2f..%2fetc%2fpasswd" \
    "/static//etc/passwd" "/static/chart.js/../../../../etc/passwd" "/../../etc/passwd"; do
  code=$(get "$p" --path-as-is)
  check '[[ "$code" == 404 || "$code" == 400 ]] && ! grep -q "root:" "$work/body"' "no traversal through $p ($code)"
done
check '[[ "$(get /static/app.js)" == 200 ]] && grep -q "sessionStorage" "$work/body"' "the page's script is served"
check '[[ "$(get /static/chart.min.js)" == 200 ]] && grep -q "Chart.js v3" "$work/body"' "Chart.js served from libjs-chart.js"

kill -TERM "$server_pid"
wait "$server_pid"
check '[[ $? -eq 0 ]]' "xrld stops cleanly with the HTTP port open"
server_pid=""
if ((failures > 0)); then tail -n 30 "$work/xrld.log"; cat "$work/probe.err" 2>/dev/null; fi
finish
