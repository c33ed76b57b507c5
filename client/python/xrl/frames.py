"""Pipeline results as pandas DataFrames and matplotlib bar plots (pandas and matplotlib are
optional: imported only when these are called)."""
from xrl import errors
from xrl.job import Job
from xrl.v1 import jobs_pb2

# Columns of results_frame, from AgentResult (jobs.proto), then the environment's threshold.
COLUMNS = ("env_id", "agent", "label", "method", "mean_return", "std_return", "min_return",
           "max_return", "episodes", "fidelity", "train_accuracy", "n_leaves", "depth",
           "max_depth", "fit_seconds", "search_return", "model_job", "evaluate_job")


def _agents(results):
    """The AgentResults of a pipeline Job (finished: its result; running: those evaluated so
    far) or of a PipelineResult."""
    if isinstance(results, Job):
        if results.kind != "pipeline":
            raise errors.FailedPrecondition(f"job {results.id} is a {results.kind} job, not a "
                                            "pipeline")
        if results.state == "SUCCEEDED":
            return _agents(results.result)
        results.refresh()
        if results.state == "SUCCEEDED":
            return _agents(results.result)
        metrics = results.metrics
        return list(metrics.agents) if metrics is not None else []
    if isinstance(results, jobs_pb2.PipelineResult):
        agents = []
        for env in results.envs:
            for agent in env.agents:
                if not agent.env_id:  # AgentResult names its environment; older servers did not
                    named = jobs_pb2.AgentResult()
                    named.CopyFrom(agent)
                    named.env_id = env.env_id
                    agent = named
                agents.append(agent)
        return agents
    if isinstance(results, (list, tuple)) and all(isinstance(j, Job) for j in results):
        return [_agent_of_evaluation(j) for j in results]
    raise TypeError("expected a pipeline xrl.Job, an xrl.v1.PipelineResult or a list of "
                    f"evaluate xrl.Jobs, not {type(results).__name__}")


def _agent_of_evaluation(job):
    """The AgentResult a pipeline would have made of an evaluate job and its policy's job."""
    if job.kind != "evaluate":
        raise errors.FailedPrecondition(f"job {job.id} is a {job.kind} job, not an evaluate job")
    result = job.wait().result
    policy = job._client.job(job.spec.policy)
    agent = jobs_pb2.AgentResult(
        env_id=job.spec.env_id, model_job=policy.id, evaluate_job=job.id,
        episodes=result.episodes, mean_return=result.mean_return, std_return=result.std_return,
        min_return=result.min_return, max_return=result.max_return)
    if result.HasField("fidelity"):
        agent.fidelity = result.fidelity
    if policy.kind == "train":
        agent.name, agent.label = "teacher", "PPO teacher"
        agent.fit_seconds = policy.result.wall_seconds
        return agent
    distilled = policy.result
    agent.method = distilled.method
    agent.train_accuracy = distilled.train_accuracy
    agent.fit_seconds = distilled.fit_seconds
    method = jobs_pb2.Method.Name(distilled.method).removeprefix("METHOD_").lower()
    prefix = "" if method == "bc" else f"{method}-"
    label_prefix = {"dagger": "DAgger ", "viper": "VIPER ", "tune": "tuned "}.get(method, "")
    if distilled.WhichOneof("model_summary") == "tree":
        agent.max_depth = policy.spec.tree.max_depth
        agent.n_leaves, agent.depth = distilled.tree.n_leaves, distilled.tree.depth
        agent.name = f"{prefix}tree-d{agent.max_depth}"
        agent.label = f"{label_prefix}tree d{agent.max_depth}"
        if distilled.HasField("tune"):
            agent.search_return = distilled.tune.search_return
    else:
        agent.name, agent.label = f"{prefix}logreg", f"{label_prefix}logistic regression"
    return agent


