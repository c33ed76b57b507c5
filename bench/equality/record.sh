#!/usr/bin/env bash
# Records the pipelines' outputs of one build, for before/after equality checks of a refactor
# (bench/equality/compare.py). Usage: bench/equality/record.sh BUILD_BIN_DIR OUT_DIR
# Runs on a fresh xrld (2 workers, new data dir):
#   paper:      xrlctl pipeline --env all                    (the paper defaults)
#   continuous: xrlctl pipeline --env continuous --methods bc,dagger,viper
#   imitation:  xrlctl pipeline --env paper --methods dagger,viper --depths 2 --no-logreg
# and keeps for each: the report bundle, every child job (jobs get -o json --view full) and every
# child's artifact (artifacts download).
set -uo pipefail
bin=$1
out=$2
rm -rf "$out"; mkdir -p "$out"
data=$(mktemp -d)
"$bin/xrld" --listen 127.0.0.1:0 --port-file "$data/port" --data-dir "$data/d" --workers 2 >"$out/xrld.log" 2>&1 &
pid=$!
for _ in $(seq 1 200); do [[ -s "$data/port" ]] && break; sleep 0.05; done
ctl() { "$bin/xrlctl" --server "127.0.0.1:$(cat "$data/port")" "$@"; }
run() {
  local name=$1; shift
  local start=$(date +%s)
  ctl pipeline "$@" --wait --out "$out/$name/report" >"$out/$name.table.txt" 2>"$out/$name.err"
  echo "$name: exit $? in $(( $(date +%s) - start )) s" | tee -a "$out/summary.txt"
  local id=$(sed -n 's/^pipeline \(j[0-9a-f]*\).*/\1/p' "$out/$name.table.txt" | head -1)
  [[ -z "$id" ]] && id=$(ctl -o json jobs list --kind pipeline | python3 -c "import json,sys; print(json.load(sys.stdin)['jobs'][0]['id'])")
  ctl -o json jobs get "$id" --view full >"$out/$name/pipeline.json"
  ctl -o json jobs list --parent "$id" >"$out/$name/children.json"
  mkdir -p "$out/$name/jobs" "$out/$name/artifacts"
  python3 -c "import json,sys; [print(j['id']) for j in json.load(open('$out/$name/children.json'))['jobs']]" |
  while read -r c; do
    ctl -o json jobs get "$c" --view full >"$out/$name/jobs/tmp.json"
    key=$(python3 "$(dirname "$0")/jobkey.py" "$out/$name/jobs/tmp.json")
    mv "$out/$name/jobs/tmp.json" "$out/$name/jobs/$key.json"
    ctl artifacts download "$c" --out "$out/$name/artifacts/$key.json" >/dev/null 2>&1 || rm -f "$out/$name/artifacts/$key.json"
  done
}
run paper --env all
run continuous --env continuous --methods bc,dagger,viper
run imitation --env paper --methods dagger,viper --depths 2 --no-logreg
kill "$pid"; wait "$pid" 2>/dev/null
rm -rf "$data"
