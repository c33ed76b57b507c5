#!/usr/bin/python3
"""Real PyTorch exports imported by xrl (issue 28).

Policies shaped like Stable-Baselines3's MlpPolicy are built here in PyTorch (Debian's
python3-torch): separate 64-64 Tanh actor and critic networks, an action head and a value head,
orthogonal initialisation with SB3's gains (sqrt(2) for the hidden layers, 0.01 for the action
head, 1 for the value head, zero biases). Their forward(obs) returns what SB3's
`policy(obs, deterministic=True)` does: (actions, values, log-probability of the actions), using
torch.distributions' Categorical (discrete) and Normal summed over the action dimensions
(continuous), optionally behind an observation normaliser inside the graph (VecNormalize's
formula: clip((obs - mean) / sqrt(var + eps), -clip_obs, clip_obs)). Each is exported with
torch.onnx.export at opsets 11, 13 and 17, exactly as SB3's documentation exports a policy (a
batch-1 dummy input, no output names, so the action is the graph's first output).

xrl's interpreter must agree with the PyTorch module, both in float32, on 10,000 observations:
  - discrete: xrl's imported teacher (xrl_export_check import-onnx, default output, auto kind,
    which reads the ArgMax output through its scores) chooses the module's action, except where
    the module's two best logits are closer than float32 arithmetic resolves (relative gap below
    1e-5 of the logits' scale; counted, at most 0.1%);
  - continuous: the action output (xrl_export_check run-onnx) and the imported teacher's actions
    (import-onnx with the default output and auto kind, then label: the output clipped to the
    environment's action bounds, as SB3's predict() clips) are within 1e-5 relative of the
    module's, clipped the same way (relative to max(|module value|, the RMS of the module's
    action output over the observations): float32 rounding of an O(scale) sum is not relative
    to a value that happens to cross zero); the largest differences are printed;
  - importing the other two outputs as the teacher: for discrete actions both are refused, the
    value head as a Gemm's float and the log-probability with the GatherElements hint; for
    continuous actions the log-probability is refused naming its ReduceSum (the value head has
    the action's width and is accepted as named: nothing in the graph tells it apart);
  - the other outputs as the user could name them: the value head (and, for continuous actions,
    the log-probability: Pow, Log, ReduceSum, Expand, ConstantOfShape) within 1e-5 relative to
    max(|module value|, the output's RMS over the observations). The discrete log-probability
    gathers at the ArgMax's index, an index that depends on the observation, which xrl refuses
    (every index must be fixed at import); it is not an output a teacher is read from.
The models are generated here, in a temporary directory (nothing is committed).

Usage: onnx_torch_export_test.py XRL_EXPORT_CHECK
"""
import os
import subprocess
import sys
import tempfile

import numpy as np
import torch
from torch import nn

N_OBS = 10000
OPSETS = (11, 13, 17)
CASES = [
    # env, obs dim, actions (discrete) or action dims (continuous), continuous?, obs scale,
    # action head gain (SB3's 0.01; 30 stands in for a trained Pendulum policy whose mean often
    # leaves [-2, 2], so that the teacher's clipping is exercised)
    ("CartPole-v1", 4, 2, False, 2.0, 0.01),
    ("Acrobot-v1", 6, 3, False, 1.5, 0.01),
    ("Pendulum-v1", 3, 1, True, 2.0, 0.01),
    ("MountainCarContinuous-v0", 2, 1, True, 1.0, 0.01),
    ("Pendulum-v1", 3, 1, True, 2.0, 30.0),
]
# Gymnasium's action bounds of the continuous environments.
ACTION_BOUNDS = {"Pendulum-v1": (-2.0, 2.0), "MountainCarContinuous-v0": (-1.0, 1.0)}
# What the import of each non-action output must say (discrete, continuous); None: accepted.
REFUSALS = {
    (False, 1): "float computed by a Gemm",
    (False, 2): "read the policy from its action or logits output",
    (True, 1): None,
    (True, 2): "is computed through a ReduceSum",
}


def mlp(obs_dim):
    return nn.Sequential(nn.Linear(obs_dim, 64), nn.Tanh(), nn.Linear(64, 64), nn.Tanh())


def orthogonal(module, gain):
    for m in module.modules():
        if isinstance(m, nn.Linear):
            nn.init.orthogonal_(m.weight, gain=gain)
            nn.init.zeros_(m.bias)


