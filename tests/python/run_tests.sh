#!/usr/bin/env bash
# The Python client's tests (ctest integration.python_client): installs client/python into a venv
# under the build dir (scripts/python_client.sh), then runs pytest on tests/python against the
# given xrld, which the tests start on ephemeral ports. Extra arguments go to pytest.
# Usage: tests/python/run_tests.sh XRLD BUILD_DIR [pytest args...]
set -euo pipefail
xrld=$(realpath "$1")
build_dir=$(realpath "$2")
shift 2
repo=$(cd "$(dirname "$0")/../.." && pwd)
venv="$build_dir/python-venv"
bash "$repo/scripts/python_client.sh" "$venv"
# Run from the build dir: no source directory on sys.path, so `import xrl` is the installed one.
cd "$build_dir"
exec "$venv/bin/python" -m pytest -p no:cacheprovider -q "$repo/tests/python" --xrld "$xrld" "$@"
