"""A small pipeline through the client: results_frame, paper_table, plot_returns, report."""
import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402

import xrl  # noqa: E402
from xrl.v1 import jobs_pb2  # noqa: E402


@pytest.fixture(scope="module")
def pipeline(client):
    job = client.pipeline(envs="CartPole-v1", seed=0, timesteps=4096, steps=1000, episodes=5,
                          depths=[1, 2], command="pytest tests/python")
    return job.wait(timeout=120)


def test_pipeline_result_and_children(client, pipeline):
    result = pipeline.result
    assert isinstance(result, jobs_pb2.PipelineResult)
    assert [e.env_id for e in result.envs] == ["CartPole-v1"]
    assert [a.name for a in result.envs[0].agents] == ["teacher", "tree-d1", "tree-d2", "logreg"]
    children = list(pipeline.children())
    assert children and all(c.parent == pipeline.id for c in children)
    assert {c.kind for c in children} == {"train", "collect", "distill", "evaluate"}
    assert pipeline.spec.command == "pytest tests/python" and pipeline.spec.episodes == 5


def test_results_frame_has_a_row_per_agent(pipeline):
    frame = xrl.results_frame(pipeline)
    agents = pipeline.result.envs[0].agents
    assert list(frame["agent"]) == [a.name for a in agents]
    assert list(frame["mean_return"]) == [a.mean_return for a in agents]
    assert list(frame["episodes"]) == [5] * 4
    teacher = frame.iloc[0]
    assert teacher["method"] is None and teacher["label"] == "PPO teacher"
    assert frame["fidelity"].iloc[0] != frame["fidelity"].iloc[0]  # NaN for the teacher
    assert frame["fidelity"].iloc[1:].between(0, 1).all()
    assert list(frame["method"].iloc[1:]) == ["bc"] * 3
    assert list(frame["max_depth"].iloc[1:3]) == [1, 2]
    assert (frame["reward_threshold"] == 475).all()
    assert list(frame["solved"]) == [a.mean_return >= 475 for a in agents]


def test_paper_table_is_one_row_per_environment(pipeline):
    table = xrl.paper_table(pipeline)
    assert list(table.index) == ["CartPole-v1"]
    assert list(table.columns) == ["teacher", "tree-d1", "tree-d2", "logreg"]
    agents = {a.name: a.mean_return for a in pipeline.result.envs[0].agents}
    assert table.loc["CartPole-v1"].to_dict() == agents


def test_plot_returns_draws_a_bar_per_agent_and_the_threshold(pipeline):
    fig = xrl.plot_returns(pipeline)
    (ax,) = fig.axes
    assert ax.get_title() == "CartPole-v1"
    heights = [bar.get_height() for bar in ax.patches]
    assert heights == pytest.approx([a.mean_return for a in pipeline.result.envs[0].agents])
    assert [t.get_text() for t in ax.get_xticklabels()] == [
        "PPO teacher", "tree d1", "tree d2", "logistic regression"]
    assert any(list(line.get_ydata()) == [475, 475] for line in ax.get_lines())


def test_results_frame_of_evaluate_jobs_names_agents_as_a_pipeline_does(client, pipeline):
    children = {c.id: c for c in pipeline.children()}
    agents = pipeline.result.envs[0].agents
    frame = xrl.results_frame([children[a.evaluate_job] for a in agents])
    assert list(frame["agent"]) == [a.name for a in agents]
    assert list(frame["label"]) == [a.label for a in agents]
    assert list(frame["mean_return"]) == [a.mean_return for a in agents]
    assert list(frame["n_leaves"].iloc[1:3]) == [a.n_leaves for a in agents[1:3]]


def test_report_is_downloaded_safely(client, pipeline, tmp_path):
    out = tmp_path / "report"
    written = client.report(pipeline, out)
    assert written[0] == str(out / "index.html")
    assert sorted(written) == sorted(str(out / f) for f in pipeline.result.files)
    assert (out / "index.html").read_text().lstrip().lower().startswith("<!doctype html")
    with pytest.raises(xrl.FailedPrecondition, match="overwrite=True"):
        client.report(pipeline.id, out)
    assert client.report(pipeline.id, out, overwrite=True) == written
    with pytest.raises(xrl.FailedPrecondition, match="not a pipeline"):
        client.report(next(iter(pipeline.children())), tmp_path / "no")


def test_pipeline_tune_options_reach_the_stored_spec(client):
    job = client.pipeline(envs="CartPole-v1", seed=0, timesteps=4096, steps=1000, episodes=5,
                          depths=[1], methods=["tune"], tune={"budget": 5, "search_episodes": 2})
    try:
        tune = client.job(job).spec.tune
        assert tune.budget == 5 and tune.search_episodes == 2
    finally:
        client.cancel(job)
    with pytest.raises(xrl.InvalidArgument, match="tune"):
        client.pipeline(envs="CartPole-v1", tune={"budget": 5})  # no tune method