class SB3LikePolicy(nn.Module):
    """MlpPolicy's shape and forward(obs, deterministic=True)."""

    def __init__(self, obs_dim, n_act, continuous, norm, action_gain=0.01):
        super().__init__()
        self.continuous = continuous
        self.flatten = nn.Flatten()
        self.policy_net = mlp(obs_dim)
        self.value_net_body = mlp(obs_dim)
        self.action_net = nn.Linear(64, n_act)
        self.value_net = nn.Linear(64, 1)
        orthogonal(self.policy_net, np.sqrt(2))
        orthogonal(self.value_net_body, np.sqrt(2))
        orthogonal(self.action_net, action_gain)
        orthogonal(self.value_net, 1.0)
        self.log_std = nn.Parameter(torch.full((n_act,), -0.5)) if continuous else None
        self.norm = norm
        if norm is not None:
            mean, var, clip, eps = norm
            self.register_buffer("obs_mean", torch.tensor(mean, dtype=torch.float32))
            self.register_buffer("obs_std", torch.sqrt(torch.tensor(var, dtype=torch.float32) + eps))
            self.clip = clip

    def forward(self, obs):
        if self.norm is not None:
            obs = torch.clamp((obs - self.obs_mean) / self.obs_std, -self.clip, self.clip)
        features = self.flatten(obs)
        latent_pi = self.policy_net(features)
        values = self.value_net(self.value_net_body(features))
        mean_or_logits = self.action_net(latent_pi)
        if self.continuous:
            std = torch.ones_like(mean_or_logits) * self.log_std.exp()
            dist = torch.distributions.Normal(mean_or_logits, std)
            actions = mean_or_logits
            log_prob = dist.log_prob(actions).sum(dim=1)
            actions = actions.reshape((-1, mean_or_logits.shape[1]))
        else:
            dist = torch.distributions.Categorical(logits=mean_or_logits)
            actions = torch.argmax(dist.probs, dim=1)
            log_prob = dist.log_prob(actions)
            actions = actions.reshape((-1,))
        return actions, values, log_prob

    def logits(self, obs):
        if self.norm is not None:
            obs = torch.clamp((obs - self.obs_mean) / self.obs_std, -self.clip, self.clip)
        return self.action_net(self.policy_net(self.flatten(obs)))


def output_names(path):
    import onnx  # Debian's python3-onnx
    return [o.name for o in onnx.load(path).graph.output]


def op_counts(path):
    try:
        import onnx  # Debian's python3-onnx; only for the report
    except ImportError:
        return ""
    counts = {}
    for node in onnx.load(path).graph.node:
        counts[node.op_type] = counts.get(node.op_type, 0) + 1
    return ", ".join(f"{k} {v}" for k, v in sorted(counts.items()))


