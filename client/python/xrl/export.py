"""The exporting side of `xrlctl teachers import`: a PyTorch policy written as the ONNX model xrl
reads, and Stable-Baselines3 VecNormalize statistics as the normaliser it applies first.

PyTorch is imported only by export_policy (Debian's python3-torch); the rest needs nothing beyond
the standard library, so `import xrl` works without either.

    import xrl, xrl.export
    xrl.export.export_policy(OnnxablePolicy(model.policy), obs_dim=4, path="policy.onnx")
    stats = xrl.export.vec_normalize_stats(vec_normalize)     # or its obs_rms, or a dict
    teacher = client.import_teacher("policy.onnx", "CartPole-v1", obs_norm=stats)
"""
import json
import math
import os

# VecNormalize's defaults (stable_baselines3.common.vec_env.VecNormalize).
DEFAULT_CLIP_OBS = 10.0
DEFAULT_EPSILON = 1e-8


def export_policy(module, obs_dim, path, opset=17, output_names=None):
    """Writes `module` (a torch.nn.Module taking a float32 [1, obs_dim] observation) to `path`
    with torch.onnx.export, as SB3's documentation does: a batch-1 dummy input named "obs", the
    module's outputs named `output_names` when given (xrl reads the first unless
    `teachers import --output` names another). For an SB3 policy wrap it so that forward(obs)
    returns policy(obs, deterministic=True): its first output is then the action (an ArgMax,
    which xrl reads through the logits behind it). opset: 11..17. Returns `path`."""
    try:
        import torch
    except ImportError as e:  # pragma: no cover - depends on the machine
        raise ImportError("xrl.export.export_policy needs PyTorch (Debian: python3-torch)") from e
    if not 11 <= int(opset) <= 17:
        raise ValueError(f"opset {opset} is outside 11..17")
    if int(obs_dim) < 1:
        raise ValueError(f"obs_dim {obs_dim} must be at least 1")
    was_training = module.training
    module.eval()
    try:
        with torch.no_grad():
            torch.onnx.export(module, torch.zeros(1, int(obs_dim), dtype=torch.float32),
                              os.fspath(path), opset_version=int(opset), input_names=["obs"],
                              output_names=list(output_names) if output_names else None)
    finally:
        module.train(was_training)
    return path


def _floats(values, what):
    out = [float(v) for v in (values.tolist() if hasattr(values, "tolist") else values)]
    if not out:
        raise ValueError(f"{what} is empty")
    for v in out:
        if not math.isfinite(v):
            raise ValueError(f"{what} holds a non-finite value {v}")
    return out


def vec_normalize_stats(source, clip_obs=None, epsilon=None):
    """The statistics `teachers import --obs-norm` takes, as a dict {"mean", "var", "clip_obs",
    "epsilon"}, from any of:
      - a VecNormalize (its obs_rms.mean/.var, clip_obs and epsilon are read);
      - its obs_rms (a RunningMeanStd: .mean and .var), with clip_obs/epsilon given here or
        VecNormalize's defaults (10 and 1e-8);
      - a dict with "mean" and "var" (and optionally "clip_obs", "epsilon");
      - the path of a VecNormalize pickle saved by SB3 (`vec_normalize.save(path)`); reading it
        runs pickle, which needs stable_baselines3 installed and must only be used on files you
        trust.
    Arguments clip_obs / epsilon override what the source says."""
    if isinstance(source, (str, os.PathLike)):
        import pickle  # noqa: S403 - documented: the user's own files only

        with open(source, "rb") as f:
            source = pickle.load(f)  # noqa: S301
    if isinstance(source, dict):
        mean, var = source.get("mean"), source.get("var")
        clip = source.get("clip_obs", DEFAULT_CLIP_OBS)
        eps = source.get("epsilon", DEFAULT_EPSILON)
    elif hasattr(source, "obs_rms"):
        rms = source.obs_rms
        if isinstance(rms, dict):
            raise ValueError("a VecNormalize over a Dict observation space is not supported")
        mean, var = rms.mean, rms.var
        clip = getattr(source, "clip_obs", DEFAULT_CLIP_OBS)
        eps = getattr(source, "epsilon", DEFAULT_EPSILON)
        if getattr(source, "norm_obs", True) is False:
            raise ValueError("the VecNormalize does not normalise observations (norm_obs=False): "
                             "import without --obs-norm")
    elif hasattr(source, "mean") and hasattr(source, "var"):
        mean, var = source.mean, source.var
        clip, eps = DEFAULT_CLIP_OBS, DEFAULT_EPSILON
    else:
        raise TypeError(f"cannot read VecNormalize statistics from {type(source).__name__}")
    if mean is None or var is None:
        raise ValueError("the statistics need both 'mean' and 'var'")
    stats = {"mean": _floats(mean, "mean"), "var": _floats(var, "var"),
             "clip_obs": float(clip if clip_obs is None else clip_obs),
             "epsilon": float(eps if epsilon is None else epsilon)}
    if len(stats["mean"]) != len(stats["var"]):
        raise ValueError(f"mean has {len(stats['mean'])} values and var {len(stats['var'])}")
    if any(v < 0 for v in stats["var"]):
        raise ValueError("var holds a negative value")
    if not stats["clip_obs"] > 0 or not stats["epsilon"] > 0:
        raise ValueError("clip_obs and epsilon must be > 0")
    return stats


def write_obs_norm(stats, path):
    """Writes vec_normalize_stats(stats) as the JSON file `xrlctl teachers import --obs-norm`
    reads. Returns `path`."""
    with open(path, "w", encoding="utf-8") as f:
        json.dump(vec_normalize_stats(stats), f)
    return path
