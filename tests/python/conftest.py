"""Fixtures of the Python client's tests: real xrld servers on ephemeral ports.

The xrld binary comes from --xrld (tests/python/run_tests.sh passes the build's) or $XRLD.
Session fixtures share one plain server and a small CartPole-v1 teacher, dataset and tree, so the
suite trains once.
"""
import os
import signal
import subprocess
import time

import pytest

import xrl


def pytest_addoption(parser):
    parser.addoption("--xrld", default=os.environ.get("XRLD"), help="path of the xrld binary")


class Server:
    """An xrld process on 127.0.0.1:<free port> with its own data dir under `root`."""

    def __init__(self, binary, root, *extra_args):
        self.root = root
        root.mkdir(parents=True, exist_ok=True)
        port_file = root / "port"
        self.log_path = root / "xrld.log"
        self._log = open(self.log_path, "wb")
        self.process = subprocess.Popen(
            [binary, "--listen", "127.0.0.1:0", "--port-file", str(port_file), "--data-dir",
             str(root / "data"), "--workers", "2", "--log-level", "warn", *extra_args],
            stdout=self._log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        while not (port_file.exists() and port_file.read_text().strip()):
            if self.process.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"xrld did not start: {self.log()}")
            time.sleep(0.02)
        self.port = int(port_file.read_text())
        self.target = f"127.0.0.1:{self.port}"

    def log(self):
        return self.log_path.read_text(errors="replace")

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._log.close()


@pytest.fixture(scope="session")
def xrld_binary(pytestconfig):
    path = pytestconfig.getoption("--xrld")
    if not path or not os.access(path, os.X_OK):
        raise pytest.UsageError("pass --xrld PATH (or set XRLD) to the built xrld binary")
    return path


@pytest.fixture(scope="session")
def start_server(xrld_binary, tmp_path_factory):
    """start_server(*xrld_args) -> Server, stopped at the end of the session."""
    servers = []

    def start(*args):
        server = Server(xrld_binary, tmp_path_factory.mktemp("xrld"), *args)
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.stop()


@pytest.fixture(scope="session")
def server(start_server):
    return start_server()


@pytest.fixture(scope="session")
def client(server):
    with xrl.Client(server.target, timeout=60) as c:
        yield c


# Small budgets: the suite trains one short teacher and distils from a short dataset.
TEACHER_STEPS = 20000
DATASET_STEPS = 3000


@pytest.fixture(scope="session")
def teacher(client):
    return client.train("CartPole-v1", seed=0, timesteps=TEACHER_STEPS).wait(timeout=120)


@pytest.fixture(scope="session")
def dataset(client, teacher):
    return client.collect(teacher, steps=DATASET_STEPS).wait(timeout=60)


@pytest.fixture(scope="session")
def tree_job(client, dataset):
    return client.distill(dataset, student="tree", max_depth=3).wait(timeout=60)
