#!/usr/bin/env bash
# The main job: installs, builds, starts xrld with its embedded defaults on a free port, runs the
# paper's pipeline on CartPole-v1, MountainCar-v0 and Acrobot-v1 (`xrlctl pipeline --env all`),
# stops the server and says where the report is.
# Output: out/report/ (index.html, results.json, results.csv, figures/, rules/); server state and
# log: out/data, out/xrld.log. Extra arguments go to `xrlctl pipeline` (e.g. --seed 1).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/bootstrap.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=Release

out=out
mkdir -p "$out/data"
rm -rf "$out/report"
rm -f "$out/xrld.port"
build/bin/xrld --listen 127.0.0.1:0 --port-file "$out/xrld.port" --data-dir "$out/data" \
  >"$out/xrld.log" 2>&1 &
server=$!
trap 'kill -TERM $server 2>/dev/null; wait $server 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do [[ -s "$out/xrld.port" ]] && break; sleep 0.05; done
[[ -s "$out/xrld.port" ]] || { echo "xrld did not start; see $out/xrld.log"; exit 1; }
export XRL_SERVER="127.0.0.1:$(cat "$out/xrld.port")"
echo "xrld listening on $XRL_SERVER"

build/bin/xrlctl pipeline --env all --watch --out "$out/report" "$@"
echo "open $(pwd)/$out/report/index.html"
