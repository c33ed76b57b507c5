#!/usr/bin/env bash
# Issue 15's leftovers end to end, on the real xrld and xrlctl: upload and artifact limits
# (--max-upload-bytes, --max-artifact-bytes), a result that a full disk cannot take (FAILED for
# good), one status for an unknown environment everywhere,
# seed flags out of range, a cap on server threads under many open streams (--max-rpc-threads),
# and xrld --check on a damaged data dir (every problem named, nothing changed).
# Usage: hardening_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"

csv="$DATA/reference/CartPole-v1_ppo_10k.csv"
head -n 31 "$csv" >"$work/small.csv"  # 30 rows, about 1.5 KB of CSV

# --- Limits: a server with tiny ones. ---
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/limits" --workers 1 \
  --max-upload-bytes 4096 --max-artifact-bytes 1000 --max-rpc-threads 16 >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")

ctl datasets upload "$csv" --env CartPole-v1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "RESOURCE_EXHAUSTED: data: the upload passed this server.s limit of 4096 bytes (xrld --max-upload-bytes)" "$work/err"' \
  "an upload beyond --max-upload-bytes is refused naming the flag and the limit"
head -c 5000 /dev/zero >"$work/big.onnx"
ctl teachers import "$work/big.onnx" --env CartPole-v1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "RESOURCE_EXHAUSTED.*--max-upload-bytes" "$work/err"' \
  "a teacher import beyond --max-upload-bytes is refused naming the flag"
ctl datasets upload "$work/small.csv" --env CartPole-v1 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "RESOURCE_EXHAUSTED: artifact: .* bytes exceed this server.s limit of 1000 (xrld --max-artifact-bytes)" "$work/err"' \
  "an upload whose artifact passes --max-artifact-bytes is refused naming the flag"
ctl submit train --env CartPole-v1 --timesteps 1024 --wait >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "RESOURCE_EXHAUSTED: --config key hidden: .* bytes of saved teacher at most exceed this server.s limit of 1000 (xrld --max-artifact-bytes)" "$work/err"' \
  "a train job whose teacher cannot fit --max-artifact-bytes is refused before it runs"
ctl -o json jobs list --kind train >"$work/trains.json"
check '[[ "$(json "$work/trains.json" "len(d.get(\"jobs\", []))")" == 0 ]]' "the refused job was not stored"
check '[[ -z "$(ls "$work/limits/artifacts")" ]]' "nothing stored for refused artifacts"

# --- An unknown environment: INVALID_ARGUMENT naming env_id and the known ids, everywhere. ---
for what in "submit train --env Pong-v5" "env reset Pong-v5 --seed 1" \
  "datasets upload $work/small.csv --env Pong-v5" "teachers import $work/big.onnx --env Pong-v5"; do
  # shellcheck disable=SC2086
  ctl $what >/dev/null 2>"$work/err"
  check '[[ $? -eq 1 ]] && grep -Eq -- "INVALID_ARGUMENT: .*(env_id|--env): unknown environment .Pong-v5.; known environments: CartPole-v1" "$work/err"' \
    "unknown environment in '$what': INVALID_ARGUMENT naming env_id (submit: --env)"
done
echo '{"kind":"transition","env_id":"Pong-v5","s":[0],"a":0}' >"$work/unknown.jsonl"
ctl env replay "$work/unknown.jsonl" >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "INVALID_ARGUMENT: env_id: unknown environment" "$work/err"' \
  "unknown environment in StepFromState: INVALID_ARGUMENT"

# --- Seeds: a sign or a value past 2^64-1 is a usage error naming the flag and its range. ---
for seed in "--seed=-1" "--seed 99999999999999999999999"; do
  # shellcheck disable=SC2086
  ctl submit train --env CartPole-v1 $seed >/dev/null 2>"$work/err"
  check '[[ $? -eq 2 ]] && grep -q -- "--seed" "$work/err" && grep -q "2^64-1" "$work/err"' \
    "'$seed': exit 2 naming --seed and 0..2^64-1"
done
ctl submit distill --dataset j0123456789abcdef --student tree --method tune --tune-seed=-1 \
  >/dev/null 2>"$work/err"
