#!/usr/bin/env bash
# Your own environment, end to end: a pure-Python CartPole-v1 (tests/integration/envs/
# py_cartpole.py, numpy only) served by `python -m xrl.env_server`, registered with
# `xrlctl envs add`, gives exactly the built-in CartPole-v1's results for train, collect, distill
# (BC tree, DAgger) and evaluate: teacher and rules JSON byte for byte (with the id replaced),
# returns equal. Then the failures: a built-in id, a target not allowed, an exception in step,
# and the env server SIGKILLed mid-collect (FAILED with UNAVAILABLE naming env and target within
# the --env-call-timeout).
# Usage: remote_env_test.sh XRLD XRLCTL BUILD_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
BUILD=$(realpath "$3")
DATA=""
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"
repo=$(cd "$(dirname "$0")/../.." && pwd)
venv="$BUILD/python-venv"
bash "$repo/scripts/python_client.sh" "$venv" >/dev/null || { echo "FAIL: python client"; exit 1; }
py="$venv/bin/python"
env_pids=()
stop_envs() { for p in "${env_pids[@]}"; do kill -KILL "$p" 2>/dev/null; done; cleanup; }
trap stop_envs EXIT

# serve_env FACTORY ID: starts an env server, sets env_port and env_pid.
serve_env() {
  rm -f "$work/envport"
  # exec: the recorded pid is the env server's own (SIGKILLed below).
  (cd "$work" && PYTHONPATH="$repo/tests/integration/envs" exec "$py" -m xrl.env_server "$1" \
     --id "$2" --listen 127.0.0.1:0 --port-file "$work/envport" >>"$work/env.log" 2>&1) &
  env_pid=$!
  env_pids+=("$env_pid")
  for _ in $(seq 1 200); do [[ -s "$work/envport" ]] && break; sleep 0.05; done
  [[ -s "$work/envport" ]] || { echo "FAIL: env server did not start"; cat "$work/env.log"; exit 1; }
  env_port=$(cat "$work/envport")
}

serve_env py_cartpole:PyCartPole PyCartPole-v1
cart_port=$env_port
serve_env py_cartpole:PyCartPole PyCartKill-v0
kill_port=$env_port
kill_pid=$env_pid
serve_env py_cartpole:BrokenStep PyBroken-v0
broken_port=$env_port

"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" --workers 2 \
  --env-call-timeout 3000 \
  --allow-env-target "127.0.0.1:$cart_port,127.0.0.1:$kill_port,127.0.0.1:$broken_port" \
  >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
[[ -s "$work/port" ]] || { echo "FAIL: xrld did not start"; cat "$work/xrld.log"; exit 1; }
port=$(cat "$work/port")

# Registration.
ctl envs add PyCartPole-v1 --target "127.0.0.1:$cart_port" --ppo-preset CartPole-v1 >"$work/add.txt"
check '[[ $? -eq 0 ]] && grep -q "registered PyCartPole-v1 (remote 127.0.0.1:$cart_port): 4 observation values, 2 actions, 500 steps" "$work/add.txt"' \
  "envs add describes the remote env"
ctl -o json envs list >"$work/list.json"
check '[[ "$(json "$work/list.json" "[(e[\"id\"], e[\"source\"]) for e in d if e[\"id\"] in (\"CartPole-v1\", \"PyCartPole-v1\")]")" == "[('"'"'CartPole-v1'"'"', '"'"'builtin'"'"'), ('"'"'PyCartPole-v1'"'"', '"'"'remote 127.0.0.1:$cart_port'"'"')]" ]]' \
  "envs list shows built-in and remote environments"
ctl envs add CartPole-v1 --target "127.0.0.1:$cart_port" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "INVALID_ARGUMENT" "$work/err" && grep -q "CartPole-v1 is a built-in environment" "$work/err"' \
  "a built-in id cannot be shadowed"
ctl envs add Other-v0 --target 127.0.0.1:1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "PERMISSION_DENIED" "$work/err" && grep -q -- "--allow-env-target 127.0.0.1:1" "$work/err"' \
  "a target not allowed is refused, naming the flag"

# The same jobs on the built-in and on the Python CartPole.
run_chain() {  # ENV_ID TAG
  local env=$1 tag=$2
  ctl -o json submit train --env "$env" --timesteps 2048 --seed 5 --wait >"$work/$tag-train.json"
  local train; train=$(json "$work/$tag-train.json" "d['id']")
  ctl -o json submit collect --teacher "$train" --steps 600 --wait >"$work/$tag-collect.json"
  local dataset; dataset=$(json "$work/$tag-collect.json" "d['id']")
  ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --wait \
    >"$work/$tag-tree.json"
  local tree; tree=$(json "$work/$tag-tree.json" "d['id']")
  ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --method dagger \
    --iterations 2 --wait >"$work/$tag-dagger.json"
  local dagger; dagger=$(json "$work/$tag-dagger.json" "d['id']")
  ctl -o json submit evaluate --policy "$tree" --episodes 5 --wait >"$work/$tag-eval-tree.json"
  ctl -o json submit evaluate --policy "$train" --episodes 3 --wait >"$work/$tag-eval-teacher.json"
  ctl rules get "$tree" --format json --out "$work/$tag-tree-rules.json"
  ctl rules get "$dagger" --format json --out "$work/$tag-dagger-rules.json"
  sed "s/PyCartPole-v1/CartPole-v1/g" "$work/data/artifacts/$train.json" >"$work/$tag-teacher.json"
  for f in tree-rules dagger-rules; do
    sed -i "s/PyCartPole-v1/CartPole-v1/g" "$work/$tag-$f.json"
  done
}
run_chain CartPole-v1 builtin
run_chain PyCartPole-v1 remote
for tag in builtin remote; do
  for j in train collect tree dagger eval-tree eval-teacher; do
    check '[[ "$(json "$work/$tag-$j.json" "d[\"state\"]")" == SUCCEEDED ]]' "$tag $j succeeded"
  done
