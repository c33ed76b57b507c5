"""Jobs through xrl.Client against a real xrld: submit, wait, watch, cancel, list, errors."""
import itertools

import grpc
import pytest

import xrl
from xrl.v1 import jobs_pb2

from conftest import DATASET_STEPS, TEACHER_STEPS


def test_envs_lists_the_registry(client):
    envs = {e.id: e for e in client.envs()}
    assert {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"} <= envs.keys()
    cartpole = envs["CartPole-v1"]
    assert cartpole.num_actions == 2
    assert cartpole.max_episode_steps == 500
    assert cartpole.reward_threshold == 475
    assert list(cartpole.observation_names) == [
        "Cart Position", "Cart Velocity", "Pole Angle", "Pole Angular Velocity"]
    # Friendly like Job: names as lists, .to_dict(), a readable repr, the message underneath.
    assert isinstance(cartpole, xrl.Env) and not cartpole.continuous
    assert cartpole.observation_names[1] == "Cart Velocity" and len(cartpole.action_names) == 2
    d = cartpole.to_dict()
    assert d["id"] == "CartPole-v1" and d["observation_names"][1] == "Cart Velocity"
    assert xrl.to_dict(cartpole) == d
    assert repr(cartpole) == "Env(id='CartPole-v1', 4 features, 2 actions)"
    assert envs["Pendulum-v1"].continuous and envs["Pendulum-v1"].reward_threshold is None


def test_train_result_is_typed_and_to_dict_has_python_values(client, teacher):
    assert teacher.state == "SUCCEEDED" and teacher.done and teacher.kind == "train"
    result = teacher.result
    assert isinstance(result, jobs_pb2.TrainResult)
    assert result.teacher == teacher.id and result.env_id == "CartPole-v1"
    assert result.timesteps >= TEACHER_STEPS and len(result.curve) > 0
    # The stored spec has the preset filled in (CartPole-v1: 8 environments, 20 epochs).
    assert teacher.spec.config.num_envs == 8 and teacher.spec.config.n_epochs == 20
    d = teacher.to_dict()
    assert d["id"] == teacher.id and d["state"] == "SUCCEEDED"
    assert d["response"]["train"]["timesteps"] == result.timesteps  # an int, not a string
    assert isinstance(d["response"]["train"]["curve"][0]["timesteps"], int)
    assert d["spec"]["train"]["config"]["activation"] == "tanh"


def test_config_overrides_reach_the_stored_spec(client):
    job = client.train("CartPole-v1", seed=3, timesteps=512,
                       config={"n_epochs": 2, "num_envs": 4, "batch_size": 64, "hidden": [8]})
    job.wait(timeout=60)
    assert job.spec.seed == 3
    assert job.spec.config.n_epochs == 2 and job.spec.config.num_envs == 4
    assert list(job.spec.config.hidden) == [8]


def test_unknown_config_key_is_invalid_argument_naming_it(client):
    with pytest.raises(xrl.InvalidArgument, match="n_epoch"):
        client.train("CartPole-v1", config={"n_epoch": 3})


def test_collect_distill_evaluate_chain(client, teacher, dataset, tree_job):
    data = dataset.result
    assert isinstance(data, jobs_pb2.DatasetResult)
    assert data.rows == DATASET_STEPS and sum(data.class_counts) == DATASET_STEPS
    assert dataset.spec.teacher == teacher.id and dataset.spec.env_id == "CartPole-v1"

    fit = tree_job.result
    assert fit.student == jobs_pb2.STUDENT_TREE and fit.method == jobs_pb2.METHOD_BC
    assert 1 <= fit.tree.depth <= 3 and fit.tree.n_leaves == sum(
        1 for n in fit.tree.nodes if n.feature == -1)
    assert 0.5 < fit.train_accuracy <= 1.0

    evaluation = client.evaluate(tree_job, episodes=5, seed=7).wait(timeout=60)
    result = evaluation.result
    assert result.episodes == 5 and len(result.returns) == 5 and len(result.lengths) == 5
    assert result.mean_return == pytest.approx(sum(result.returns) / 5)
    assert result.HasField("fidelity") and 0 <= result.fidelity <= 1
    assert evaluation.spec.teacher == teacher.id and evaluation.spec.seed == 7


def test_job_references_accept_ids(client, dataset):
    by_id = client.distill(dataset.id, student="logreg").wait(timeout=60)
    assert by_id.result.student == jobs_pb2.STUDENT_LOGREG
    assert by_id.result.WhichOneof("model_summary") == "logreg"
    assert client.job(by_id.id) == by_id


def test_dagger_distill_runs_its_rounds(client, dataset):
    job = client.distill(dataset, max_depth=2, method="dagger", iterations=2,
                         steps_per_iteration=500, dagger={"eval_episodes": 5}).wait(timeout=90)
    result = job.result
    assert result.method == jobs_pb2.METHOD_DAGGER
    assert [r.iteration for r in result.rounds] == [0, 1]
    assert job.spec.dagger.eval_episodes == 5 and job.spec.dagger.iterations == 2
    assert result.tree.depth <= 2


def test_viper_q_estimator_keyword_takes_lower_case_names(client, dataset):
    job = client.distill(dataset, max_depth=2, method="viper", iterations=1,
                         steps_per_iteration=200, q_estimator="rollout",
                         dagger={"eval_episodes": 2, "horizon": 5}).wait(timeout=120)
    assert job.spec.dagger.q_estimator == jobs_pb2.Q_ESTIMATOR_ROLLOUT
    assert job.result.method == jobs_pb2.METHOD_VIPER
    with pytest.raises(xrl.InvalidArgument, match="q_estimator"):
        client.distill(dataset, method="viper", q_estimator="monte-carlo")


def test_tune_keywords_reach_the_stored_spec(client, dataset):
    # exhaustive_grid=0 (off) is sent as set, not dropped for the server's default (8).
    job = client.distill(dataset, max_depth=2, method="tune", budget=5, search_episodes=2,
                         exhaustive_grid=0).wait(timeout=90)
    tune = job.spec.tune
    assert tune.budget == 5 and tune.search_episodes == 2
    assert tune.HasField("exhaustive_grid") and tune.exhaustive_grid == 0
    assert job.result.method == jobs_pb2.METHOD_TUNE
    assert job.result.tune.start == "imitation"  # CartPole-v1: the only start
    with pytest.raises(xrl.InvalidArgument, match="exhaustive_grid"):
        client.distill(dataset, max_depth=2, method="tune", exhaustive_grid=3)


def test_watch_yields_updates_and_ends_when_the_job_does(client):
    job = client.train("CartPole-v1", seed=1, timesteps=8192)
    snapshots = list(job.watch(progress=False, timeout=90))  # ends by itself, or times out
    assert snapshots, "WatchJob sent nothing"
    assert all(isinstance(s, xrl.Job) and s.id == job.id for s in snapshots)
    assert snapshots[-1].done and snapshots[-1].state == "SUCCEEDED"
    assert all(not s.done for s in snapshots[:-1])
    progress = [s.progress for s in snapshots]
    assert progress == sorted(progress) and progress[-1] == 1.0
    assert job.state == "SUCCEEDED"  # the handle follows the stream


def test_watch_draws_a_progress_bar_when_asked(client, capsys):
    import tqdm  # noqa: F401 - python3-tqdm is in scripts/bootstrap.sh (optional for users)
    job = client.train("CartPole-v1", seed=2, timesteps=2048)
    for _ in job.watch(progress=True, timeout=60):
        pass
    err = capsys.readouterr().err
    assert f"train {job.id}" in err and "100%" in err


def test_cancel_then_wait_raises_job_cancelled(client):
    job = client.train("CartPole-v1", seed=5, timesteps=50_000_000)
    job.cancel()
    with pytest.raises(xrl.JobCancelled) as caught:
        job.wait(timeout=30)
    assert caught.value.job.state == "CANCELLED"
    assert caught.value.code == grpc.StatusCode.CANCELLED
    assert isinstance(caught.value, xrl.JobFailed)


def test_wait_timeout_raises_deadline_exceeded(client):
    job = client.train("CartPole-v1", seed=6, timesteps=50_000_000)
    try:
        with pytest.raises(xrl.DeadlineExceeded, match=job.id):
            job.wait(timeout=0.3)
        assert not job.done
    finally:
        client.cancel(job)


def test_jobs_pages_transparently_and_filters(client, teacher, dataset, tree_job):
    everything = list(client.jobs(page_size=1000))
    paged = list(client.jobs(page_size=2))
    assert len(everything) >= 3
    assert [j.id for j in paged] == [j.id for j in everything]  # several pages, same order
    sequences = [j.message.sequence for j in everything]
    assert sequences == sorted(sequences)
    trains = list(client.jobs(kind="train", page_size=1))
    assert trains and all(j.kind == "train" for j in trains)
    assert teacher.id in {j.id for j in trains}
    succeeded = list(client.jobs(state="SUCCEEDED"))
    assert all(j.state == "SUCCEEDED" for j in succeeded)
    assert {dataset.id, tree_job.id} <= {j.id for j in succeeded}
    # The basic view leaves the result out; .result fetches it.
    listed = next(j for j in client.jobs(kind="collect") if j.id == dataset.id)
    assert not listed.message.HasField("response")
    assert listed.result.rows == DATASET_STEPS


def test_jobs_is_lazy(client):
    first_two = list(itertools.islice(client.jobs(page_size=1), 2))
    assert len(first_two) == 2


def test_delete_removes_the_job(client, dataset):
    job = client.distill(dataset, max_depth=1).wait(timeout=60)
    job.delete()
    with pytest.raises(xrl.NotFound):
        client.job(job)


def test_bad_input_raises_the_typed_exception_with_the_servers_message(client, teacher,
                                                                      dataset, tree_job):
    with pytest.raises(xrl.InvalidArgument,
                       match=r"collect\.steps = 0 is out of range: allowed 1\.\.10000000"):
        client.collect(teacher, steps=0)
    with pytest.raises(xrl.InvalidArgument, match="max_depth"):
        client.distill(tree_job.spec.dataset, max_depth=0)
    with pytest.raises(xrl.NotFound):
        client.job("j0123456789abcdef")
    with pytest.raises(xrl.InvalidArgument):
        client.job("not-a-job-id")
    with pytest.raises(xrl.InvalidArgument, match="Pendulum-v9"):
        client.train("Pendulum-v9")
    with pytest.raises(xrl.InvalidArgument) as caught:
        client.explain(tree_job, [0.0, 0.0])  # CartPole has 4 features
    assert caught.value.code == grpc.StatusCode.INVALID_ARGUMENT
    assert str(caught.value) == caught.value.message and caught.value.message
    with pytest.raises(xrl.InvalidArgument, match="is a train job; a distill job is needed"):
        client.rules(teacher)
    logreg = client.distill(dataset, student="logreg").wait(timeout=60)
    with pytest.raises(xrl.FailedPrecondition):  # rules of a student that is not a tree
        client.rules(logreg)
    with pytest.raises(xrl.InvalidArgument, match="student 'forest'"):
        client.distill(tree_job.spec.dataset, student="forest")
    with pytest.raises(TypeError):
        client.evaluate(42)


def test_unreachable_server_is_unavailable():
    with xrl.Client("127.0.0.1:1", timeout=5) as c:
        with pytest.raises(xrl.Unavailable, match="cannot reach xrld at 127.0.0.1:1"):
            c.envs()