def main():
    helper = sys.argv[1]
    torch.manual_seed(0)
    failures = 0
    worst_continuous = 0.0
    worst_teacher = 0.0
    seen_ops = set()
    with tempfile.TemporaryDirectory() as tmp:
        for ci, (env, dim, n_act, continuous, scale, gain) in enumerate(CASES):
            for with_norm in (False, True):
                rng = np.random.default_rng(1000 + 10 * ci + with_norm)
                norm = None
                if with_norm:
                    norm = (rng.uniform(-0.5, 0.5, dim).tolist(), rng.uniform(0.2, 3.0, dim).tolist(),
                            5.0, 1e-8)
                torch.manual_seed(ci * 2 + int(with_norm))
                module = SB3LikePolicy(dim, n_act, continuous, norm, gain).eval()
                obs = (rng.uniform(-1, 1, (N_OBS, dim)) * scale).astype(np.float32)
                obs_path = os.path.join(tmp, "obs.txt")
                np.savetxt(obs_path, obs, fmt="%.9g")
                with torch.no_grad():
                    x = torch.from_numpy(obs)
                    want_all = [t.numpy() for t in module(x)]
                    want_actions = want_all[0]
                    logits = module.logits(x).numpy().astype(np.float64)
                for opset in OPSETS:
                    path = os.path.join(tmp, f"{env}-{opset}-{with_norm}.onnx")
                    with torch.no_grad():
                        torch.onnx.export(module, torch.zeros(1, dim), path, opset_version=opset,
                                          input_names=["input"])
                    ops = op_counts(path)
                    seen_ops.update(o.split(" ")[0] for o in ops.split(", ") if o)
                    label = (f"{env}{f' (action gain {gain})' if gain != 0.01 else ''} opset "
                             f"{opset}{' with normalisation' if with_norm else ''} "
                             f"({os.path.getsize(path)} bytes; {ops})")
                    # The value head, and for continuous actions the log-probability (Pow, Log,
                    # ReduceSum, Expand, ConstantOfShape on real exports), as other outputs.
                    names = output_names(path)
                    for k in (1, 2) if continuous else (1,):
                        run = subprocess.run([helper, "run-onnx", path, str(dim), names[k], obs_path],
                                             capture_output=True, text=True)
                        if run.returncode != 0:
                            print(f"{label}: output {k} refused: {run.stderr.strip()}")
                            failures += 1
                            continue
                        got = np.array(run.stdout.split(), dtype=np.float64)
                        want = want_all[k].astype(np.float64).reshape(-1)
                        # Relative to the output's scale where it crosses zero (float32 rounding
                        # of an O(1) value is not relative to a value near 0).
                        floor = np.sqrt(np.mean(want * want))
                        rel = np.abs(got - want) / np.maximum(np.abs(want), floor)
                        print(f"{label}: output {k} ({'values' if k == 1 else 'log_prob'}) max "
                              f"relative difference {rel.max():.3g} (floor: the RMS {floor:.3g})")
                        if rel.max() > 1e-5:
                            failures += 1
                    teacher = os.path.join(tmp, "teacher.json")
                    for k in (1, 2):
                        imp = subprocess.run([helper, "import-onnx", path, env, "auto", "-",
                                              teacher, names[k]], capture_output=True, text=True)
                        want_msg = REFUSALS[(continuous, k)]
                        if want_msg is None:
                            ok = imp.returncode == 0
                        else:
                            ok = imp.returncode == 1 and want_msg in imp.stderr
                        print(f"{label}: importing output {k} as the teacher: "
                              f"{'accepted' if imp.returncode == 0 else imp.stderr.strip()}"
                              f"{'' if ok else ' (UNEXPECTED)'}")
                        if not ok:
                            failures += 1
                    if continuous:
                        imp = subprocess.run([helper, "import-onnx", path, env, "auto", "-", teacher],
                                             capture_output=True, text=True)
                        if imp.returncode != 0:
                            print(f"{label}: xrl refused it as a teacher: {imp.stderr.strip()}")
                            failures += 1
                            continue
                        got = np.array(subprocess.run([helper, "label", teacher, obs_path],
                                                      check=True, capture_output=True,
                                                      text=True).stdout.split(),
                                       dtype=np.float64).reshape(N_OBS, n_act)
                        low, high = ACTION_BOUNDS[env]
                        want = np.clip(want_actions.astype(np.float64).reshape(N_OBS, n_act), low,
                                       high)
                        diff = np.abs(got - want)
                        act_rms = float(np.sqrt(np.mean(want_actions.astype(np.float64) ** 2)))
                        rel = diff / np.maximum(np.abs(want), act_rms)
                        worst_teacher = max(worst_teacher, float(rel.max()))
                        clipped = int(np.sum((want == low) | (want == high)))
                        print(f"{label}: imported teacher's actions: max |xrl - torch| = "
                              f"{diff.max():.3g}, max relative {rel.max():.3g} ({clipped} "
                              f"clipped to the bounds)")
                        if rel.max() > 1e-5 or (gain > 1 and clipped < N_OBS // 10):
                            failures += 1
                        run = subprocess.run([helper, "run-onnx", path, str(dim), "-", obs_path],
                                             capture_output=True, text=True)
                        if run.returncode != 0:
                            print(f"{label}: xrl refused it: {run.stderr.strip()}")
                            failures += 1
                            continue
                        got = np.array(run.stdout.split(), dtype=np.float64).reshape(N_OBS, n_act)
                        want = want_actions.astype(np.float64).reshape(N_OBS, n_act)
                        diff = np.abs(got - want)
                        rel = diff / np.maximum(np.abs(want), act_rms)
                        worst_continuous = max(worst_continuous, float(rel.max()))
                        print(f"{label}: graph output: max |xrl - torch| = {diff.max():.3g}, max "
                              f"relative {rel.max():.3g} (floor: the RMS {act_rms:.3g})")
                        if rel.max() > 1e-5:
                            failures += 1
                    else:
                        imp = subprocess.run([helper, "import-onnx", path, env, "auto", "-", teacher],
                                             capture_output=True, text=True)
                        if imp.returncode != 0:
                            print(f"{label}: xrl refused it: {imp.stderr.strip()}")
                            failures += 1
                            continue
                        got = np.array(subprocess.run([helper, "label", teacher, obs_path],
                                                      check=True, capture_output=True,
                                                      text=True).stdout.split(), dtype=np.int64)
                        top2 = np.sort(logits, axis=1)[:, -2:]
                        scale_l = np.maximum(np.abs(logits).max(axis=1), 1e-30)
                        near_tie = (top2[:, 1] - top2[:, 0]) <= 1e-5 * scale_l
                        differ = got != want_actions
                        unexplained = int(np.sum(differ & ~near_tie))
                        print(f"{label}: {int(np.sum(~differ))}/{N_OBS} equal, "
                              f"{int(np.sum(differ & near_tie))} differences at near-ties, "
                              f"{unexplained} other differences")
                        if unexplained > 0 or np.sum(differ) > N_OBS // 1000:
                            failures += 1
                        if len(np.unique(want_actions)) < 2:
                            print(f"{label}: the module always takes one action")
                            failures += 1
    print(f"ops seen: {', '.join(sorted(seen_ops))}")
    print(f"continuous: the largest relative difference is {worst_continuous:.3g} (graph output), "
          f"{worst_teacher:.3g} (imported teacher's clipped actions)")
    print("FAIL" if failures else "PASS")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
