#!/usr/bin/env bash
# Issue 25's defects end to end, on the real xrld and xrlctl: a second xrld on a data dir in use
# (refused, naming the first one's pid), a cancel of a RUNNING job across SIGKILL and restart,
# --max-dataset-rows on uploads, unary calls beside many WatchJob streams (--max-rpc-threads 16)
# and streams that outlive --max-watch-seconds, slowloris clients on --http while /healthz keeps
# answering, and invalid UTF-8 in an HTTP body.
# Usage: hostile_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

# start_in DIR [FLAGS...]: xrld on DIR (one worker), sets port and server_pid.
start_in() {
  local dir=$1
  shift
  rm -f "$work/port"
  "$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$dir" --workers 1 "$@" \
    >>"$work/xrld.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 200); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  [[ -s "$work/port" ]] || { echo "FAIL: xrld did not start"; cat "$work/xrld.log"; exit 1; }
  port=$(cat "$work/port")
}
stop_server() {
  kill -TERM "$server_pid" 2>/dev/null
  wait "$server_pid" 2>/dev/null
  server_pid=""
}
id_of() { json /dev/stdin "d['id']"; }
# wait_done ID SECONDS: polls until the job is finished.
wait_done() {
  for _ in $(seq 1 $(($2 * 10))); do
    ctl -o json jobs get "$1" --view basic >"$work/poll.json" 2>/dev/null
    case "$(json "$work/poll.json" "d['state']" 2>/dev/null)" in
      SUCCEEDED | FAILED | CANCELLED) return 0 ;;
    esac
    sleep 0.1
  done
  return 1
}

# --- Item 8: one xrld per data dir. ---
start_in "$work/d1"
# (Before the lock the second one started and ran: `timeout` ends it, status 124.)
timeout 10 "$XRLD" --listen 127.0.0.1:0 --data-dir "$work/d1" --workers 1 >"$work/second.out" 2>&1
status=$?
check '[[ $status -eq 1 ]] && grep -q "is in use by another xrld (pid $server_pid," "$work/second.out"' \
  "a second xrld on the same --data-dir refuses to start, naming the first one's pid"
check 'kill -0 "$server_pid" && ctl envs list >/dev/null' "the first one keeps serving"

# --- Item 3: a cancel of a RUNNING job survives SIGKILL and restart. One iteration of this
# training takes minutes, so the run is inside it when the cancel comes. ---
echo '{"num_envs": 64, "n_steps": 8192, "hidden": [256, 256]}' >"$work/slow.json"
slow=$(ctl -o json submit train --env CartPole-v1 --timesteps 5000000 --config "$work/slow.json" | id_of)
wait_state "$slow" RUNNING
sleep 0.5
ctl -o json jobs cancel "$slow" >"$work/cancel.json"
check '[[ "$(json "$work/cancel.json" "d[\"state\"]")" =~ ^(RUNNING|CANCELLED)$ ]]' "the cancel is accepted"
kill -KILL "$server_pid"
wait "$server_pid" 2>/dev/null
start_in "$work/d1"
wait_done "$slow" 20
ctl -o json jobs get "$slow" >"$work/slow.out.json"
check '[[ "$(json "$work/slow.out.json" "d[\"state\"]")" == CANCELLED ]]' \
  "after SIGKILL and restart the cancelled job is CANCELLED (not run again)"
check '[[ $(grep -c "job $slow (train) started" "$work/xrld.log") -eq 1 ]]' "it never started again"
stop_server

# --- Item 7: --max-dataset-rows applies to uploads as the rows arrive. ---
start_in "$work/d2" --max-dataset-rows 1000
csv="$DATA/reference/CartPole-v1_ppo_10k.csv"
head -n 5001 "$csv" >"$work/rows5000.csv"
head -n 1001 "$csv" >"$work/rows1000.csv"
ctl datasets upload "$work/rows5000.csv" --env CartPole-v1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "RESOURCE_EXHAUSTED: data: the upload passed this server.s limit of 1000 dataset rows (xrld --max-dataset-rows); refused at row [0-9]*" "$work/err"' \
  "a 5,000-row upload beyond --max-dataset-rows 1000 is refused naming the flag"
ctl -o json datasets upload "$work/rows1000.csv" --env CartPole-v1 >"$work/up.json" 2>"$work/err"
check '[[ "$(json "$work/up.json" "d[\"state\"]")" == SUCCEEDED ]]' "1,000 rows are accepted"
stop_server

