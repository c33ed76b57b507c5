#!/usr/bin/env bash
# The test command: installs dependencies, builds with warnings as errors, runs every test, then
# builds again with ASan+UBSan and runs the unit tests there. XRL_SKIP_SANITIZE=1 skips the second
# build (for a quick local run; CI always does both).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/bootstrap.sh

echo "== build (Release, -Werror) =="
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=Release -DXRL_WERROR=ON
echo "== all tests =="
(cd build && ctest --output-on-failure --timeout 600 -j "$(nproc)")

if [[ "${XRL_SKIP_SANITIZE:-0}" != "1" ]]; then
  echo "== build (ASan+UBSan, -Werror) =="
  bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DXRL_WERROR=ON \
    -DXRL_SANITIZE=ON -DXRL_BUILD_BENCH=OFF
  echo "== unit tests under sanitizers =="
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure --timeout 600 -j "$(nproc)" -L unit)
fi
