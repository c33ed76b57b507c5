#!/usr/bin/env bash
# The main job: installs, builds, starts xrld on a free port, lists the environments and replays
# every golden Gymnasium recording through the server, then stops the server.
# Output files: out/replay/*.jsonl; server state: out/data.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/bootstrap.sh
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=Release

out=out
mkdir -p "$out/replay" "$out/data"
rm -f "$out/xrld.port"
build/bin/xrld --listen 127.0.0.1:0 --port-file "$out/xrld.port" --data-dir "$out/data" \
  >"$out/xrld.log" 2>&1 &
server=$!
trap 'kill -TERM $server 2>/dev/null; wait $server 2>/dev/null || true' EXIT
for _ in $(seq 1 100); do [[ -s "$out/xrld.port" ]] && break; sleep 0.05; done
[[ -s "$out/xrld.port" ]] || { echo "xrld did not start; see $out/xrld.log"; exit 1; }
export XRL_SERVER="127.0.0.1:$(cat "$out/xrld.port")"
echo "xrld listening on $XRL_SERVER"

build/bin/xrlctl envs list
status=0
for f in tests/testdata/golden/*.jsonl; do
  build/bin/xrlctl env replay "$f" --out "$out/replay/$(basename "$f")" || status=1
done
echo "replay results in $out/replay/"
exit $status