done
check 'cmp -s "$work/builtin-teacher.json" "$work/remote-teacher.json"' \
  "the teacher trained through the bridge is byte-identical"
check 'cmp -s "$work/builtin-tree-rules.json" "$work/remote-tree-rules.json"' "tree rules identical"
check 'cmp -s "$work/builtin-dagger-rules.json" "$work/remote-dagger-rules.json"' "DAgger rules identical"
# Results without the artifact ids (which differ by job).
for j in collect eval-tree eval-teacher; do
  key=collect
  [[ $j == eval-* ]] && key=evaluate
  expr="{k: v for k, v in d['response']['$key'].items() if k != 'dataset'}"
  check '[[ "$(json "$work/builtin-$j.json" "$expr")" == "$(json "$work/remote-$j.json" "$expr")" ]]' \
    "$j results identical"
done
check '[[ "$(json "$work/remote-eval-tree.json" "len(d[\"response\"][\"evaluate\"][\"returns\"])")" == 5 ]]' \
  "the remote evaluation ran 5 episodes"
bdata=$(json "$work/builtin-collect.json" "d['id']")
rdata=$(json "$work/remote-collect.json" "d['id']")
check 'cmp -s <(sed "s/PyCartPole-v1/CartPole-v1/g" "$work/data/artifacts/$rdata.json") "$work/data/artifacts/$bdata.json"' \
  "the collected datasets are byte-identical"

# An exception in the environment's step: FAILED naming it and its line.
ctl envs add PyBroken-v0 --target "127.0.0.1:$broken_port" >/dev/null
ctl -o json submit train --env PyBroken-v0 --timesteps 1024 --wait >"$work/broken.json" 2>/dev/null
check '[[ "$(json "$work/broken.json" "d[\"state\"]")" == FAILED ]]' "an exception in step fails the job"
check 'json "$work/broken.json" "d[\"error\"][\"message\"]" | grep -q "PyBroken-v0 at 127.0.0.1:$broken_port raised in step: ValueError: pole snapped (py_cartpole.py:[0-9]*)"' \
  "the error names the env, the exception and its line"

# The env server SIGKILLed mid-collect: FAILED with UNAVAILABLE within the call timeout.
ctl envs add PyCartKill-v0 --target "127.0.0.1:$kill_port" >/dev/null
ctl -o json submit train --env PyCartKill-v0 --timesteps 256 --wait >"$work/kill-train.json"
kteacher=$(json "$work/kill-train.json" "d['id']")
ctl -o json submit collect --teacher "$kteacher" --steps 1500000 >"$work/kill-collect.json"
kjob=$(json "$work/kill-collect.json" "d['id']")
wait_state "$kjob" RUNNING
sleep 0.5
kill -KILL "$kill_pid"
killed_at=$(date +%s)
for _ in $(seq 1 200); do
  ctl -o json jobs get "$kjob" --view basic >"$work/kill.json" 2>/dev/null
  [[ "$(json "$work/kill.json" "d['state']")" == FAILED ]] && break
  sleep 0.05
done
check '[[ "$(json "$work/kill.json" "d[\"state\"], d[\"error\"][\"code\"]")" == "FAILED 14" ]]' \
  "collect ends FAILED with UNAVAILABLE when the env server dies"
check '(( $(date +%s) - killed_at <= 5 ))' "within the call timeout"
check 'json "$work/kill.json" "d[\"error\"][\"message\"]" | grep -q "PyCartKill-v0 at 127.0.0.1:$kill_port"' \
  "the error names the environment and its target"
ctl -o json submit evaluate --policy "$kteacher" --episodes 1 --wait >/dev/null 2>&1
ctl -o json submit train --env CartPole-v1 --timesteps 256 --wait >"$work/after.json"
check '[[ "$(json "$work/after.json" "d[\"state\"]")" == SUCCEEDED ]]' \
  "jobs on other environments are unaffected"
ctl envs remove PyCartKill-v0 >/dev/null
ctl -o json envs list >"$work/list2.json"
check '[[ "$(json "$work/list2.json" "\"PyCartKill-v0\" in [e[\"id\"] for e in d]")" == False ]]' \
  "envs remove unregisters it"

# A restart without --allow-env-target keeps the registration stored but never dials it.
kill "$server_pid"; wait "$server_pid" 2>/dev/null
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" --workers 2 \
  >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")
rteacher=$(json "$work/remote-train.json" "d['id']")
ctl -o json submit evaluate --policy "$rteacher" --episodes 1 --wait >"$work/denied.json" 2>"$work/err"
check '! grep -q SUCCEEDED "$work/denied.json" && grep -q "PyCartPole-v1: target 127.0.0.1:$cart_port is not allowed by this server.s --allow-env-target" "$work/xrld.log"' \
  "a stored environment whose target this server does not allow is never dialled"

finish
