#!/usr/bin/env bash
# Installs the Python client (client/python, package `xrl`) into a virtual environment made from
# Debian's /usr/bin/python3 with --system-site-packages, so Debian's python3-grpcio,
# python3-protobuf, pandas, matplotlib and tqdm (scripts/bootstrap.sh) serve it. The package's
# gRPC stubs are generated from proto/xrl/v1 by the system protoc while it is built; the build
# runs in a temporary copy, so the source tree stays clean. pip needs no network: no build
# isolation, no dependencies fetched. Then registers the venv as the Jupyter kernel "xrl" (for this
# user: $JUPYTER_DATA_DIR/kernels/xrl, by default ~/.local/share/jupyter/kernels/xrl), which the
# example notebook names, so `jupyter nbconvert --execute` or `jupyter notebook` run it with xrl.
# Usage: scripts/python_client.sh [VENV_DIR]   (default .venv)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
venv=${1:-.venv}
if [[ ! -x "$venv/bin/python" ]]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
fi
src=$(mktemp -d)
trap 'rm -rf "$src"' EXIT
tar -C "$repo/client/python" --exclude=build --exclude='*.egg-info' --exclude=__pycache__ \
  -cf - . | tar -C "$src" -xf -
XRL_PROTO_ROOT="$repo/proto" PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_INDEX=1 \
  PIP_ROOT_USER_ACTION=ignore \
  "$venv/bin/python" -m pip install --quiet --no-build-isolation --no-deps --force-reinstall "$src"
"$venv/bin/python" -Xfrozen_modules=off -m ipykernel install --user --name xrl --display-name "Python 3 (xrl)" >/dev/null
echo "python_client: Jupyter kernel \"xrl\" runs $venv/bin/python"
echo "python_client: xrl installed in $venv ($("$venv/bin/python" -c 'import xrl; print(xrl.__file__)'))"