check '[[ $? -eq 2 ]] && grep -q -- "--tune-seed" "$work/err"' "--tune-seed=-1: exit 2 naming the flag"
for grid in 3 65 -1; do
  ctl submit distill --dataset j0123456789abcdef --student tree --method tune --exhaustive-grid "$grid" \
    >/dev/null 2>"$work/err"
  check '[[ $? -eq 2 ]] && grep -q -- "--exhaustive-grid" "$work/err" && grep -q "0 (off) or 4..64" "$work/err"' \
    "--exhaustive-grid $grid: exit 2 naming the flag and 0 (off) or 4..64"
done
for flag in "--tune-budget 0" "--tune-search-episodes 100001" "--exhaustive-grid 3" "--tune-seed=-1"; do
  # shellcheck disable=SC2086  # the flag and its value are two words
  ctl pipeline --env CartPole-v1 --methods tune $flag >/dev/null 2>"$work/err"
  check '[[ $? -eq 2 ]] && grep -q -- "${flag%%[ =]*}" "$work/err"' "pipeline $flag: exit 2 naming the flag"
done
ctl pipeline --env CartPole-v1 --tune-budget 5 >/dev/null 2>"$work/err"
check '[[ $? -eq 1 ]] && grep -q "tune" "$work/err"' "pipeline tune options without the tune method: refused"

# --- Many open streams do not grow the server's threads past --max-rpc-threads (16). ---
# The same server again without its tiny artifact limit, so the training jobs below are admitted.
kill -TERM "$server_pid"
wait "$server_pid"
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/limits" --workers 1 \
  --max-upload-bytes 4096 --max-rpc-threads 16 >>"$work/xrld.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")
# A long training job holds the only worker, so the job behind it stays QUEUED and every
# `jobs watch` of it is an open stream that waits.
blocker=$(ctl -o json submit train --env CartPole-v1 --timesteps 5000000 | json /dev/stdin "d['id']")
queued=$(ctl -o json submit train --env CartPole-v1 --timesteps 5120 | json /dev/stdin "d['id']")
sleep 0.5
threads_before=$(ls "/proc/$server_pid/task" | wc -l)
watchers=()
for i in $(seq 1 60); do
  ctl jobs watch "$queued" >/dev/null 2>"$work/watch.$i.err" &
  watchers+=($!)
done
sleep 3
threads_during=$(ls "/proc/$server_pid/task" | wc -l)
refused=$(grep -l RESOURCE_EXHAUSTED "$work"/watch.*.err 2>/dev/null | wc -l)
echo "xrld threads: $threads_before before, $threads_during with 60 streams ($refused refused)"
check '[[ $((threads_during - threads_before)) -le 20 ]]' \
  "60 open streams: threads $threads_before -> $threads_during (at most 16 for RPCs, and a few of gRPC's own)"
check '[[ $refused -ge 1 ]]' "streams beyond the cap are refused with RESOURCE_EXHAUSTED ($refused of 60)"
for pid in "${watchers[@]}"; do kill "$pid" 2>/dev/null; done
for pid in "${watchers[@]}"; do wait "$pid" 2>/dev/null; done
sleep 0.5
ctl jobs cancel "$blocker" >/dev/null 2>&1
ctl jobs cancel "$queued" >/dev/null 2>&1
kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""

# --- A full disk, played by the file size limit (ulimit -f, KiB; SIGXFSZ ignored, so writes past
# it fail with EFBIG) without root: a collect job's 100,000-row dataset cannot be stored. ---
rm -f "$work/port"
(
  trap '' XFSZ
  ulimit -f 2048
  exec "$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/full" --workers 1
) >>"$work/full.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")
ctl -o json submit train --env CartPole-v1 --timesteps 1024 --wait >"$work/t.json"
check '[[ "$(json "$work/t.json" "d[\"state\"]")" == SUCCEEDED ]]' "a small artifact fits under the limit"
ctl -o json submit collect --teacher "$(json "$work/t.json" "d['id']")" --steps 100000 --wait \
  >"$work/c.json" 2>/dev/null
full=$(json "$work/c.json" "d['id']")
check '[[ "$(json "$work/c.json" "d[\"state\"], d[\"error\"][\"code\"]")" == "FAILED 8" ]]' \
  "a job whose artifact cannot be written FAILS with RESOURCE_EXHAUSTED (8)"
