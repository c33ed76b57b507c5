#!/usr/bin/env bash
# Runs every command that README.md, CHANGELOG.md and docs/*.md show (ctest integration.docs),
# after checking their relative links and anchors (tests/docs/check_links.py).
# The blocks to run are marked as docs/README.md describes: `<!-- runnable -->` on the line before
# a ```sh or ```python fence runs it, `<!-- not-run: REASON -->` skips it (the reasons are listed
# at the end), an unmarked sh or python block is an error. Each Markdown file runs as one bash
# session (`set -euo pipefail`, its blocks in order, so a variable set in one block is there in the
# next) in a scratch directory of its own that holds symbolic links to the repository's top-level
# entries and `build` -> BUILD_DIR: commands read repository files by their relative paths and
# write only into the scratch directory. One fresh xrld serves all files: port 0, a port file, a
# temporary data dir, as tests/integration/lib.sh starts it; XRL_SERVER points at it and
# BUILD_DIR/bin is first on PATH. Python blocks run in a venv made by scripts/python_client.sh
# (BUILD_DIR/docs-venv, or $XRL_DOC_VENV). The first failing command stops the run, naming its
# file and line; a server a page leaves running in the background is stopped when its page ends.
# XRL_DOC_VERBOSE=1 prints every file's output, not only a failing one's.
# Usage: tests/docs/run_doc_commands.sh BUILD_DIR [FILE.md...]   (default: all of them)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=$(realpath "$1")
shift
if (($# > 0)); then
  files=("$@")
else
  files=("$repo/README.md" "$repo/CHANGELOG.md" "$repo"/docs/*.md)
fi
for f in "${files[@]}"; do [[ -f "$f" ]] || { echo "FAIL: no such file $f"; exit 1; }; done

XRLD="$build/bin/xrld"
XRLCTL="$build/bin/xrlctl"
source "$repo/tests/integration/lib.sh"
export PATH="$build/bin:$PATH"

mkdir -p "$work/scripts"
# Paths relative to the repository, so that messages name docs/xrlctl.md and not /abs/path.
rel=()
for f in "${files[@]}"; do rel+=("$(realpath --relative-to="$repo" "$f")"); done
if ! (cd "$repo" && python3 "$repo/tests/docs/check_links.py" "${rel[@]}") >"$work/links.txt"; then
  sed 's/^/FAIL: /' "$work/links.txt"
  exit 1
fi
if ! (cd "$repo" && python3 "$repo/tests/docs/extract_blocks.py" "$work/scripts" "${rel[@]}") \
  >"$work/blocks.txt"; then
  grep '^error ' "$work/blocks.txt" | sed 's/^error /FAIL: /'
  exit 1
fi

doc_python=python3
if grep -q '^run python ' "$work/blocks.txt"; then
  venv="${XRL_DOC_VENV:-$build/docs-venv}"
  doc_python="$venv/bin/python"
  bash "$repo/scripts/python_client.sh" "$venv" >"$work/venv.log" 2>&1 ||
    { echo "FAIL: scripts/python_client.sh $venv"; cat "$work/venv.log"; exit 1; }
fi

start_server
export XRL_SERVER="127.0.0.1:$port"
echo "xrld on $XRL_SERVER"

# The prelude of every generated script: where we are, and how a command's failure is reported.
cat >"$work/prelude.sh" <<'PRELUDE'
set -euo pipefail
__where="(before the first command)"
__at() { __where=$1; }
__fail() { echo "FAIL: $__where: $*" >&2; exit 1; }
__trap='echo "FAIL: $__where: exit code $?" >&2'
__expect() { [[ "$2" == "$1" ]] || __fail "exit code $2, expected $1"; echo "(exit $2, as the doc says)"; }
trap "$__trap" ERR
# Servers a page starts in the background are stopped when its session ends.
trap '__pids=$(jobs -p); [[ -z "$__pids" ]] || kill -TERM $__pids 2>/dev/null; wait' EXIT
PRELUDE

n=0
for f in "${rel[@]}"; do
  script="$work/scripts/$n.sh"
  n=$((n + 1))
  [[ -s "$script" ]] || continue
  sandbox="$work/run/$n"
  mkdir -p "$sandbox"
  for entry in "$repo"/* "$repo"/.[!.]*; do
    name=$(basename "$entry")
    [[ "$name" == build || "$name" == .git ]] && continue
    ln -s "$entry" "$sandbox/$name"
  done
  ln -s "$build" "$sandbox/build"
  echo "== $f"
  start=$SECONDS
  if ! (cd "$sandbox" && DOC_PYTHON="$doc_python" \
    bash -c "source '$work/prelude.sh'; source '$script'") >"$work/out.log" 2>&1; then
    cat "$work/out.log"
    echo "FAIL: $f (xrld log: last lines below)"
    tail -20 "$work/xrld.log"
    exit 1
  fi
  [[ "${XRL_DOC_VERBOSE:-0}" == 1 ]] && cat "$work/out.log"
  echo "   ok, $((SECONDS - start)) s, $(grep -c "^run [a-z]* $f " "$work/blocks.txt") blocks"
done

kill -TERM "$server_pid" && wait "$server_pid" || { echo "FAIL: xrld did not stop cleanly"; exit 1; }
server_pid=""
echo "Not run (each with its reason):"
grep '^skip ' "$work/blocks.txt" | sed 's/^skip /  /'
echo "$(grep -c '^run ' "$work/blocks.txt") blocks run, $(grep -c '^skip ' "$work/blocks.txt") not run"
