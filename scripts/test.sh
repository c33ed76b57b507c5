#!/usr/bin/env bash
# The test command: installs dependencies, builds with warnings as errors, checks formatting
# (scripts/check_style.sh), runs every test, then
# builds again with clang, ASan+UBSan and libFuzzer and runs the unit tests and every fuzz target
# (XRL_FUZZ_SECONDS each, default 20) there. XRL_SKIP_SANITIZE=1 skips the second build (for a
# quick local run; CI always does both).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/bootstrap.sh

echo "== build (Release, -Werror) =="
bash scripts/build.sh build -DCMAKE_BUILD_TYPE=Release -DXRL_WERROR=ON
echo "== format (clang-format; XRL_TIDY=1 adds clang-tidy naming) =="
bash scripts/check_style.sh build
echo "== all tests =="
(cd build && ctest --output-on-failure --timeout 600 -j "$(nproc)")

if [[ "${XRL_SKIP_SANITIZE:-0}" != "1" ]]; then
  # clang at -O1 with line tables only: the sanitizers need no more, and it builds in about half
  # GCC's -O2 -g time. The same build carries the fuzz targets (tests/fuzz).
  echo "== build (clang, ASan+UBSan, libFuzzer, -Werror) =="
  CC=clang-15 CXX=clang++-15 bash scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DXRL_WERROR=ON -DXRL_SANITIZE=ON \
    -DXRL_FUZZ=ON -DXRL_FUZZ_SECONDS="${XRL_FUZZ_SECONDS:-20}" -DXRL_BUILD_BENCH=OFF
  echo "== unit tests and fuzz targets under sanitizers =="
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure --timeout 600 -j "$(nproc)" -L 'unit|fuzz')
fi
