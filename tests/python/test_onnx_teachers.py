"""A user's own agent through xrl: a PyTorch policy shaped like Stable-Baselines3's MlpPolicy
(standing in for an SB3 model, which Debian does not package), wrapped the way SB3's
documentation exports it, written with xrl.export.export_policy, its VecNormalize statistics read
with xrl.export.vec_normalize_stats, imported with Client.import_teacher, then collected from,
distilled by VIPER with the rollout estimator, evaluated and explained."""
import json
import types

import numpy as np
import pytest
import torch
from torch import nn

import xrl
import xrl.export
from xrl.v1 import jobs_pb2


class MlpPolicy(nn.Module):
    """SB3's MlpPolicy for a discrete action space, smaller: separate Tanh actor and critic."""

    def __init__(self, obs_dim, n_actions, hidden=16):
        super().__init__()
        self.pi = nn.Sequential(nn.Linear(obs_dim, hidden), nn.Tanh(), nn.Linear(hidden, hidden),
                                nn.Tanh())
        self.vf = nn.Sequential(nn.Linear(obs_dim, hidden), nn.Tanh(), nn.Linear(hidden, hidden),
                                nn.Tanh())
        self.action_net = nn.Linear(hidden, n_actions)
        self.value_net = nn.Linear(hidden, 1)

    def forward(self, obs, deterministic=True):
        dist = torch.distributions.Categorical(logits=self.action_net(self.pi(obs)))
        actions = torch.argmax(dist.probs, dim=1)
        return actions.reshape((-1,)), self.value_net(self.vf(obs)), dist.log_prob(actions)


class OnnxablePolicy(nn.Module):
    """The wrapper SB3's documentation exports."""

    def __init__(self, policy):
        super().__init__()
        self.policy = policy

    def forward(self, observation):
        return self.policy(observation, deterministic=True)


def make_policy():
    torch.manual_seed(3)
    policy = MlpPolicy(4, 2)
    # A pole-balancing controller in the action head: push towards where the pole falls.
    with torch.no_grad():
        policy.action_net.weight.zero_()
        policy.action_net.bias.zero_()
        policy.pi[0].weight.zero_()
        policy.pi[0].bias.zero_()
        policy.pi[0].weight[0, 2] = 3.0
        policy.pi[0].weight[0, 3] = 1.0
        policy.pi[2].weight.zero_()
        policy.pi[2].bias.zero_()
        policy.pi[2].weight[0, 0] = 3.0
        policy.action_net.weight[0, 0] = -5.0
        policy.action_net.weight[1, 0] = 5.0
    return policy


def test_vec_normalize_stats_reads_every_form(tmp_path):
    rms = types.SimpleNamespace(mean=np.array([0.5, -1.0]), var=np.array([2.0, 0.25]))
    vec = types.SimpleNamespace(obs_rms=rms, clip_obs=5.0, epsilon=1e-6, norm_obs=True)
    want = {"mean": [0.5, -1.0], "var": [2.0, 0.25], "clip_obs": 5.0, "epsilon": 1e-6}
    assert xrl.export.vec_normalize_stats(vec) == want
    assert xrl.export.vec_normalize_stats(rms) == dict(want, clip_obs=10.0, epsilon=1e-8)
    assert xrl.export.vec_normalize_stats({"mean": [0.5, -1.0], "var": [2.0, 0.25]},
                                          clip_obs=5.0, epsilon=1e-6) == want
    path = xrl.export.write_obs_norm(vec, tmp_path / "norm.json")
    assert json.loads(path.read_text()) == want
    with pytest.raises(ValueError, match="mean has 2 values and var 1"):
        xrl.export.vec_normalize_stats({"mean": [0, 1], "var": [1]})
    with pytest.raises(ValueError, match="norm_obs=False"):
        xrl.export.vec_normalize_stats(types.SimpleNamespace(obs_rms=rms, norm_obs=False))
    with pytest.raises(TypeError):
        xrl.export.vec_normalize_stats(42)


def test_the_sb3_recipe_end_to_end(client, tmp_path):
    path = xrl.export.export_policy(OnnxablePolicy(make_policy()), 4, tmp_path / "policy.onnx")
    # An identity normaliser (mean 0, var 1 - eps) keeps the controller's meaning.
    stats = types.SimpleNamespace(obs_rms=types.SimpleNamespace(mean=np.zeros(4),
                                                                var=np.ones(4) - 1e-8),
                                  clip_obs=10.0, epsilon=1e-8)
    teacher = client.import_teacher(path, "CartPole-v1", obs_norm=stats)
    assert teacher.state == "SUCCEEDED"
    assert teacher.spec.output_kind == "logits"  # the ArgMax read as its scores
    assert teacher.spec.obs_norm

    evaluation = client.evaluate(teacher, episodes=5, seed=3).wait(timeout=60)
    assert evaluation.result.mean_return > 100  # far above a random policy's ~22

    dataset = client.collect(teacher, steps=600).wait(timeout=60)
    viper = client.distill(dataset, max_depth=2, method="viper", iterations=1,
                           steps_per_iteration=200, q_estimator="rollout",
                           dagger={"eval_episodes": 2, "horizon": 5}).wait(timeout=120)
    assert viper.spec.dagger.q_estimator == jobs_pb2.Q_ESTIMATOR_ROLLOUT

    explanation = client.explain(teacher, [0.0, 0.0, 0.05, 0.1])
    assert explanation.WhichOneof("model") == "teacher"
    assert not explanation.teacher.HasField("value")  # no critic
    assert explanation.teacher.HasField("margin") and explanation.teacher.margin > 0
    assert [s.name for s in explanation.teacher.sensitivity][2] == "Pole Angle"
    # The pole angle pushes the controller hardest; the cart position not at all.
    sens = {s.name: s for s in explanation.teacher.sensitivity}
    assert abs(sens["Pole Angle"].d_log_prob) > abs(sens["Cart Velocity"].d_log_prob)
    assert sens["Cart Position"].below_resolution


