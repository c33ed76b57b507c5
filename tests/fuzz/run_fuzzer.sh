#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time. Usage:
#   run_fuzzer.sh TARGET SEED_DIR WORK_DIR SECONDS [PROTO_MESSAGE PROTO_DIR]
# SEED_DIR's files are the seeds (text-format protos encoded with protoc first when PROTO_MESSAGE
# is given); WORK_DIR receives the corpus libFuzzer grows and any crashing input. Exit status:
# libFuzzer's (non-zero on a crash, leak, timeout or sanitizer report).
set -euo pipefail
target=$1 seeds=$2 work=$3 seconds=$4 message=${5:-} proto_dir=${6:-}
mkdir -p "$work/corpus" "$work/seeds"
if [[ -n "$message" ]]; then
  for f in "$seeds"/*; do
    protoc -I "$proto_dir" --encode="$message" xrl/v1/jobs.proto <"$f" >"$work/seeds/$(basename "$f")"
  done
  seeds=$work/seeds
fi
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 -max_len=262144 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "$seeds" 2>"$work/log" || status=$?
grep -E "^(stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb)" \
  "$work/log" || true
if ((status != 0)); then
  tail -n 60 "$work/log"
  echo "fuzz: $(basename "$target") failed (status $status); inputs kept in $work" >&2
fi
exit "$status"
