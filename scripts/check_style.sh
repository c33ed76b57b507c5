#!/usr/bin/env bash
# The house style from tools (../shared/STYLE.md rule 1): every tracked C++ file formatted as
# .clang-format says (clang-format 14); with XRL_TIDY=1 also clang-tidy's naming rules
# (.clang-tidy) over the library, server and client sources, with BUILD_DIR's
# compile_commands.json (about 4 minutes on 2 cores; not yet clean, so not yet part of
# scripts/test.sh). Prints each offence and exits 1 when there is one.
# Usage: [XRL_TIDY=1] scripts/check_style.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}

mapfile -t cxx < <(git ls-files '*.cc' '*.h')
echo "check_style: clang-format on ${#cxx[@]} files"
if ! clang-format --dry-run --Werror "${cxx[@]}"; then
  echo "check_style: run clang-format -i on the files above" >&2
  exit 1
fi

if [[ "${XRL_TIDY:-0}" != "1" ]]; then
  echo "check_style: clean (clang-tidy naming skipped: XRL_TIDY=1 runs it)"
  exit 0
fi
mapfile -t sources < <(git ls-files 'core/*.cc' 'server/*.cc' 'client/*.cc')
echo "check_style: clang-tidy naming on ${#sources[@]} files"
# GCC-only warning flags in the compile commands are unknown to clang: not an offence here.
printf '%s\n' "${sources[@]}" |
  xargs -P "$(nproc)" -n 4 clang-tidy -p "$build" --quiet \
    --extra-arg=-Wno-unknown-warning-option >"$build/clang-tidy.log" 2>&1 || {
  grep -E "(warning|error):" "$build/clang-tidy.log" >&2 || cat "$build/clang-tidy.log" >&2
  echo "check_style: clang-tidy found offences (log: $build/clang-tidy.log)" >&2
  exit 1
}
echo "check_style: clean"
