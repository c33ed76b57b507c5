# Shared by the server benchmarks (sourced): a fresh xrld per run. The sourcing script sets
# `build`; this file sets `work` (removed on exit) and stops any server still running.
work=$(mktemp -d)
server=""
trap 'kill -TERM $server 2>/dev/null || true; rm -rf "$work"' EXIT

# timed_pipeline OUT_DIR XRLCTL_PIPELINE_ARGS...: starts a fresh xrld (2 workers, new data dir),
# runs `xrlctl pipeline ARGS --wait --out OUT_DIR`, stops the server and sets `wall` to the seconds
# from submission until the report was on disk.
timed_pipeline() {
  local out=$1
  shift
  rm -rf "$work/data" "$work/port"
  "$build/bin/xrld" --listen 127.0.0.1:0 --port-file "$work/port" --data-dir "$work/data" \
    --workers 2 >"$work/xrld.log" 2>&1 &
  server=$!
  for _ in $(seq 1 100); do [[ -s "$work/port" ]] && break; sleep 0.05; done
  local start end
  start=$(date +%s.%N)
  "$build/bin/xrlctl" --server "127.0.0.1:$(cat "$work/port")" pipeline "$@" --wait \
    --out "$out" >/dev/null
  end=$(date +%s.%N)
  kill -TERM "$server"
  wait "$server" 2>/dev/null || true
  wall=$(echo "$end - $start" | bc)
}
