#!/usr/bin/env bash
# Three xrld replicas on one real PostgreSQL (a throw-away cluster, Unix socket only), driven by
# the real xrlctl: a pipeline spread over the replicas gives the results a single SQLite xrld
# gives; a job survives the SIGKILL of its replica and is committed once; a paused replica's
# late result is rejected; a watcher and a cancel on one replica reach a job running on another;
# a database restart loses and duplicates nothing.
# Usage: replicas_test.sh XRLD XRLCTL PG_SERVER_SH
set -uo pipefail
XRLD=$1
XRLCTL=$2
PG=$3
DATA=""
source "$(dirname "$0")/lib.sh"

pgdir=$(mktemp -d /tmp/xrl-pg-replicas.XXXXXX)
declare -A pid port
stop_all() {
  for r in a b c api worker; do
    if [[ -n "${pid[$r]:-}" ]] && kill -0 "${pid[$r]}" 2>/dev/null; then
      kill -CONT "${pid[$r]}" 2>/dev/null
      kill -KILL "${pid[$r]}" 2>/dev/null
    fi
  done
  bash "$PG" stop "$pgdir" >/dev/null 2>&1
  cleanup
}
trap stop_all EXIT

info=$(bash "$PG" start "$pgdir") || { echo "FAIL: PostgreSQL did not start"; exit 1; }
pguser=$(sed -n 's/.*user=\([^ ]*\).*/\1/p' <<<"$info")
psql -q "postgresql://$pguser@/postgres?host=$pgdir/sock" -c "CREATE DATABASE xrl" || exit 1
store="postgresql://$pguser@/xrl?host=$pgdir/sock"

# start_replica NAME: a replica with one worker, a 2 s lease and its own data dir (scratch only).
start_replica() {
  local r=$1
  rm -f "$work/$r.port"
  "$XRLD" --listen 127.0.0.1:0 --port-file "$work/$r.port" --data-dir "$work/$r" --workers 1 \
    --store "$store" --lease-ttl-ms 2000 >>"$work/$r.log" 2>&1 &
  pid[$r]=$!
  for _ in $(seq 1 200); do [[ -s "$work/$r.port" ]] && break; sleep 0.05; done
  [[ -s "$work/$r.port" ]] || { echo "FAIL: replica $r did not start"; cat "$work/$r.log"; exit 1; }
  port[$r]=$(cat "$work/$r.port")
}
on() { local r=$1; shift; "$XRLCTL" --server "127.0.0.1:${port[$r]}" "$@"; }
# owner ID: the replica whose log last shows ID starting.
owner() {
  local best="" r
  for r in a b c; do grep -q "job $1 (.*) started" "$work/$r.log" 2>/dev/null && best=$r; done
  echo "$best"
}
# await_state REPLICA ID STATE SECONDS
await_state() {
  for _ in $(seq 1 $(($4 * 20))); do
    on "$1" -o json jobs get "$2" --view basic >"$work/poll.json" 2>/dev/null &&
      [[ "$(json "$work/poll.json" "d['state']")" == "$3" ]] && return 0
    sleep 0.05
  done
  return 1
}
# health REPLICA: grpc.health.v1 status of the whole server (SERVING, NOT_SERVING or an error),
# with raw protobuf bytes: HealthCheckResponse{status = 1} is 08 01, NOT_SERVING 08 02.
health() {
  /usr/bin/python3 - "${port[$1]}" <<'PY' 2>/dev/null || echo ERROR
import sys, grpc
ch = grpc.insecure_channel(f"127.0.0.1:{sys.argv[1]}")
raw = ch.unary_unary("/grpc.health.v1.Health/Check")(b"", timeout=2)
print({b"\x08\x01": "SERVING", b"\x08\x02": "NOT_SERVING"}.get(raw, raw.hex()))
PY
}
# await_health REPLICA STATUS SECONDS
await_health() {
  for _ in $(seq 1 $(($3 * 5))); do [[ "$(health "$1")" == "$2" ]] && return 0; sleep 0.2; done
  return 1
}
started_count() { cat "$work"/{a,b,c}.log 2>/dev/null | grep -c "job $1 (.*) started"; }
succeeded_count() { cat "$work"/{a,b,c}.log 2>/dev/null | grep -c "job $1 SUCCEEDED"; }

for r in a b c; do start_replica $r; done
check '[[ -n "${port[a]}" && -n "${port[b]}" && -n "${port[c]}" ]]' "three replicas listen"
check '[[ "$(health a)" == SERVING ]]' "health: SERVING"
check 'grep -q "shared; lease TTL 2000 ms" "$work/a.log"' "replica logs its shared store"

