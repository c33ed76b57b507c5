#!/usr/bin/env bash
# End-to-end test: starts the real xrld on an ephemeral port and drives it with the real xrlctl.
# Usage: xrld_xrlctl_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

# expect_rc WANT DESCRIPTION -- command...: runs the command, checks its exit code.
expect_rc() {
  local want=$1 what=$2
  shift 3
  "$@" >"$work/out" 2>"$work/err"
  local rc=$?
  if [[ $rc -ne $want ]]; then
    fail "$what: exit code $rc, want $want; stderr: $(head -c 400 "$work/err")"
  else
    pass
  fi
}

# expect_in FILE TEXT DESCRIPTION: FILE contains TEXT.
expect_in() {
  if grep -qF -- "$2" "$1"; then pass; else fail "$3: '$2' not in: $(head -c 400 "$1")"; fi
}

"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" \
  --max-sessions 4 >"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
if [[ ! -s "$work/port" ]]; then
  echo "FAIL: xrld did not write its port file"; cat "$work/xrld.log"; exit 1
fi
port=$(cat "$work/port")
ctl() { "$XRLCTL" --server "127.0.0.1:$port" "$@"; }
[[ -d "$work/data" ]] && pass || fail "xrld did not create --data-dir"

# An idle server costs nothing (issue 25): user + system CPU time of xrld over 3 s with no job
# ever submitted, from /proc (the keeper thread of d8034cd spun at 0.4-1.0 cores here).
cpu_ticks() { awk '{print $14 + $15}' "/proc/$server_pid/stat"; }
idle_before=$(cpu_ticks)
sleep 3
idle_used=$(($(cpu_ticks) - idle_before))
ticks_per_second=$(getconf CLK_TCK)
# Generous: 0.3 CPU seconds in 3 s (the fixed server uses about 0.003).
if ((idle_used * 10 > 3 * ticks_per_second)); then
  fail "idle xrld used $idle_used CPU ticks (1/$ticks_per_second s) in 3 s"
else
  pass
fi

# envs list, both formats.
expect_rc 0 "envs list" -- ctl envs list
expect_in "$work/out" "MountainCar-v0" "envs list table"
expect_in "$work/out" "Pole Angular Velocity" "envs list names"
expect_rc 0 "envs list json" -- ctl -o json envs list
expect_in "$work/out" '"action_names":["Push cart to the left","Push cart to the right"]' "json names"
expect_in "$work/out" '"reward_threshold":-110.0' "json threshold"
expect_in "$work/out" '"action_names":["Torque"]' "json continuous action names"
expect_in "$work/out" '"action_space":{"dtype":"float32","low":[-2.0],"high":[2.0]}' "json Box action space"
expect_in "$work/out" '"id":"Pendulum-v1","observation_low":[-1.0,-1.0,-8.0]' "json Pendulum observation bounds"
expect_in "$work/out" '"reward_threshold":null' "json Pendulum has no threshold"

# env reset with a seed gives Gymnasium's initial state (golden episode 0 uses reset_seed 1000).
for env in CartPole-v1 MountainCar-v0 Acrobot-v1 Pendulum-v1 MountainCarContinuous-v0; do
  expect_rc 0 "env reset $env" -- ctl -o json env reset "$env" --seed 1000
  want=$(head -n 1 "$DATA/golden/$env.jsonl" | grep -o '"initial_state":\[[^]]*\]' | sed 's/initial_state/state/')
  expect_in "$work/out" "$want" "env reset $env state equals golden initial_state"
done
expect_rc 0 "env reset from state" -- ctl -o json env reset MountainCar-v0 --state=-0.5,0.01
expect_in "$work/out" '"state":[-0.5,0.01]' "explicit state echoed"

# Replay every golden file (all five environments; the continuous ones with float actions); the
# output compares equal to the golden values. Acrobot-v1's recorded transitions include states
# beyond Gymnasium's velocity clamps (+-4 pi, +-9 pi), which xrl refuses (issue 25): those are
# replayed on their own below and the rest here.
/usr/bin/python3 - "$DATA/golden/Acrobot-v1.transitions.jsonl" "$work/acrobot-in-range.jsonl" \
  "$work/acrobot-beyond.jsonl" <<'PY'
import json, math, sys
with open(sys.argv[1]) as f, open(sys.argv[2], "w") as inside, open(sys.argv[3], "w") as beyond:
    for line in f:
        s = json.loads(line).get("s")
        out = beyond if s and (abs(s[2]) > 4 * math.pi or abs(s[3]) > 9 * math.pi) else inside
        out.write(line)
PY
beyond=$(grep -c . "$work/acrobot-beyond.jsonl")
((beyond > 0)) && pass || fail "no Acrobot-v1 transition beyond the velocity clamps was found"
head -n 1 "$work/acrobot-beyond.jsonl" >"$work/acrobot-one-beyond.jsonl"
expect_rc 1 "replay of an Acrobot-v1 state beyond the clamps" -- \
  ctl env replay "$work/acrobot-one-beyond.jsonl"