def test_import_teacher_refuses_another_output_naming_it(client, tmp_path):
    path = xrl.export.export_policy(OnnxablePolicy(make_policy()), 4, tmp_path / "named.onnx",
                                    output_names=["actions", "values", "log_prob"])
    with pytest.raises(xrl.InvalidArgument, match="output 'values' \\(logits\\): holds 1 values"):
        client.import_teacher(path, "CartPole-v1", output="values", output_kind="logits")
    with pytest.raises(xrl.InvalidArgument, match="not a graph output"):
        client.import_teacher(path, "CartPole-v1", output="nope")
    assert client.import_teacher(path.read_bytes(), "CartPole-v1",
                                 output="actions").state == "SUCCEEDED"


# A stand-in for the stable_baselines3 package (Debian does not package it): PPO.load gives an
# object whose .policy is the SB3-shaped MlpPolicy above, VecNormalize.load a normaliser of SB3's
# shape. Only what the recipe in docs/onnx_teachers.md calls.
_SB3_SHIM = {
    "stable_baselines3/__init__.py": """
import types
policy_factory = None  # set by the test

class PPO:
    @staticmethod
    def load(path, device="auto"):
        return types.SimpleNamespace(policy=policy_factory())
""",
    "stable_baselines3/common/__init__.py": "",
    "stable_baselines3/common/vec_env.py": """
import types
import numpy as np

class VecNormalize:
    @staticmethod
    def load(path, venv):
        rms = types.SimpleNamespace(mean=np.zeros(4), var=np.ones(4) - 1e-8)
        return types.SimpleNamespace(obs_rms=rms, clip_obs=10.0, epsilon=1e-8, norm_obs=True)
""",
}


def _recipe_blocks():
    """The Python blocks of the doc's Stable-Baselines3 recipe, as written there, and its xrlctl
    import line."""
    import os
    import sys
    import textwrap
    docs = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "onnx_teachers.md")
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "docs"))
    from extract_blocks import blocks
    python = [textwrap.dedent("\n".join(body)) for _, reason, lang, _, body in blocks(docs)
              if lang == "python" and "Stable-Baselines3" in reason]
    with open(docs, encoding="utf-8") as f:
        imports = [line.strip() for line in f if line.strip().startswith("xrlctl teachers import")]
    return python, imports[0]


def test_the_docs_sb3_recipe_runs_verbatim(server, client, xrld_binary, tmp_path, monkeypatch):
    import os
    import subprocess
    import sys
    python, import_line = _recipe_blocks()
    assert len(python) == 2 and "PPO.load" in python[0] and "write_obs_norm" in python[1]
    for name, text in _SB3_SHIM.items():
        (tmp_path / "shim" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "shim" / name).write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path / "shim"))
    monkeypatch.chdir(tmp_path)
    import stable_baselines3
    monkeypatch.setattr(stable_baselines3, "policy_factory", make_policy)
    namespace = {"venv": None}  # the user's vector environment, which VecNormalize.load takes
    for block in python:
        exec(compile(block, "docs/onnx_teachers.md", "exec"), namespace)
    assert (tmp_path / "policy.onnx").stat().st_size > 0
    assert json.loads((tmp_path / "norm.json").read_text())["clip_obs"] == 10.0
    # Step 3 as the doc writes it, with the real xrlctl beside the xrld under test.
    bin_dir = os.path.dirname(os.path.abspath(xrld_binary))
    env = dict(os.environ, XRL_SERVER=server.target, PATH=bin_dir + os.pathsep + os.environ["PATH"])
    command = import_line.split()
    done = subprocess.run(command[:1] + ["-o", "json"] + command[1:], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    teacher = client.job(json.loads(done.stdout)["id"])
    assert teacher.state == "SUCCEEDED" and teacher.spec.output_kind == "logits"
    assert teacher.spec.obs_norm
    # The Python form of step 3, with the namespace's `vec` from step 2.
    again = client.import_teacher("policy.onnx", "CartPole-v1", obs_norm=namespace["vec"])
    assert again.state == "SUCCEEDED"
    evaluation = client.evaluate(teacher, episodes=5, seed=3).wait(timeout=60)
    assert evaluation.result.mean_return > 100  # the stand-in balances; random is ~22
    for name in [m for m in sys.modules if m.split(".")[0] == "stable_baselines3"]:
        del sys.modules[name]
