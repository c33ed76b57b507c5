"""A user's own continuous-action agent through xrl's Python client: a PyTorch Gaussian policy
shaped like Stable-Baselines3's MlpPolicy for a Box action space (separate Tanh actor and critic,
a value head, a state-independent log standard deviation; forward returns the mean action, the
value and the diagonal Gaussian's log-density, as SB3's does), exported with torch.onnx.export
(xrl.export.export_policy), imported with Client.import_teacher, then collected from, distilled
into a regression tree (by BC and by VIPER with the rollout estimator), evaluated, explained and
run through a pipeline, all on the real xrld."""
import math

import pytest
import torch
from torch import nn

import xrl.export

OBS_DIM = 3  # Pendulum-v1: cos(theta), sin(theta), angular velocity


class GaussianMlpPolicy(nn.Module):
    """SB3's MlpPolicy for a Box action space, smaller."""

    def __init__(self, obs_dim, action_dim, hidden=16):
        super().__init__()
        self.pi = nn.Sequential(nn.Linear(obs_dim, hidden), nn.Tanh(), nn.Linear(hidden, hidden),
                                nn.Tanh())
        self.vf = nn.Sequential(nn.Linear(obs_dim, hidden), nn.Tanh(), nn.Linear(hidden, hidden),
                                nn.Tanh())
        self.action_net = nn.Linear(hidden, action_dim)
        self.value_net = nn.Linear(hidden, 1)
        self.log_std = nn.Parameter(torch.full((action_dim,), -0.5))

    def forward(self, obs, deterministic=True):
        mean = self.action_net(self.pi(obs))
        std = torch.exp(self.log_std)
        actions = mean  # deterministic: the mean
        log_prob = (-((actions - mean) ** 2) / (2 * std ** 2) - torch.log(std)
                    - 0.5 * math.log(2 * math.pi)).sum(dim=1)
        return actions, self.value_net(self.vf(obs)), log_prob


class OnnxablePolicy(nn.Module):
    """The wrapper SB3's documentation exports."""

    def __init__(self, policy):
        super().__init__()
        self.policy = policy

    def forward(self, observation):
        return self.policy(observation, deterministic=True)


def make_policy():
    """Orthogonally initialised like SB3's, then an actor whose mean is
    -5 tanh(tanh(0.1 * angular velocity)): a damping torque, independent of the angle, whose
    derivative in the angular velocity at 0 is -5 * 0.1 = -0.5."""
    torch.manual_seed(5)
    policy = GaussianMlpPolicy(OBS_DIM, 1)
    for module in policy.modules():
        if isinstance(module, nn.Linear):
            nn.init.orthogonal_(module.weight, gain=math.sqrt(2))
            nn.init.zeros_(module.bias)
    with torch.no_grad():
        for layer in (policy.pi[0], policy.pi[2], policy.action_net):
            layer.weight.zero_()
            layer.bias.zero_()
        policy.pi[0].weight[0, 2] = 0.1
        policy.pi[2].weight[0, 0] = 1.0
        policy.action_net.weight[0, 0] = -5.0
    return policy


@pytest.fixture(scope="module")
def imported(client, tmp_path_factory):
    """The policy, and its import job."""
    policy = make_policy()
    path = xrl.export.export_policy(OnnxablePolicy(policy),
                                    OBS_DIM, tmp_path_factory.mktemp("gaussian") / "policy.onnx")
    return policy, client.import_teacher(path, "Pendulum-v1")


def test_a_gaussian_teacher_is_imported_as_its_mean_action(imported):
    _, teacher = imported
    assert teacher.state == "SUCCEEDED"
    assert teacher.kind == "import"
    assert teacher.spec.env_id == "Pendulum-v1"
    assert teacher.spec.output_kind == "action"  # the first output, the mean


