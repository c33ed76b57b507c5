"""Serves a Gymnasium-API environment to xrld over the EnvProvider protocol (proto/xrl/v1/env_provider.proto).

Any object with Gymnasium's API works (duck typing; Gymnasium itself is not needed):
``reset(seed=...) -> (obs, info)``, ``step(action) -> (obs, reward, terminated, truncated, info)``,
``observation_space`` with ``low``/``high``, ``action_space`` with ``n`` (Discrete) or
``low``/``high`` (a float32 Box). Optional attributes: ``observation_names`` (or ``feature_names``),
``action_names``, ``max_episode_steps`` (else ``spec.max_episode_steps``), ``reward_threshold``,
``max_step_reward``.

    import xrl
    server = xrl.serve_env(MyEnv, "MyEnv-v0", address="127.0.0.1:0")
    print(server.address)      # e.g. 127.0.0.1:40123; then `xrlctl envs add MyEnv-v0 --target ...`
    server.wait()

Command line: ``python -m xrl.env_server MODULE:FACTORY --id ID --listen HOST:PORT [--port-file F]``.
"""
import argparse
import copy
import importlib
import os
import sys
import traceback
from concurrent import futures

import grpc
import numpy as np

from xrl.v1 import env_provider_pb2 as pb
from xrl.v1 import env_provider_pb2_grpc as pb_grpc

# Largest batch a stream may ask for (ResetBatch.num_envs).
MAX_NUM_ENVS = 4096


class EnvError(Exception):
    """The served environment does not have the API or spaces the protocol needs."""


def _attr(obj, *names):
    for name in names:
        value = getattr(obj, name, None)
        if value is not None:
            return value
    return None


def _names(env, attrs, prefix, count):
    names = _attr(env, *attrs)
    if names is None:
        return [f"{prefix}_{i}" for i in range(count)]
    names = [str(n) for n in names]
    if len(names) != count:
        raise EnvError(f"{attrs[0]} has {len(names)} names, the space has {count} components")
    return names


def describe(env, env_id, max_episode_steps=None):
    """The DescribeEnvResponse of `env` served as `env_id`."""
    obs_space = env.observation_space
    low = np.asarray(obs_space.low, dtype=np.float32).ravel()
    high = np.asarray(obs_space.high, dtype=np.float32).ravel()
    d = pb.DescribeEnvResponse(id=env_id)
    d.observation_space.low.extend(float(v) for v in low)
    d.observation_space.high.extend(float(v) for v in high)
    d.observation_names.extend(_names(env, ("observation_names", "feature_names"), "obs", low.size))
    act = env.action_space
    if getattr(act, "n", None) is not None:
        n = int(act.n)
        d.num_actions = n
        count = n
    elif getattr(act, "low", None) is not None:
        alow = np.asarray(act.low, dtype=np.float32).ravel()
        ahigh = np.asarray(act.high, dtype=np.float32).ravel()
        d.action_box.low.extend(float(v) for v in alow)
        d.action_box.high.extend(float(v) for v in ahigh)
        count = alow.size
    else:
        raise EnvError("action_space has neither n (Discrete) nor low/high (Box)")
    d.action_names.extend(_names(env, ("action_names",), "action", count))
    steps = max_episode_steps
    if steps is None:
        steps = _attr(env, "max_episode_steps")
    if steps is None and getattr(env, "spec", None) is not None:
        steps = getattr(env.spec, "max_episode_steps", None)
    if steps is None:
        raise EnvError("no time limit: give the env a max_episode_steps attribute or pass "
                       "max_episode_steps / --max-episode-steps")
    d.max_episode_steps = int(steps)
    threshold = _attr(env, "reward_threshold")
    if threshold is None and getattr(env, "spec", None) is not None:
        threshold = getattr(env.spec, "reward_threshold", None)
    if threshold is not None:
        d.reward_threshold = float(threshold)
    bound = _attr(env, "max_step_reward")
    if bound is not None:
        d.max_step_reward = float(bound)
    try:
        copy.deepcopy(env)
        d.capabilities.snapshot = True
    except Exception:  # pylint: disable=broad-except
        d.capabilities.snapshot = False
    return d


def _failure(call, exc):
    frames = traceback.extract_tb(exc.__traceback__)
    location = ""
    if frames:
        location = f"{os.path.basename(frames[-1].filename)}:{frames[-1].lineno}"
    return pb.EnvBatchResponse(failure=pb.EnvFailure(
        message=f"{type(exc).__name__}: {exc}", location=location, call=call))