# 1. The paper's pipeline through replica a, its children spread over a, b and c.
on a pipeline --env all --wait --out "$work/shared" >"$work/shared.txt" 2>&1
check '[[ $? -eq 0 ]]' "pipeline over three replicas succeeds"
ran_on=0
for r in a b c; do grep -q "(train) started\|(distill) started" "$work/$r.log" && ran_on=$((ran_on + 1)); done
check '[[ $ran_on -ge 2 ]]' "its jobs ran on more than one replica ($ran_on)"
# The same pipeline on one SQLite xrld.
start_server
ctl pipeline --env all --wait --out "$work/single" >"$work/single.txt" 2>&1
check '[[ $? -eq 0 ]]' "pipeline on one SQLite xrld succeeds"
kill -TERM "$server_pid"; wait "$server_pid" 2>/dev/null; server_pid=""
same=$(/usr/bin/python3 -c "
import json
a = json.load(open('$work/shared/results.json'))['envs']
b = json.load(open('$work/single/results.json'))['envs']
keys = ('name', 'mean_return', 'std_return', 'fidelity', 'n_leaves')
pick = lambda envs: [([[x.get(k) for k in keys] for x in e['agents']], e.get('tree_rules')) for e in envs]
print(len(a) == 3 and pick(a) == pick(b))")
check '[[ "$same" == True ]]' "replicated pipeline results = single-server results, bit for bit"
rules_same=0
rules_files=0
for f in "$work"/single/rules/*.json; do
  rules_files=$((rules_files + 1))
  cmp -s "$f" "$work/shared/rules/$(basename "$f")" && rules_same=$((rules_same + 1))
done
check '[[ $rules_files -ge 12 && $rules_same -eq $rules_files ]]' \
  "every tree's rules file is byte-identical ($rules_same of $rules_files)"

# 2. A watcher on one replica and a cancel on another reach a job running on a third.
id=$(on a -o json submit train --env CartPole-v1 --timesteps 50000000 | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
check 'await_state a "$id" RUNNING 10' "long training starts"
sleep 0.3
o=$(owner "$id")
others=()
for r in a b c; do [[ "$r" != "$o" ]] && others+=("$r"); done
w=${others[0]}
k=${others[1]}
on "$w" jobs watch "$id" >"$work/watch.txt" 2>&1 &
watch_pid=$!
sleep 1.5
check 'kill -0 $watch_pid 2>/dev/null' "watcher on replica $w follows the job running on $o"
t0=$(date +%s%N)
on "$k" jobs cancel "$id" >/dev/null
check 'await_state "$w" "$id" CANCELLED 5' "cancel on replica $k stops the job on $o"
elapsed_ms=$((($(date +%s%N) - t0) / 1000000))
check '[[ $elapsed_ms -lt 3000 ]]' "within about a second (${elapsed_ms} ms)"
for _ in $(seq 1 100); do kill -0 $watch_pid 2>/dev/null || break; sleep 0.05; done
check '! kill -0 $watch_pid 2>/dev/null' "the watcher ends with the job"
check 'grep -q "CANCELLED" "$work/watch.txt"' "the watcher saw CANCELLED"

# 3. SIGKILL the replica running a training: another replica runs it again, and it commits once.
id=$(on a -o json submit train --env CartPole-v1 --timesteps 400000 | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
check 'await_state a "$id" RUNNING 10' "training starts"
sleep 0.5
o=$(owner "$id")
kill -KILL "${pid[$o]}"
wait "${pid[$o]}" 2>/dev/null
survivor=a; [[ "$o" == a ]] && survivor=b
check 'await_state "$survivor" "$id" SUCCEEDED 60' "killed replica $o's job finishes elsewhere"
check '[[ $(started_count "$id") -eq 2 ]]' "it was claimed twice ($(started_count "$id"))"
check '[[ $(succeeded_count "$id") -eq 1 ]]' "and committed once"
start_replica "$o"

# 4. SIGSTOP a replica past its lease: another takes the job over; the late result is rejected.
id=$(on a -o json submit train --env CartPole-v1 --timesteps 400000 | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
check 'await_state a "$id" RUNNING 10' "training starts (pause case)"
sleep 0.5
o=$(owner "$id")
kill -STOP "${pid[$o]}"
other=a; [[ "$o" == a ]] && other=b
for _ in $(seq 1 300); do [[ $(started_count "$id") -ge 2 ]] && break; sleep 0.05; done
check '[[ $(started_count "$id") -ge 2 ]]' "another replica takes over the paused one's job"
check 'await_state "$other" "$id" SUCCEEDED 60' "and finishes it"
on "$other" -o json jobs get "$id" >"$work/final.json"
kill -CONT "${pid[$o]}"
for _ in $(seq 1 200); do
  grep -q "job $id: .*\(lost its lease\|late result\|discarded\)" "$work/$o.log" && break
  sleep 0.05
done
check 'grep -q "job $id: .*\(lost its lease\|late result\|discarded\)" "$work/$o.log"' \
  "the resumed replica's run is rejected and logged"
sleep 1
on "$other" -o json jobs get "$id" >"$work/final2.json"
check 'cmp -s "$work/final.json" "$work/final2.json"' "the committed result is left as it was"
check '[[ $(succeeded_count "$id") -eq 1 ]]' "committed once"

# 5. Restart PostgreSQL: replicas fail over to errors, then recover; nothing lost or doubled.
before=$(on a -o json jobs list --page-size 1000 | /usr/bin/python3 -c "import json,sys; print(len(json.load(sys.stdin).get('jobs', [])))")
id=$(on a -o json submit train --env CartPole-v1 --timesteps 200000 | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
bash "$PG" kill "$pgdir"
on a jobs list >/dev/null 2>"$work/down.txt"
check '[[ $? -ne 0 ]]' "while the database is down, reads fail"
check 'grep -qi "unavailable\|connect\|database" "$work/down.txt"' "with an error that says so"
check 'await_health b NOT_SERVING 10' "health: NOT_SERVING while the database is down"
bash "$PG" restart "$pgdir" >/dev/null
check 'await_health b SERVING 10' "health: SERVING again once it is back"
check 'await_state a "$id" SUCCEEDED 60' "the job submitted before the restart finishes"
after=$(on a -o json jobs list --page-size 1000 | /usr/bin/python3 -c "import json,sys; print(len(json.load(sys.stdin).get('jobs', [])))")
check '[[ $after -eq $((before + 1)) ]]' "no job lost or duplicated ($before + 1 = $after)"
for r in a b c; do
  check 'grep -q "reachable again\|listening again" "$work/$r.log"' "replica $r reconnected"
done

# 6. Roles: an api replica serves RPCs and runs nothing; a worker replica runs jobs and serves
# only health checks.
rm -f "$work/api.port" "$work/worker.port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/api.port" --data-dir "$work/api" --role api \
  --store "$store" --lease-ttl-ms 2000 >>"$work/api.log" 2>&1 &
pid[api]=$!
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/worker.port" --data-dir "$work/worker" \
  --role worker --workers 1 --store "$store" --lease-ttl-ms 2000 >>"$work/worker.log" 2>&1 &
pid[worker]=$!
for _ in $(seq 1 200); do [[ -s "$work/api.port" && -s "$work/worker.port" ]] && break; sleep 0.05; done
port[api]=$(cat "$work/api.port")
port[worker]=$(cat "$work/worker.port")
for r in a b c; do kill -TERM "${pid[$r]}"; wait "${pid[$r]}" 2>/dev/null; done
id=$(on api -o json submit train --env CartPole-v1 --timesteps 20000 | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['id'])")
check 'await_state api "$id" SUCCEEDED 60' "a job submitted to the api replica runs on the worker"
check 'grep -q "job $id (train) started" "$work/worker.log"' "on the worker replica"
check '! grep -q "(train) started" "$work/api.log"' "the api replica runs nothing"
on worker jobs list >/dev/null 2>"$work/worker_rpc.txt"
check '[[ $? -ne 0 ]]' "the worker replica serves no job RPCs"
check '[[ "$(health worker)" == SERVING ]]' "but answers health checks"
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/bad" --role worker >"$work/bad.txt" 2>&1
check '[[ $? -eq 2 ]] && grep -q "needs a shared --store" "$work/bad.txt"' \
  "a worker role without a shared store is a usage error"
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/bad" --store "postgresql://u:pw@h/db" >"$work/bad.txt" 2>&1
check '[[ $? -eq 2 ]] && grep -q "store-password-file" "$work/bad.txt" && ! grep -q "pw@" "$work/bad.txt"' \
  "a password in the URI is refused without echoing it"
for r in api worker; do kill -TERM "${pid[$r]}"; wait "${pid[$r]}" 2>/dev/null; done

if [[ $failures -gt 0 ]]; then
  for r in a b c api worker; do echo "--- $r.log"; tail -30 "$work/$r.log" 2>/dev/null; done
fi
finish