def results_frame(pipeline):
    """One row per agent of a pipeline (a Job, finished or running, or a PipelineResult; or a
    list of evaluate Jobs, each waited for, named as a pipeline names its agents):
    env_id, agent ("teacher", "tree-d2", "dagger-tree-d2", ...), label, method ("bc", ...;
    None for the teacher), the evaluation's mean/std/min/max return and episodes, fidelity and
    train_accuracy (students), n_leaves / depth / max_depth (trees), fit_seconds, search_return
    (tuned trees), the model's and evaluation's job ids; plus reward_threshold and solved when
    given Jobs (from the server's environment registry)."""
    import pandas as pd

    rows = []
    for a in _agents(pipeline):
        method = jobs_pb2.Method.Name(a.method)
        rows.append({
            "env_id": a.env_id, "agent": a.name, "label": a.label,
            "method": None if a.method == jobs_pb2.METHOD_UNSPECIFIED
            else method.removeprefix("METHOD_").lower(),
            "mean_return": a.mean_return, "std_return": a.std_return,
            "min_return": a.min_return, "max_return": a.max_return, "episodes": a.episodes,
            "fidelity": a.fidelity if a.HasField("fidelity") else None,
            "train_accuracy": a.train_accuracy if a.HasField("train_accuracy") else None,
            "n_leaves": a.n_leaves or None, "depth": a.depth if a.n_leaves else None,
            "max_depth": a.max_depth or None, "fit_seconds": a.fit_seconds,
            "search_return": a.search_return if a.HasField("search_return") else None,
            "model_job": a.model_job, "evaluate_job": a.evaluate_job,
        })
    frame = pd.DataFrame(rows, columns=list(COLUMNS))
    for column in ("fidelity", "train_accuracy", "search_return"):
        frame[column] = frame[column].astype("float64")
    for column in ("n_leaves", "depth", "max_depth"):
        frame[column] = frame[column].astype("Int64")
    client = pipeline._client if isinstance(pipeline, Job) else (
        pipeline[0]._client if isinstance(pipeline, (list, tuple)) and pipeline else None)
    if client is not None:
        # Pendulum-v1 has no threshold (the field is absent): NaN, so it is never "solved".
        thresholds = {e.id: e.reward_threshold if e.HasField("reward_threshold") else float("nan")
                      for e in client.envs()}
        frame["reward_threshold"] = frame["env_id"].map(thresholds).astype("float64")
        frame["solved"] = frame["mean_return"] >= frame["reward_threshold"]
    return frame


def paper_table(pipeline):
    """The paper's table: one row per environment, one column per behaviour-cloning agent
    (teacher, tree-d1 .. tree-d4, logreg, in the pipeline's order), the mean evaluation return
    in each cell. `pipeline` as for results_frame, or its DataFrame."""
    frame = pipeline if hasattr(pipeline, "columns") else results_frame(pipeline)
    paper = frame[frame["method"].isna() | (frame["method"] == "bc")]
    order = list(dict.fromkeys(paper["agent"]))
    table = paper.pivot(index="env_id", columns="agent", values="mean_return")
    table = table.reindex(index=list(dict.fromkeys(paper["env_id"])), columns=order)
    table.index.name = table.columns.name = None
    return table


def plot_returns(pipeline, axes=None):
    """The report's bar plot: per environment, each agent's mean return with its standard
    deviation as error bars and the solved threshold as a dashed line. `pipeline` as for
    results_frame, or its DataFrame. axes: one matplotlib Axes per environment (default: a
    new figure). Returns the figure."""
    import matplotlib.pyplot as plt

    frame = pipeline if hasattr(pipeline, "columns") else results_frame(pipeline)
    env_ids = list(dict.fromkeys(frame["env_id"]))
    if not env_ids:
        raise errors.FailedPrecondition("no agent has been evaluated yet: nothing to plot")
    if axes is None:
        fig, axes = plt.subplots(1, len(env_ids), figsize=(5 * len(env_ids), 4), squeeze=False)
        axes = list(axes[0])
    else:
        axes = list(axes) if hasattr(axes, "__iter__") else [axes]
        fig = axes[0].figure
    if len(axes) != len(env_ids):
        raise errors.InvalidArgument(f"{len(env_ids)} environments need {len(env_ids)} axes, "
                                     f"got {len(axes)}")
    for ax, env_id in zip(axes, env_ids):
        rows = frame[frame["env_id"] == env_id]
        positions = range(len(rows))
        ax.bar(positions, rows["mean_return"], yerr=rows["std_return"], capsize=4,
               color=["#4c72b0" if a == "teacher" else "#dd8452" for a in rows["agent"]])
        ax.set_xticks(list(positions))
        ax.set_xticklabels(rows["label"], rotation=30, ha="right")
        ax.set_title(env_id)
        ax.set_ylabel("mean return")
        if "reward_threshold" in rows and rows["reward_threshold"].notna().any():
            threshold = rows["reward_threshold"].iloc[0]
            ax.axhline(threshold, linestyle="--", color="grey", label=f"solved ({threshold:g})")
            ax.legend(loc="best")
    fig.tight_layout()
    return fig
