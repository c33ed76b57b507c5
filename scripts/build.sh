#!/usr/bin/env bash
# Configures and builds xrl. Usage: scripts/build.sh [BUILD_DIR] [extra CMake arguments...]
# Binaries land in BUILD_DIR/bin (default build/bin).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${1:-build}
shift || true
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S . -B "$build_dir" "${generator[@]}" "$@"
else
  cmake -S . -B "$build_dir" "$@" >/dev/null
fi
cmake --build "$build_dir" --parallel "$(nproc)"
