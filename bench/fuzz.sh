#!/usr/bin/env bash
# Longer fuzzing than CI's 20 s per target. Usage: bash bench/fuzz.sh [SECONDS] [TARGET...]
# Builds the clang + ASan/UBSan + libFuzzer tree in build-fuzz (once), then runs each target
# (default: all of tests/fuzz) for SECONDS (default 300) from its seed corpus, growing its corpus
# in build-fuzz/tests/fuzz/work/<target>/corpus; prints executions, executions per second and
# peak memory per target, and exits non-zero if any target found a crash (the input is kept
# beside the corpus).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-300}
shift || true
CC=clang-15 CXX=clang++-15 bash scripts/build.sh build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DXRL_SANITIZE=ON -DXRL_FUZZ=ON \
  -DXRL_BUILD_BENCH=OFF -DXRL_BUILD_TESTS=ON >/dev/null
targets=("$@")
if ((${#targets[@]} == 0)); then
  for f in tests/fuzz/*_fuzz.cc; do targets+=("$(basename "$f" _fuzz.cc)"); done
fi
failed=0
for t in "${targets[@]}"; do
  echo "== $t ($seconds s)"
  message=""
  [[ "$t" == job_spec ]] && message=xrl.v1.JobSpec
  bash tests/fuzz/run_fuzzer.sh "build-fuzz/bin/${t}_fuzz" "tests/fuzz/corpus/$t" \
    "build-fuzz/tests/fuzz/work/$t" "$seconds" "$message" proto || failed=1
done
exit "$failed"
