"""Builds the xrl package, generating xrl/v1/*_pb2*.py from the repository's proto/xrl/v1/.

The stubs are generated into the build directory (never the source tree) by the system protoc and
Debian's grpc_python_plugin: the protoc bundled with Debian's python3-grpc-tools is 3.5, which
rejects proto3 `optional`. Override the programs with XRL_PROTOC / XRL_GRPC_PYTHON_PLUGIN and the
proto root (the directory holding xrl/v1/) with XRL_PROTO_ROOT.
"""
import glob
import os
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))


def _proto_root():
    root = os.environ.get("XRL_PROTO_ROOT") or os.path.join(HERE, "..", "..", "proto")
    root = os.path.abspath(root)
    if not glob.glob(os.path.join(root, "xrl", "v1", "*.proto")):
        raise RuntimeError(
            f"no xrl/v1/*.proto under {root}: build from the xrl repository or set XRL_PROTO_ROOT")
    return root


def _program(env, default):
    path = os.environ.get(env) or shutil.which(default) or ""
    if not path or not os.access(path, os.X_OK):
        raise RuntimeError(f"{default} not found (set {env}); Debian: apt-get install "
                           "protobuf-compiler protobuf-compiler-grpc")
    return path


def generate_stubs(out_dir):
    """Writes xrl/v1/{*_pb2,*_pb2_grpc}.py (and .pyi) under out_dir."""
    root = _proto_root()
    protoc = _program("XRL_PROTOC", "protoc")
    plugin = _program("XRL_GRPC_PYTHON_PLUGIN", "grpc_python_plugin")
    protos = sorted(os.path.relpath(p, root)
                    for p in glob.glob(os.path.join(root, "xrl", "v1", "*.proto")))
    os.makedirs(os.path.join(out_dir, "xrl", "v1"), exist_ok=True)
    subprocess.run([protoc, f"-I{root}", f"--python_out={out_dir}", f"--pyi_out={out_dir}",
                    f"--grpc_python_out={out_dir}",
                    f"--plugin=protoc-gen-grpc_python={plugin}", *protos], check=True)
    init = os.path.join(out_dir, "xrl", "v1", "__init__.py")
    with open(init, "w", encoding="utf-8") as f:
        f.write('"""Generated protobuf and gRPC modules of the xrl.v1 API (proto/xrl/v1)."""\n')


class BuildPyWithStubs(build_py):
    """build_py that also generates the xrl.v1 stubs into build_lib."""

    def run(self):
        super().run()
        if not self.dry_run:
            generate_stubs(self.build_lib)


setup(cmdclass={"build_py": BuildPyWithStubs})