def test_collect_regression_tree_evaluate_and_explain(client, imported):
    policy, teacher = imported
    dataset = client.collect(teacher, steps=400, seed=4).wait(timeout=60)
    assert dataset.state == "SUCCEEDED"
    assert dataset.result.rows == 400
    tree = client.distill(dataset, student="tree", max_depth=2).wait(timeout=60)
    assert tree.state == "SUCCEEDED"
    assert tree.result.HasField("train_mae")  # a regression tree: distances, not agreement
    assert 1 <= tree.result.tree.n_leaves <= 4

    # VIPER on it: the rollout estimator (the import has no critic), chosen by the keyword.
    viper = client.distill(dataset, student="tree", max_depth=2, method="viper", iterations=1,
                           steps_per_iteration=100, q_estimator="rollout",
                           dagger={"eval_episodes": 1, "horizon": 5}).wait(timeout=120)
    assert viper.state == "SUCCEEDED", viper.error
    assert viper.result.HasField("train_mae")

    evaluation = client.evaluate(teacher, episodes=2, seed=7).wait(timeout=60)
    assert evaluation.state == "SUCCEEDED"
    # Pendulum's reward is at most 0 per step, 200 steps per episode.
    assert -200 * 16.3 <= evaluation.result.mean_return <= 0
    student = client.evaluate(tree, episodes=2, seed=7).wait(timeout=60)
    assert student.result.HasField("action_mae")
    assert 0.0 <= student.result.action_mae <= 4.0  # the torque box is [-2, 2]

    obs = [1.0, 0.0, 2.0]
    explanation = client.explain(teacher, obs)
    with torch.no_grad():
        want = policy(torch.tensor([obs]))[0][0, 0].item()
    assert len(explanation.action_values) == 1
    assert explanation.action_values[0] == pytest.approx(max(-2.0, min(2.0, want)), rel=1e-5)
    assert explanation.WhichOneof("model") == "teacher"
    assert not explanation.teacher.HasField("value")  # no critic
    sens = {s.name: s for s in explanation.teacher.sensitivity}
    assert len(sens) == OBS_DIM
    # The torque does not depend on the angle; in the angular velocity its derivative is
    # -5 * 0.1 * tanh'(tanh(0.2)) * tanh'(0.2), computed here in double.
    inner = math.tanh(0.2)
    slope = -5.0 * (1 - math.tanh(inner) ** 2) * (1 - inner ** 2) * 0.1
    velocity = explanation.teacher.sensitivity[2]
    assert velocity.d_action[0] == pytest.approx(slope, rel=1e-3)
    assert not velocity.below_resolution
    assert explanation.teacher.sensitivity[0].below_resolution
    assert explanation.teacher.sensitivity[1].below_resolution


def test_a_pipeline_uses_the_imported_teacher(client, imported):
    _, teacher = imported
    pipeline = client.pipeline(teachers=[teacher], steps=200, episodes=2, depths=[1],
                               logreg=False).wait(timeout=120)
    assert pipeline.state == "SUCCEEDED", pipeline.error
    assert list(pipeline.spec.env_ids) == ["Pendulum-v1"]
    assert list(pipeline.spec.teachers) == [teacher.id]
    kinds = sorted(child.kind for child in pipeline.children())
    assert kinds == ["collect", "distill", "evaluate", "evaluate"]  # no train
    (env,) = pipeline.result.envs
    assert env.teacher_timesteps == 0
    assert [a.name for a in env.agents] == ["teacher", "tree-d1"]
    assert env.agents[0].model_job == teacher.id
    assert env.agents[0].label == "imported teacher"
    assert env.agents[1].HasField("action_mae")


def test_a_pipeline_refuses_a_teacher_of_an_environment_it_does_not_list(client, imported):
    _, teacher = imported
    with pytest.raises(xrl.InvalidArgument, match="pipeline.teachers.*not in pipeline.env_ids"):
        client.pipeline(envs="CartPole-v1", teachers=[teacher.id])
    with pytest.raises(xrl.NotFound, match="pipeline.teachers"):
        client.pipeline(teachers=["j0123456789abcdef"])