expect_in "$work/err" "is out of range for Acrobot-v1: allowed" "the refusal names the range"
for f in "$DATA"/golden/*.jsonl "$work/acrobot-in-range.jsonl"; do
  name=$(basename "$f")
  [[ "$name" == "Acrobot-v1.transitions.jsonl" ]] && continue
  expect_rc 0 "replay $name" -- ctl env replay "$f" --out "$work/replayed-$name"
  expect_in "$work/err" " 0 differ" "replay $name summary"
  lines_in=$(grep -c . "$f")
  lines_out=$(grep -c . "$work/replayed-$name")
  [[ "$lines_in" == "$lines_out" ]] && pass || fail "replay $name wrote $lines_out of $lines_in lines"
done
# Field-by-field: replayed transitions reproduce the golden s_next/obs/r/term text exactly.
golden_t="$DATA/golden/CartPole-v1.transitions.jsonl"
paste -d '\n' <(grep -o '"s_next":.*' "$golden_t" | sed 's/}$//') \
  <(grep -o '"s_next":.*' "$work/replayed-CartPole-v1.transitions.jsonl" | sed 's/}$//') |
  awk 'NR % 2 == 1 { a = $0 } NR % 2 == 0 && a != $0 { bad++ } END { exit bad > 0 }' &&
  pass || fail "replayed CartPole transitions differ textually from golden"

# A corrupted expectation is detected: exit 1 and the first divergence named.
head -n 1 "$DATA/golden/Acrobot-v1.jsonl" | sed 's/"r":-1.0/"r":-2.0/' >"$work/corrupt.jsonl"
expect_rc 1 "replay of corrupted file" -- ctl env replay "$work/corrupt.jsonl"
expect_in "$work/err" "1 differ" "corrupted summary"
expect_in "$work/err" "step 0: r" "corrupted first divergence"

# Bad input: clear messages, the right exit codes.
printf '%s\n' '{"kind":"transition","env_id":"CartPole-v1","s":[0,0,0,0],"a":0}' '{not json' \
  >"$work/malformed.jsonl"
expect_rc 1 "malformed line" -- ctl env replay "$work/malformed.jsonl"
expect_in "$work/err" "malformed.jsonl:2: not JSON" "malformed line number"
python3 -c "n = 200000; print('{\"a\":' + '[' * n + ']' * n + '}')" >"$work/deep.jsonl"
expect_rc 1 "line nested 200,000 deep" -- ctl env replay "$work/deep.jsonl"
expect_in "$work/err" "deep.jsonl:1: JSON nested deeper than 64 levels" "deep line refused by depth"
echo '{"kind":"transition","env_id":"Pong-v0","s":[0],"a":0}' >"$work/unknown.jsonl"
expect_rc 1 "unknown env in file" -- ctl env replay "$work/unknown.jsonl"
expect_in "$work/err" "INVALID_ARGUMENT: env_id: unknown environment" "unknown env status"
expect_in "$work/err" "known environments: CartPole-v1, MountainCar-v0, Acrobot-v1" "known ids"
echo '{"kind":"transition","env_id":"CartPole-v1","s":[0,0,0,0],"a":7}' >"$work/action.jsonl"
expect_rc 1 "bad action" -- ctl env replay "$work/action.jsonl"
expect_in "$work/err" "INVALID_ARGUMENT: action" "bad action status"
expect_in "$work/err" "allowed 0..1" "bad action range"
echo '{"kind":"transition","env_id":"Pendulum-v1","s":[0,0],"a":1}' >"$work/kind.jsonl"
expect_rc 1 "discrete action for a Box env" -- ctl env replay "$work/kind.jsonl"
expect_in "$work/err" "INVALID_ARGUMENT: action: Pendulum-v1 has a Box action space" "wrong action kind"
echo '{"kind":"transition","env_id":"MountainCarContinuous-v0","s":[-0.5,0],"a":[0.5,0.5]}' \
  >"$work/length.jsonl"
expect_rc 1 "wrong-length continuous action" -- ctl env replay "$work/length.jsonl"
expect_in "$work/err" "INVALID_ARGUMENT: continuous_action: action has 2 values" "wrong action length"
echo '{"kind":"transition","env_id":"Acrobot-v1","s":[0,0],"a":0}' >"$work/state.jsonl"
expect_rc 1 "bad state length" -- ctl env replay "$work/state.jsonl"
expect_in "$work/err" "needs 4" "bad state length message"
expect_rc 1 "missing file" -- ctl env replay "$work/does-not-exist.jsonl"
expect_rc 1 "unknown env reset" -- ctl env reset Pong-v0 --seed 1
expect_rc 2 "reset without seed" -- ctl env reset CartPole-v1
expect_rc 2 "bad output format" -- ctl -o yaml envs list
expect_rc 2 "unknown flag" -- ctl envs list --frobnicate
expect_rc 2 "bad seed" -- ctl env reset CartPole-v1 --seed minus-one
expect_rc 2 "negative seed" -- ctl env reset CartPole-v1 --seed -1
expect_rc 2 "seed past 2^64-1" -- ctl env reset CartPole-v1 --seed 18446744073709551616
expect_rc 0 "seed 2^64-1" -- ctl env reset CartPole-v1 --seed 18446744073709551615
expect_rc 1 "server not reachable" -- "$XRLCTL" --server 127.0.0.1:1 envs list
expect_in "$work/err" "cannot reach xrld at 127.0.0.1:1" "unreachable message"
expect_rc 2 "xrld bad port" -- "$XRLD" --listen 127.0.0.1:99999 --data-dir "$work/data2"
expect_in "$work/err" "allowed 0..65535" "xrld port range"

# The server survived all of it and still serves; one-shot resets did not leak sessions.
for _ in 1 2 3 4 5 6; do ctl env reset CartPole-v1 --seed 3 >/dev/null 2>&1; done
expect_rc 0 "server still healthy" -- ctl env reset CartPole-v1 --seed 3

# Graceful shutdown on SIGTERM.
kill -TERM "$server_pid"
for _ in $(seq 1 100); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.05; done
if kill -0 "$server_pid" 2>/dev/null; then
  fail "xrld still running 5 s after SIGTERM"
else
  wait "$server_pid"
  rc=$?
  [[ $rc -eq 0 ]] && pass || fail "xrld exit code $rc after SIGTERM"
  expect_in "$work/xrld.log" "xrld stopped" "shutdown logged"
fi
server_pid=""

finish