class _Batch:
    """The sub-environments of one Step stream and their last observations."""

    def __init__(self, make_env, num_envs, obs_dim, discrete, action_dim):
        self.envs = [make_env() for _ in range(num_envs)]
        self.obs = np.zeros((num_envs, obs_dim), dtype=np.float32)
        self.discrete = discrete
        self.action_dim = action_dim
        self.snapshots = {}
        self.next_token = 1

    def reset(self, req):
        n = len(self.envs)
        indices = list(req.indices) if req.indices else list(range(n))
        if len(req.seeds) != len(indices) or len(req.seeded) != len(indices):
            raise ValueError(f"reset of {len(indices)} sub-environments with {len(req.seeds)} "
                             f"seeds and {len(req.seeded)} seeded flags")
        for i in indices:
            if not 0 <= i < n:
                raise ValueError(f"reset index {i} out of range 0..{n - 1}")
        for k, i in enumerate(indices):
            seed = int(req.seeds[k]) if req.seeded[k] else None
            obs, _ = self.envs[i].reset(seed=seed)
            self.obs[i] = np.asarray(obs, dtype=np.float32).ravel()
        return pb.EnvBatchResponse(observations=self.obs[indices].ravel().tolist())

    def step(self, req):
        n = len(self.envs)
        rewards = [0.0] * n
        terminated = [False] * n
        truncated = [False] * n
        if self.discrete:
            if len(req.actions) != n:
                raise ValueError(f"step with {len(req.actions)} actions for {n} sub-environments")
            actions = list(req.actions)
        else:
            flat = np.asarray(req.continuous_actions, dtype=np.float32)
            if flat.size != n * self.action_dim:
                raise ValueError(f"step with {flat.size} action values, expected {n} x "
                                 f"{self.action_dim}")
            actions = flat.reshape(n, self.action_dim)
        for i, env in enumerate(self.envs):
            obs, reward, term, trunc, _ = env.step(actions[i])
            self.obs[i] = np.asarray(obs, dtype=np.float32).ravel()
            rewards[i] = float(reward)
            terminated[i] = bool(term)
            truncated[i] = bool(trunc)
        return pb.EnvBatchResponse(observations=self.obs.ravel().tolist(), rewards=rewards,
                                   terminated=terminated, truncated=truncated)

    def snapshot(self, req):
        token = self.next_token
        self.next_token += 1
        self.snapshots[token] = (copy.deepcopy(self.envs[req.index]), self.obs[req.index].copy())
        return pb.EnvBatchResponse(snapshot_token=token)

    def restore(self, req):
        env, obs = self.snapshots[req.snapshot_token]
        self.envs[req.index] = copy.deepcopy(env)
        self.obs[req.index] = obs
        return pb.EnvBatchResponse(observations=self.obs.ravel().tolist())


class _Provider(pb_grpc.EnvProviderServicer):
    def __init__(self, make_env, env_id, max_episode_steps):
        self._make_env = make_env
        self._description = describe(make_env(), env_id, max_episode_steps)
        self._discrete = self._description.WhichOneof("action_space") == "num_actions"
        self._action_dim = len(self._description.action_box.low)

    def Describe(self, request, context):
        return self._description

    def Step(self, request_iterator, context):
        batch = None
        for req in request_iterator:
            kind = req.WhichOneof("kind")
            if batch is None:
                if kind != "reset" or not 1 <= req.reset.num_envs <= MAX_NUM_ENVS:
                    context.abort(grpc.StatusCode.INVALID_ARGUMENT,
                                  f"the first request must be a reset with num_envs in "
                                  f"1..{MAX_NUM_ENVS}")
                try:
                    batch = _Batch(self._make_env, req.reset.num_envs,
                                   len(self._description.observation_space.low), self._discrete,
                                   self._action_dim)
                except Exception as exc:  # pylint: disable=broad-except
                    yield _failure("make_env", exc)
                    return
            if kind is None:
                context.abort(grpc.StatusCode.INVALID_ARGUMENT, "empty request")
            try:
                yield getattr(batch, kind)(getattr(req, kind))
            except Exception as exc:  # pylint: disable=broad-except
                yield _failure(kind, exc)


class EnvServer:
    """A running environment server: `address` (HOST:PORT actually bound), `stop()`, `wait()`."""

    def __init__(self, server, address):
        self._server = server
        self.address = address
        self.port = int(address.rsplit(":", 1)[1])

    def stop(self, grace=None):
        self._server.stop(grace)

    def wait(self):
        self._server.wait_for_termination()


def serve_env(make_env, env_id, address="127.0.0.1:0", max_streams=16, max_episode_steps=None):
    """Starts serving `make_env()` environments as `env_id` at `address` and returns an EnvServer.

    `make_env` is called once to describe the environment and once per sub-environment of every
    stream. Port 0 picks a free port (see EnvServer.address). At most `max_streams` streams are
    served at once (each holds one thread).
    """
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=max_streams + 2),
                         maximum_concurrent_rpcs=max_streams + 2)
    pb_grpc.add_EnvProviderServicer_to_server(_Provider(make_env, env_id, max_episode_steps),
                                              server)
    host = address.rsplit(":", 1)[0]
    port = server.add_insecure_port(address)
    if port == 0:
        raise EnvError(f"cannot listen on {address}")
    server.start()
    return EnvServer(server, f"{host}:{port}")


def _load_factory(spec):
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise SystemExit(f"factory {spec!r}: expected MODULE:FACTORY")
    sys.path.insert(0, os.getcwd())
    module = importlib.import_module(module_name)
    return getattr(module, attr)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m xrl.env_server",
                                     description="Serve a Gymnasium-API environment to xrld.")
    parser.add_argument("factory", nargs="?", help="MODULE:FACTORY returning a new environment")
    parser.add_argument("--gym", help="serve gymnasium.make(ID) instead of a factory")
    parser.add_argument("--id", required=True, help="environment id, e.g. MyEnv-v0")
    parser.add_argument("--listen", default="127.0.0.1:0", help="HOST:PORT (port 0: any free)")
    parser.add_argument("--port-file", help="write the bound port to this file once listening")
    parser.add_argument("--max-episode-steps", type=int, help="time limit if the env has none")
    args = parser.parse_args(argv)
    if (args.factory is None) == (args.gym is None):
        parser.error("give exactly one of MODULE:FACTORY and --gym ID")
    if args.gym is not None:
        import gymnasium  # pylint: disable=import-outside-toplevel
        make_env = lambda: gymnasium.make(args.gym)  # noqa: E731
    else:
        make_env = _load_factory(args.factory)
    server = serve_env(make_env, args.id, args.listen, max_episode_steps=args.max_episode_steps)
    if args.port_file:
        tmp = args.port_file + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(f"{server.port}\n")
        os.replace(tmp, args.port_file)
    print(f"serving {args.id} at {server.address}", flush=True)
    server.wait()


if __name__ == "__main__":
    main()
