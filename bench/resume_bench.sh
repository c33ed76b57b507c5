#!/usr/bin/env bash
# The cost of resuming: a CartPole-v1 training job uninterrupted, then the same job with its xrld
# SIGKILLed 10 times (each 0.3..0.6 s of running after a restart) and resumed from checkpoints
# taken every INTERVAL seconds; both wall times, and whether the model files are byte-identical.
# Usage: bench/resume_bench.sh [BUILD_DIR] [TIMESTEPS] [INTERVAL...]  (default build 1200000 0.2 1)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
timesteps=${2:-1200000}
shift $(($# > 2 ? 2 : $#))
intervals=("$@")
[[ ${#intervals[@]} -gt 0 ]] || intervals=(0.2 1)
cmake --build "$build" --target xrld xrlctl >/dev/null
for interval in "${intervals[@]}"; do
  out=$(XRL_RESUME_TIMESTEPS=$timesteps XRL_RESUME_CHECKPOINT_SECONDS=$interval \
    bash tests/integration/resume_test.sh "$build/bin/xrld" "$build/bin/xrlctl" 2>&1 | tail -2)
  echo "interval ${interval} s, ${timesteps} timesteps: $(echo "$out" | head -1); checks: $(echo "$out" | tail -1)"
done