# --- Item 5: 15 open WatchJob streams with --max-rpc-threads 16: unary calls still answer. ---
start_in "$work/d3" --max-rpc-threads 16
blocker=$(ctl -o json submit train --env CartPole-v1 --timesteps 5000000 | id_of)
queued=$(ctl -o json submit train --env CartPole-v1 --timesteps 5120 | id_of)
watchers=()
for i in $(seq 1 15); do
  ctl jobs watch "$queued" >/dev/null 2>"$work/watch.$i.err" &
  watchers+=($!)
done
sleep 2
ok=0
for what in "jobs get $queued" "jobs list" "envs list" "jobs get $blocker"; do
  # shellcheck disable=SC2086
  if ctl $what >/dev/null 2>"$work/unary.err"; then ok=$((ok + 1)); else cat "$work/unary.err"; fi
done
check '[[ $ok -eq 4 ]]' "GetJob, ListJobs and ListEnvironments answer beside 15 streams ($ok of 4)"
check 'grep -q "max-watch-streams" "$work"/watch.*.err' "streams beyond the caps are refused naming the flag"
ctl jobs cancel "$queued" >/dev/null 2>"$work/unary.err"
check '[[ $? -eq 0 ]]' "CancelJob answers beside them"
for pid in "${watchers[@]}"; do kill "$pid" 2>/dev/null; done
for pid in "${watchers[@]}"; do wait "$pid" 2>/dev/null; done
ctl jobs cancel "$blocker" >/dev/null 2>&1
stop_server
# A stream lasts --max-watch-seconds; xrlctl resumes it from the last version it saw.
start_in "$work/d4" --max-watch-seconds 1
train=$(ctl -o json submit train --env CartPole-v1 --timesteps 200000 | id_of)
ctl -o json jobs watch "$train" >"$work/watched.json" 2>"$work/err"
check '[[ $? -eq 0 ]] && grep -q "SUCCEEDED" "$work/watched.json"' \
  "a watch longer than --max-watch-seconds resumes and ends with the finished job"
stop_server

# --- Item 6: slowloris on --http. 16 clients from 127.0.0.2 send a header line a second;
# /healthz (from 127.0.0.1) must keep answering. ---
rm -f "$work/port"
hport=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/d5" --workers 1 \
  --http "127.0.0.1:$hport" >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 200); do curl -s -o /dev/null "http://127.0.0.1:$hport/healthz" && break; sleep 0.05; done
python3 - "$hport" >"$work/slow.txt" 2>&1 <<'PY' &
import socket, sys, time
port = int(sys.argv[1])
socks = []
for _ in range(16):
    s = socket.socket()
    s.bind(("127.0.0.2", 0))
    s.connect(("127.0.0.1", port))
    s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
    socks.append(s)
refused = 0
for s in socks:
    s.settimeout(0.05)
    try:
        if b" 503 " in s.recv(4096):
            refused += 1
    except OSError:
        pass
for _ in range(12):
    time.sleep(1)
    for s in socks:
        try:
            s.sendall(b"X-Slow: 1\r\n")
        except OSError:
            pass
print("refused", refused)
PY
slow_pid=$!
sleep 1
answered=0
for _ in $(seq 1 8); do
  code=$(curl -s -o /dev/null -m 2 -w '%{http_code}' "http://127.0.0.1:$hport/healthz")
  [[ $code == 200 ]] && answered=$((answered + 1))
  sleep 1
done
wait "$slow_pid"
check '[[ $answered -eq 8 ]]' "/healthz answered $answered of 8 times while 16 slow clients held connections"
check 'grep -q "^refused [1-9]" "$work/slow.txt"' "connections beyond the per-client bound are refused with 503 ($(cat "$work/slow.txt"))"

# --- Item 9: invalid UTF-8 in an HTTP body is not echoed raw inside the JSON error. ---
printf '{"id": "\xff\xfe\xc3"}' >"$work/bad_utf8.json"
code=$(curl -s -o "$work/body" -w '%{http_code}' -X POST -H "Content-Type: application/json" \
  --data-binary @"$work/bad_utf8.json" "http://127.0.0.1:$hport/api/v1/explain")
check '[[ $code == 400 ]]' "a body of invalid UTF-8 is a 400"
cat >"$work/utf8_check.py" <<'PY'
import json, sys
raw = open(sys.argv[1], "rb").read()
text = raw.decode("utf-8")  # valid UTF-8 ...
message = json.loads(text)["message"]
# ... that neither passes the body's bytes on nor hides them behind U+FFFD
sys.exit(0 if "\ufffd" not in message and "\xff" not in message and "not valid UTF-8" in message else 1)
PY
check 'python3 "$work/utf8_check.py" "$work/body"' \
  "its JSON error is valid UTF-8, names the problem and echoes none of the body ($(cat "$work/body"))"
stop_server

finish
