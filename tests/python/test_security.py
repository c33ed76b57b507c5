"""A token server refuses a tokenless client; a TLS server talks to a client that trusts it."""
import subprocess

import pytest

import xrl


@pytest.fixture(scope="module")
def token_server(start_server, tmp_path_factory):
    token_file = tmp_path_factory.mktemp("token") / "token"
    token_file.write_text("s3cret-token\n")
    token_file.chmod(0o600)  # xrld refuses a token file others can read
    return start_server("--auth-token-file", str(token_file)), token_file


def test_token_server_refuses_a_tokenless_client(token_server):
    server, _ = token_server
    with xrl.Client(server.target, timeout=10) as c:
        with pytest.raises(xrl.Unauthenticated, match="missing or invalid bearer token"):
            c.envs()
        with pytest.raises(xrl.Unauthenticated):
            list(c.jobs())


def test_token_server_refuses_a_wrong_token(token_server):
    server, _ = token_server
    with xrl.Client(server.target, token="s3cret-tokeN", timeout=10) as c:
        with pytest.raises(xrl.Unauthenticated, match="bearer token"):
            c.train("CartPole-v1", timesteps=256)


def test_token_server_serves_the_token_file_and_the_token(token_server):
    server, token_file = token_server
    with xrl.Client(server.target, token_file=str(token_file), timeout=30) as c:
        assert "CartPole-v1" in {e.id for e in c.envs()}
        job = c.train("CartPole-v1", timesteps=256, config={"num_envs": 1, "batch_size": 32}).wait(timeout=60)
        assert job.state == "SUCCEEDED"
        assert [j.id for j in c.jobs()] == [job.id]
        # Streams carry the token too.
        assert list(c.job(job).watch(progress=False, timeout=10))[-1].done
        assert c.download(job)
    with xrl.Client(server.target, token="s3cret-token", timeout=30) as c:
        assert c.job(job.id).state == "SUCCEEDED"


def _every_xrl_method():
    """(path, descriptor) of every RPC of every xrl.v1 service, read from the generated modules, so
    an RPC added later is covered without editing this test."""
    from xrl.v1 import artifacts_pb2, environment_pb2, jobs_pb2
    for module in (artifacts_pb2, environment_pb2, jobs_pb2):
        for service in module.DESCRIPTOR.services_by_name.values():
            for method in service.methods:
                yield f"/{service.full_name}/{method.name}", method


def test_every_rpc_refuses_a_tokenless_call(token_server):
    """Auth is one check per handler (gRPC 1.51 lets no interceptor end a call): this proves that no
    handler lacks it. Each RPC gets one empty request message, without and then with the token."""
    import grpc
    server, _ = token_server
    methods = list(_every_xrl_method())
    assert len(methods) >= 17
    with grpc.insecure_channel(server.target) as channel:
        for path, method in methods:
            # Every method shape can be driven as a bidirectional stream of raw bytes.
            call = channel.stream_stream(path, request_serializer=None,
                                         response_deserializer=None)
            with pytest.raises(grpc.RpcError) as refused:
                list(call(iter([b""]), timeout=10))
            assert refused.value.code() == grpc.StatusCode.UNAUTHENTICATED, path
            try:
                list(call(iter([b""]), timeout=10,
                          metadata=[("authorization", "Bearer s3cret-token")]))
            except grpc.RpcError as e:
                # An empty request is bad input to most RPCs, but it got past authentication.
                assert e.code() != grpc.StatusCode.UNAUTHENTICATED, (path, e.details())


def _self_signed(directory, name):
    cert, key = directory / f"{name}.pem", directory / f"{name}.key"
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", str(key),
         "-out", str(cert), "-days", "2", "-subj", "/CN=localhost",
         "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"],
        check=True, capture_output=True)
    return cert, key


@pytest.fixture(scope="module")
def tls_server(start_server, tmp_path_factory):
    directory = tmp_path_factory.mktemp("tls")
    cert, key = _self_signed(directory, "server")
    other, _ = _self_signed(directory, "other")
    return start_server("--tls-cert", str(cert), "--tls-key", str(key)), cert, other


def test_tls_client_trusting_the_certificate_is_served(tls_server):
    server, cert, _ = tls_server
    with xrl.Client(server.target, tls_ca=str(cert), timeout=30) as c:
        assert "CartPole-v1" in {e.id for e in c.envs()}
        job = c.train("CartPole-v1", timesteps=256, config={"num_envs": 1, "batch_size": 32}).wait(timeout=60)
        assert job.result.timesteps >= 256
    with xrl.Client(f"localhost:{server.port}", tls_ca=cert.read_bytes(), timeout=30) as c:
        assert c.job(job.id).state == "SUCCEEDED"


def test_tls_server_refuses_plaintext_and_untrusted_clients(tls_server):
    server, _, other = tls_server
    with xrl.Client(server.target, timeout=10) as c:
        with pytest.raises(xrl.Unavailable):
            c.envs()
    with xrl.Client(server.target, tls_ca=str(other), timeout=10) as c:
        with pytest.raises(xrl.Unavailable):
            c.envs()
