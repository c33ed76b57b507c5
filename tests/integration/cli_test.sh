#!/usr/bin/env bash
# The CLI as a user meets it (issue 26): report folders, --watch in a pipe, errors in flag terms,
# jobs list, datasets upload, explain regions by name, --http-port-file, CSVs headed by feature
# names. The real xrld driven by the real xrlctl, on small budgets.
# Usage: cli_test.sh XRLD XRLCTL TESTDATA_DIR
set -uo pipefail

XRLD=$1
XRLCTL=$2
DATA=$3
# shellcheck source=tests/integration/lib.sh
source "$(dirname "$0")/lib.sh"
start_server

# --- errors in flag terms, before anything is sent -----------------------------------------
ctl submit distill --dataset j0000000000000001 --student logreg --max-depth 3 >/dev/null \
  2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]]' "--student logreg --max-depth 3 exits 1"
check 'grep -q -- "--max-depth applies to --student tree or oblique only" "$work/err"' \
  "--max-depth with logreg names the flag: $(cat "$work/err")"
echo '{"nsteps": 64}' >"$work/typo.json"
ctl submit train --env CartPole-v1 --config "$work/typo.json" >/dev/null 2>"$work/err"
check "grep -q \"nsteps: unknown key (did you mean 'n_steps'?)\" \"$work/err\"" \
  "a config typo suggests the nearest key: $(cat "$work/err")"
check 'grep -q "num_envs, n_steps, batch_size" "$work/err"' "a config typo lists the valid keys"
ctl submit train --help >"$work/help.txt"
check 'grep -Eq "^n_steps +1\.\.100000 +32 " "$work/help.txt"' \
  "submit train --help lists n_steps with its range and CartPole-v1's preset"
check 'grep -Eq "^activation +tanh, relu" "$work/help.txt"' "... and activation's values"
ctl pipeline --env Pendulum-v1 --methods tune --wait --out "$work/never" >/dev/null 2>"$work/err"
check 'grep -q -- "--methods tune does not apply" "$work/err" && grep -q -- "in --env" "$work/err"' \
  "the server's pipeline error names --methods and --env: $(cat "$work/err")"
check '! grep -q "METHOD_TUNE\|pipeline.env_ids" "$work/err"' "... and no proto names"

# --- jobs list: every kind, either case, created and duration --------------------------------
for args in "--kind import" "--kind IMPORT" "--kind Train" "--state succeeded" "--state RUNNING"; do
  # shellcheck disable=SC2086
  ctl jobs list $args >/dev/null 2>"$work/err"
  rc=$?
  check '[[ $rc -eq 0 ]]' "jobs list $args is accepted: $(cat "$work/err")"
done

# --- --watch without a terminal: state changes and a line every few seconds at most ----------
start=$(date +%s.%N)
ctl submit train --env CartPole-v1 --timesteps 40960 --watch >/dev/null 2>"$work/watch.err"
rc=$?
check '[[ $rc -eq 0 ]]' "submit train --watch exits 0"
wall=$(python3 -c "import time; print(time.time() - $start)")
lines=$(wc -l <"$work/watch.err")
bound=$(python3 -c "print(4 + int($wall / 5))")
check '[[ $lines -le $bound ]]' "--watch in a pipe prints $lines lines in ${wall}s (at most $bound)"
check 'grep -q "SUCCEEDED" "$work/watch.err"' "--watch in a pipe prints the final state"
ctl jobs list >"$work/list.txt"
check 'head -1 "$work/list.txt" | grep -q "CREATED *DURATION"' "jobs list has CREATED and DURATION"
check 'grep " train .*SUCCEEDED" "$work/list.txt" | grep -Eq "20[0-9]{2}-[0-9]{2}-[0-9]{2} [0-9:]{8} +[0-9.]+s"' \
  "a finished job shows when it was created and how long it ran"

# --- rules get on a running train job says it is running -------------------------------------
running=$(ctl -o json submit train --env CartPole-v1 --timesteps 50000000 | json /dev/stdin "d['id']")
wait_state "$running" RUNNING
ctl rules get "$running" --format onnx --out "$work/t.onnx" >/dev/null 2>"$work/err"
check 'grep -q "is RUNNING" "$work/err"' "rules get --format onnx on a running train job: $(cat "$work/err")"
check '! grep -q "distill job is needed" "$work/err"' "... not 'a distill job is needed'"
ctl jobs cancel "$running" >/dev/null

# --- CSVs headed by feature names ------------------------------------------------------------
python3 - "$work/named.csv" <<'PY'
import sys
with open(sys.argv[1], "w") as f:
    f.write("Pole Angle,Cart Position,Cart Velocity,Pole Angular Velocity,action\n")
    for i in range(200):
        a = (i % 20 - 10) / 100
        f.write(f"{a},0.01,0,{a * 2},{1 if a > 0 else 0}\n")
PY
ctl -o json datasets upload "$work/named.csv" --env CartPole-v1 >"$work/up.json" 2>"$work/err"
check '[[ "$(json "$work/up.json" "d[\"state\"]")" == SUCCEEDED ]]' \
  "a CSV headed with CartPole-v1's feature names is accepted: $(cat "$work/err")"
dataset=$(json "$work/up.json" "d['id']")
printf 'Cart Speed,b,c,d,action\n0,0,0,0,1\n' >"$work/bad.csv"
ctl datasets upload "$work/bad.csv" --env CartPole-v1 >/dev/null 2>"$work/err"
check 'grep -q "Cart Speed. is not an observation" "$work/err" && grep -q "Pole Angular Velocity" "$work/err"' \
  "a header that is neither refused, naming the allowed ones: $(cat "$work/err")"

