"""xrl.serve_env and Client.add_env against a real xrld: a duck-typed environment with no names
of its own (obs_i / action_i), a continuous one, and the errors the registration gives."""
import numpy as np
import pytest

import xrl


class _Box:
    def __init__(self, low, high):
        self.low = np.asarray(low, dtype=np.float32)
        self.high = np.asarray(high, dtype=np.float32)


class _Discrete:
    def __init__(self, n):
        self.n = n


class PointToGoal:
    """A 1-D point that must reach x >= 1: three actions (left, stay, right), 50 steps."""

    max_episode_steps = 50

    def __init__(self):
        self.observation_space = _Box([-2.0, -2.0], [2.0, 2.0])
        self.action_space = _Discrete(3)
        self._rng = np.random.default_rng(0)
        self._x = 0.0

    def reset(self, seed=None):
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._x = float(self._rng.uniform(-0.5, 0.5))
        return np.array([self._x, 1.0 - self._x], dtype=np.float32), {}

    def step(self, action):
        self._x += 0.1 * (int(action) - 1)
        done = self._x >= 1.0
        return (np.array([self._x, 1.0 - self._x], dtype=np.float32), 1.0 if done else -0.1, done,
                False, {})


class Push(PointToGoal):
    """The same point pushed by a continuous force in [-1, 1]."""

    action_names = ["Force"]

    def __init__(self):
        super().__init__()
        self.action_space = _Box([-1.0], [1.0])

    def step(self, action):
        self._x += 0.1 * float(np.clip(action[0], -1.0, 1.0))
        done = self._x >= 1.0
        return (np.array([self._x, 1.0 - self._x], dtype=np.float32), 1.0 if done else -0.1, done,
                False, {})


@pytest.fixture(scope="module")
def served():
    point = xrl.serve_env(PointToGoal, "Point-v0")
    push = xrl.serve_env(Push, "Push-v0")
    yield point, push
    point.stop()
    push.stop()


def test_default_names_and_a_remote_job(start_server, served):
    point, push = served
    server = start_server("--allow-env-target", f"{point.address},{push.address}")
    client = xrl.Client(server.target)
    spec = client.add_env("Point-v0", point.address)
    assert list(spec.observation_names) == ["obs_0", "obs_1"]
    assert list(spec.action_names) == ["action_0", "action_1", "action_2"]
    assert spec.source == f"remote {point.address}"
    assert spec.max_episode_steps == 50
    cont = client.add_env("Push-v0", push.address)
    assert list(cont.action_names) == ["Force"]
    assert list(cont.action_space.low) == [-1.0]
    ids = [e.id for e in client.envs()]
    assert "CartPole-v1" in ids and "Point-v0" in ids and "Push-v0" in ids
    teacher = client.train("Point-v0", seed=0, timesteps=512).wait()
    evaluation = client.evaluate(teacher, episodes=3).wait()
    assert len(evaluation.result.returns) == 3
    client.remove_env("Point-v0")
    assert "Point-v0" not in [e.id for e in client.envs()]


def test_registration_errors(start_server, served):
    point, _ = served
    server = start_server()  # allows no target
    client = xrl.Client(server.target)
    with pytest.raises(xrl.PermissionDenied, match="--allow-env-target"):
        client.add_env("Point-v0", point.address)
    allowed = start_server("--allow-env-target", point.address)
    client = xrl.Client(allowed.target)
    with pytest.raises(xrl.InvalidArgument, match="built-in"):
        client.add_env("CartPole-v1", point.address)
    with pytest.raises(xrl.InvalidArgument, match="serves Point-v0, not Other-v0"):
        client.add_env("Other-v0", point.address)
