# Shared helpers of the end-to-end scripts (sourced). The sourcing script sets XRLD, XRLCTL and
# DATA first; this file sets up `work` (a temporary directory removed on exit, killing any
# `server_pid` still running) and the check counters.
work=$(mktemp -d)
server_pid=""
failures=0
checks=0

cleanup() {
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2>/dev/null; then kill -KILL "$server_pid"; fi
  rm -rf "$work"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { checks=$((checks + 1)); }
# check CONDITION DESCRIPTION: evaluates the bash condition.
check() { if eval "$1"; then pass; else fail "$2"; fi; }

# Prints the closing "N passed, M failed" line and returns non-zero if anything failed.
finish() {
  echo "$checks passed, $failures failed"
  [[ $failures -eq 0 ]]
}