# --- explain regions by the names it prints --------------------------------------------------
tree=$(ctl -o json submit distill --dataset "$dataset" --student tree --max-depth 2 --wait |
  json /dev/stdin "d['id']")
ctl explain regions "$tree" --where "x2>0" --action "push cart to the right" >"$work/regions.txt" \
  2>"$work/err"
rc=$?
check '[[ $rc -eq 0 ]]' "--where x2>0 and --action by name are accepted: $(cat "$work/err")"
check 'grep -q "< Pole Angle <=" "$work/regions.txt"' "the BOX column names the features"
check 'grep -q "chooses the action in the box: yes" "$work/regions.txt"' "the action's answer"
ctl -o json explain regions "$tree" --where "Pole Angle>0" --action 1 >"$work/r1.json"
ctl -o json explain regions "$tree" --where "obs_2>0" --action "Push cart to the right" >"$work/r2.json"
check 'cmp -s "$work/r1.json" "$work/r2.json"' "names and indices ask the same question"
ctl explain regions "$tree" --action jump >/dev/null 2>"$work/err"
check 'grep -q "0 Push cart to the left, 1 Push cart to the right" "$work/err"' \
  "an unknown action lists the names: $(cat "$work/err")"

# --- the report folder: one rule, refused before the work, --overwrite replaces it whole -----
mkdir -p "$work/taken" && echo keep >"$work/taken/notes.txt"
before=$(ctl -o json jobs list --kind pipeline | json /dev/stdin "len(d.get('jobs', []))")
ctl pipeline --env CartPole-v1 --timesteps 2048 --steps 500 --episodes 2 --depths 1 --no-logreg \
  --wait --out "$work/taken" >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q -- "--overwrite" "$work/err"' \
  "pipeline --out into a non-empty folder is refused naming --overwrite: $(cat "$work/err")"
after=$(ctl -o json jobs list --kind pipeline | json /dev/stdin "len(d.get('jobs', []))")
check '[[ $before -eq $after ]]' "... before the pipeline is submitted"
check '[[ "$(cat "$work/taken/notes.txt")" == keep ]]' "... and the folder is untouched"
ctl pipeline --env CartPole-v1 --timesteps 2048 --steps 500 --episodes 2 --depths 1 --no-logreg \
  --wait --out "$work/report" >"$work/pipe.txt" 2>&1
rc=$?
check '[[ $rc -eq 0 && -s "$work/report/index.html" ]]' "a small pipeline writes its report"
pipeline=$(sed -n 's/^pipeline \(j[0-9a-f]*\): .*/\1/p' "$work/pipe.txt")
echo stale >"$work/report/stale.txt"
ctl report download "$pipeline" --out "$work/report" >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 ]] && grep -q -- "--overwrite" "$work/err"' \
  "report download into the earlier report is refused"
ctl report download "$pipeline" --out "$work/report" --overwrite >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 0 && -s "$work/report/index.html" && ! -e "$work/report/stale.txt" ]]' \
  "--overwrite replaces the folder whole: $(cat "$work/err")"
ctl report download "$pipeline" --out "$work/taken" --overwrite >/dev/null 2>"$work/err"
rc=$?
check '[[ $rc -eq 1 && "$(cat "$work/taken/notes.txt")" == keep ]]' \
  "--overwrite never empties a folder that is not a report"
check 'ctl pipeline --help | grep -q "index.html"' "pipeline --help says where the report goes"

# --- datasets upload: the server's limit is the one limit -----------------------------------
check '! ctl datasets upload --help | grep -q "256 MiB"' "datasets upload --help quotes no 256 MiB"
check 'ctl datasets upload --help | grep -q "64 MiB"' "datasets upload --help states xrld's default"

# A second server: a small upload limit, and --http on port 0 with --http-port-file.
"$XRLD" --listen 127.0.0.1:0 --port-file "$work/port2" --data-dir "$work/data2" \
  --max-upload-bytes 4096 --http 127.0.0.1:0 --http-port-file "$work/http_port" \
  >>"$work/xrld2.log" 2>&1 &
second=$!
for _ in $(seq 1 100); do [[ -s "$work/http_port" ]] && break; sleep 0.05; done
check '[[ -s "$work/http_port" ]]' "--http-port-file is written"
http_port=$(cat "$work/http_port" 2>/dev/null)
check '[[ "$(curl -s -o /dev/null -w "%{http_code}" "http://127.0.0.1:$http_port/healthz")" == 200 ]]' \
  "the port in --http-port-file serves /healthz"
{ cat "$work/named.csv"; tail -n +2 "$work/named.csv"; } >"$work/big.csv"  # > 4096 bytes
"$XRLCTL" --server "127.0.0.1:$(cat "$work/port2")" datasets upload "$work/big.csv" \
  --env CartPole-v1 >/dev/null 2>"$work/err"
check 'grep -q "limit of 4096" "$work/err"' "a file past the server's limit is refused naming it: $(cat "$work/err")"
kill "$second" && wait "$second" 2>/dev/null
"$XRLD" --listen 127.0.0.1:0 --data-dir "$work/data3" --http-port-file "$work/x" \
  >"$work/xrld3.log" 2>&1
rc=$?
check '[[ $rc -ne 0 ]] && grep -q -- "--http-port-file needs --http" "$work/xrld3.log"' \
  "--http-port-file without --http is refused"

finish