check 'json "$work/c.json" "d[\"error\"][\"message\"]" | grep -q "cannot store its result: .*File too large"' \
  "its error says why"
kill -TERM "$server_pid"
wait "$server_pid"
rm -f "$work/port"
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/full" --workers 1 \
  >"$work/full2.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
port=$(cat "$work/port")
sleep 1
ctl -o json jobs get "$full" >"$work/c2.json"
check '[[ "$(json "$work/c2.json" "d[\"state\"]")" == FAILED ]]' "after a restart the job is still FAILED"
check '! grep -q "job $full (collect) started" "$work/full2.log"' "and it did not run again"
check '[[ ! -e "$work/full/artifacts/$full.json" && ! -e "$work/full/artifacts/$full.sha256" ]]' \
  "no artifact or digest of it is left"
kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""

# --- xrld --check: a data dir with a few jobs, then damaged. ---
start_server
ctl -o json submit train --env CartPole-v1 --timesteps 1024 --wait >"$work/t.json"
train=$(json "$work/t.json" "d['id']")
ctl -o json submit collect --teacher "$train" --steps 200 --wait >"$work/c.json"
collect=$(json "$work/c.json" "d['id']")
ctl -o json submit distill --dataset "$collect" --student tree --max-depth 2 --wait >"$work/d.json"
tree=$(json "$work/d.json" "d['id']")
ctl -o json submit evaluate --policy "$tree" --episodes 2 --wait >"$work/e.json"
evaluate=$(json "$work/e.json" "d['id']")
ctl -o json datasets upload "$work/small.csv" --env CartPole-v1 >/dev/null
kill -TERM "$server_pid"
wait "$server_pid"
server_pid=""

"$XRLD" --check --data-dir "$work/data" >"$work/check.out" 2>"$work/check.err"
check '[[ $? -eq 0 && ! -s "$work/check.out" ]]' "--check of a clean data dir: exit 0, no problem"
check 'grep -q ": 5 jobs, 4 artifacts verified, 0 problem(s)" "$work/check.err"' \
  "--check counts jobs and verified artifacts ($(cat "$work/check.err"))"

# Damage: one artifact edited, one removed, an orphan file, a row with an unknown state, a
# world-readable database.
python3 -c "import sqlite3; c = sqlite3.connect('$work/data/jobs.db'); \
c.execute('UPDATE jobs SET state = 99 WHERE id = ?', ('$evaluate',)); c.commit(); c.close()"
printf 'x' >>"$work/data/artifacts/$collect.json"
rm "$work/data/artifacts/$tree.json"
(umask 077 && echo '{}' >"$work/data/artifacts/j00000000000000ff.json")
chmod 644 "$work/data/jobs.db"
snapshot() {
  (cd "$work/data" && find . -printf '%p %m %s\n' | sort && find . -type f -print0 | sort -z |
    xargs -0 sha256sum)
}
snapshot >"$work/before.txt"
"$XRLD" --check --data-dir "$work/data" >"$work/check.out" 2>"$work/check.err"
rc=$?
snapshot >"$work/after.txt"
check '[[ $rc -eq 1 ]]' "--check of a damaged data dir: exit 1"
check 'grep -q "^job $collect (collect, SUCCEEDED): artifact of job .$collect. is damaged" "$work/check.out"' \
  "--check names the edited artifact's job"
check 'grep -q "^job $tree (distill, SUCCEEDED): its artifact .*/$tree.json is missing" "$work/check.out"' \
  "--check names the removed artifact's job"
check 'grep -q "j00000000000000ff.json: orphan" "$work/check.out"' "--check names the orphan file"
check 'grep -q "jobs.db: mode 0644 is wider than 0600" "$work/check.out"' "--check names the wide mode"
check 'grep -q "^job $evaluate: damaged row: .*unknown state 99" "$work/check.out"' \
  "--check names the damaged row's job"
check '[[ $(wc -l <"$work/check.out") -eq 5 ]]' "one line per problem, nothing else ($(wc -l <"$work/check.out"))"
check 'cmp -s "$work/before.txt" "$work/after.txt"' "--check changed nothing (names, modes, sizes, SHA-256)"
"$XRLD" --check --data-dir "$work/no-such-dir" >/dev/null 2>&1
check '[[ $? -eq 2 ]]' "--check of a missing dir: exit 2"

finish
