# Shared helpers of the end-to-end scripts (sourced). The sourcing script sets XRLD, XRLCTL and
# DATA first; this file sets up `work` (a temporary directory removed on exit, killing any
# `server_pid` still running) and the check counters.
work=$(mktemp -d)
server_pid=""
failures=0
checks=0

cleanup() {
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2>/dev/null; then kill -KILL "$server_pid"; fi
  rm -rf "$work"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { checks=$((checks + 1)); }
# check CONDITION DESCRIPTION: evaluates the bash condition.
check() { if eval "$1"; then pass; else fail "$2"; fi; }

# The server helpers need XRLD and XRLCTL; start_server sets `port` and `server_pid`.
# json FILE EXPR: evaluates a Python expression on the JSON object `d` read from FILE (xrlctl -o json
# prints protobuf's JSON mapping: 64-bit integers are strings, enums their value names).
json() { python3 -c "import json,sys; d=json.load(open('$1')); print($2)"; }

start_server() {
  rm -f "$work/port"
  "$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" --workers 2 \
    >>"$work/xrld.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  [[ -s "$work/port" ]] || { echo "FAIL: xrld did not start"; cat "$work/xrld.log"; exit 1; }
  port=$(cat "$work/port")
}
ctl() { "$XRLCTL" --server "127.0.0.1:$port" "$@"; }
# wait_state ID STATE: polls until the job is in STATE (10 s at most).
wait_state() {
  for _ in $(seq 1 200); do
    ctl -o json jobs get "$1" --view basic >"$work/poll.json" 2>/dev/null
    [[ "$(json "$work/poll.json" "d['state']")" == "$2" ]] && return 0
    sleep 0.05
  done
  return 1
}

# Prints the closing "N passed, M failed" line and returns non-zero if anything failed.
finish() {
  echo "$checks passed, $failures failed"
  [[ $failures -eq 0 ]]
}
