#!/usr/bin/env bash
# Installs every build, test and run dependency of xrl from Debian 12's archive: the report
# renders plots with gnuplot and trees with Graphviz; its test opens the page in headless Chromium;
# the Python client uses Debian's grpcio and protobuf, its tests pytest, pandas and nbconvert.
# Student exports build ONNX models with libonnx-dev, checked by Debian's python3-onnx and numpy.
# xrld --http serves Chart.js from libjs-chart.js; its test scrapes it with a real Prometheus.
# Idempotent: packages already present are left alone. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # The sanitizer build and its fuzz targets (scripts/test.sh, tests/fuzz).
  clang-15 libfuzzer-15-dev
  # Format and naming checks (scripts/check_style.sh).
  clang-format clang-tidy
  libsqlite3-dev openssl libssl-dev python3
  libpq-dev postgresql-15
  # The documentation's examples pick job ids out of `xrlctl -o json` (tests/docs).
  jq
  libonnx-dev python3-onnx
  # Real PyTorch ONNX exports of policies (tests/core/export/onnx_torch_export_test.py).
  python3-torch
  gnuplot-nox graphviz fonts-dejavu-core chromium
  # xrld --http: cpp-httplib, the dashboard's charts (served by xrld), its Prometheus test, curl.
  libcpp-httplib-dev libjs-chart.js prometheus curl
  # The Python client (client/python) and its tests: scripts/python_client.sh, tests/python.
  python3-grpcio python3-protobuf python3-venv python3-setuptools python3-wheel python3-pytest
  python3-numpy python3-pandas python3-matplotlib python3-tqdm
  # scikit-learn 1.2, which regenerates the tree tests' fixtures (tests/testdata/golden,
  # tests/testdata/sklearn_ties).
  python3-sklearn
  jupyter-nbconvert python3-nbformat python3-ipykernel
  # The image test (tests/image): a Debian 12 root file system of the runtime stage's packages.
  mmdebstrap
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "bootstrap: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
echo "bootstrap: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
