"""Artifacts through xrl.Client: uploads, rules as a tree that predicts, explanations, downloads."""
import json
import os

import numpy as np
import pandas as pd
import pytest

import xrl
from xrl.v1 import jobs_pb2, models_pb2

CARTPOLE_FEATURES = ["Cart Position", "Cart Velocity", "Pole Angle", "Pole Angular Velocity"]


def _dataset_rows(client, job):
    """The observations (float32, rows x features) and actions of a dataset job's artifact."""
    d = json.loads(client.download(job))
    assert d["format"] == "xrl.dataset"
    obs = np.array(d["obs"], dtype=np.float64).astype(np.float32).reshape(-1, d["obs_dim"])
    return obs, np.array(d["actions"]), d


def test_dataframe_upload_of_20000_rows_round_trips(client):
    rng = np.random.default_rng(13)
    n = 20_000
    obs = (rng.standard_normal((n, 4)) * [1.0, 2.0, 0.1, 1.5]).astype(np.float32)
    frame = pd.DataFrame(obs, columns=[f"obs_{j}" for j in range(4)])
    frame["action"] = rng.integers(0, 2, n)
    frame["episode"] = np.arange(n) // 200

    job = client.upload_dataset(frame, "CartPole-v1")
    assert job.kind == "upload" and job.state == "SUCCEEDED"
    result = job.result
    assert result.rows == n and result.episodes == n // 200
    assert list(result.class_counts) == list(np.bincount(frame["action"], minlength=2))
    assert job.spec.env_id == "CartPole-v1" and job.spec.bytes > 0

    got_obs, got_actions, d = _dataset_rows(client, job)
    assert got_obs.dtype == np.float32
    assert np.array_equal(got_obs.view(np.uint32), obs.view(np.uint32))  # bit for bit
    assert np.array_equal(got_actions, frame["action"].to_numpy())
    assert d["episode_ids"] == frame["episode"].tolist()

    # An uploaded dataset is a distill job's dataset.
    fit = client.distill(job, max_depth=2).wait(timeout=60)
    assert fit.result.tree.depth <= 2
    assert fit.spec.teacher == ""  # an upload has no teacher


def test_csv_file_upload_and_the_servers_line_and_column_errors(client, tmp_path):
    good = tmp_path / "good.csv"
    good.write_text("obs_0,obs_1,action\n-0.5,0.01,2\n-0.4,-0.02,0\n")
    job = client.upload_dataset(good, "MountainCar-v0")
    assert job.result.rows == 2 and list(job.result.class_counts) == [1, 0, 1]

    bad = tmp_path / "bad.csv"
    bad.write_text("obs_0,obs_1,action\n-0.5,0.01,2\n-0.4,oops,0\n")
    with pytest.raises(xrl.InvalidArgument, match="CSV line 3, column 2: 'oops' is not a number"):
        client.upload_dataset(str(bad), "MountainCar-v0")
    with pytest.raises(xrl.InvalidArgument, match="action 7 is not one of 0..2"):
        client.upload_dataset(pd.DataFrame({"obs_0": [0.0], "obs_1": [0.0], "action": [7]}),
                              "MountainCar-v0")


def test_rules_json_is_a_nested_dict_with_names(client, tree_job):
    tree = client.rules(tree_job)
    assert isinstance(tree, xrl.Tree) and isinstance(tree, dict)
    assert tree["format"] == "xrl.tree_rules" and tree.env_id == "CartPole-v1"
    assert tree.feature_names == CARTPOLE_FEATURES
    assert tree.action_names == ["Push cart to the left", "Push cart to the right"]
    typed = tree_job.result.tree
    assert tree["depth"] == typed.depth and tree["leaves"] == typed.n_leaves
    nodes = list(tree.nodes())
    assert len(nodes) == len(typed.nodes)
    for node in nodes:  # the same tree as DistillResult.tree, names included
        flat = typed.nodes[node["nodeid"]]
        if "leaf" in node:
            assert flat.feature == -1 and node["leaf"] == flat.action
            assert node["action_name"] == flat.action_name
        else:
            assert node["split"] == flat.feature_name == CARTPOLE_FEATURES[node["split_index"]]
            assert node["split_condition"] == flat.threshold
            assert [c["nodeid"] for c in node["children"]] == [flat.left, flat.right]


def test_rules_text_and_dot(client, tree_job):
    text = client.rules(tree_job, format="text")
    assert isinstance(text, str) and "|--- " in text
    dot = client.rules(tree_job, format="dot")
    assert dot.lstrip().startswith("digraph")
    with pytest.raises(xrl.InvalidArgument):
        client.rules(tree_job, format="yaml")


def _boundary_observations(tree, rows, rng, per_node):
    """Rows with one feature moved to the float32 values around a split's threshold."""
    out = []
    for node in tree.nodes():
        if "leaf" in node:
            continue
        t = np.float32(node["split_condition"])
        for value in (np.nextafter(t, np.float32(-np.inf)), t, np.nextafter(t, np.float32(np.inf))):
            for row in rows[rng.integers(0, len(rows), per_node)]:
                x = row.copy()
                x[node["split_index"]] = value
                out.append(x)
    return out


def test_tree_predict_equals_explain_on_1000_observations(client, tree_job, dataset):
    tree = client.rules(tree_job)
    rows, _, _ = _dataset_rows(client, dataset)
    rng = np.random.default_rng(1)
    observations = _boundary_observations(tree, rows, rng, per_node=10)
    observations += list(rows[rng.integers(0, len(rows), 400)])
    spread = rows.std(axis=0) * 3
    while len(observations) < 1000:
        observations.append((rng.uniform(-1, 1, 4) * spread).astype(np.float32))
    assert len(observations) == 1000
    predicted = tree.predict(np.array(observations))
    assert len(predicted) == 1000 and set(predicted) <= {0, 1}
    for x, action in zip(observations, predicted):
        explanation = client.explain(tree_job, x)
        assert explanation.action == action, f"obs {x.tolist()}"
        assert explanation.tree.leaf_node == tree.leaf(x)["nodeid"]
    # Both actions occur: the comparison is not a constant's.
    assert len(set(predicted)) == 2
    assert tree.predict(observations[0]) == predicted[0]
    assert tree.predict_name(observations[0]) == tree.action_names[predicted[0]]


def test_tree_predict_refuses_what_explain_refuses(client, tree_job):
    tree = client.rules(tree_job)
    with pytest.raises(xrl.InvalidArgument, match="4"):
        tree.predict([0.0, 0.0])
    with pytest.raises(xrl.InvalidArgument):
        tree.predict([0.0, float("nan"), 0.0, 0.0])
    with pytest.raises(xrl.InvalidArgument):
        client.explain(tree_job, [0.0, float("nan"), 0.0, 0.0])


def test_explain_teacher_and_logreg(client, teacher, dataset):
    obs = [0.01, -0.02, 0.03, 0.2]
    e = client.explain(teacher, obs)
    assert isinstance(e, xrl.Explanation) and isinstance(e.message, models_pb2.Explanation)
    assert e.model == "teacher" and e.action_name in ("Push cart to the left", "Push cart to the right")
    assert list(e.features) == CARTPOLE_FEATURES and e.path == []
    assert e.to_dict()["action_name"] == e.action_name and "action" in repr(e)
    assert e.WhichOneof("model") == "teacher" and len(e.teacher.sensitivity) == 4
    assert sum(e.probabilities) == pytest.approx(1.0)
    assert [f.name for f in e.observation] == CARTPOLE_FEATURES
    assert e.observation[0].value == pytest.approx(0.01, rel=1e-6)  # float32 of 0.01

    logreg = client.distill(dataset, student="logreg").wait(timeout=60)
    e = client.explain(logreg, obs)
    assert e.WhichOneof("model") == "logreg"
    d = xrl.to_dict(e)
    assert d["action_name"] == e.action_name and "logreg" in d and "tree" not in d
    assert d == e.to_dict()


def test_explain_of_a_tree_reads_as_its_path(client, tree_job):
    e = client.explain(tree_job, [0.01, -0.02, 0.03, 0.2])
    assert e.model == "tree" and e.path and all(isinstance(step, str) for step in e.path)
    assert e.path == [step.text for step in e.message.tree.path]
    text = str(e)
    assert text.startswith(f"action {e.action}: {e.action_name}") and e.path[0] in text


def test_regions(client, tree_job):
    everything = client.regions(tree_job)
    assert len(everything.regions) == tree_job.result.tree.n_leaves
    assert sum(r.share_in_leaf for r in everything.regions) == pytest.approx(1.0)
    answer = client.regions(tree_job, where="Pole Angle>0.1", action=1)
    assert answer.HasField("chooses_action")
    with pytest.raises(xrl.InvalidArgument, match="Pole Angel"):
        client.regions(tree_job, where="Pole Angel>0.1")


def test_download_writes_a_file_and_never_overwrites_unasked(client, tree_job, tmp_path):
    content = client.download(tree_job)
    assert isinstance(content, bytes) and json.loads(content)
    path = tmp_path / "tree.json"
    assert client.download(tree_job, path) == str(path)
    assert path.read_bytes() == content
    path.write_bytes(b"mine")
    with pytest.raises(xrl.FailedPrecondition, match="overwrite=True"):
        client.download(tree_job, path)
    assert path.read_bytes() == b"mine"
    client.download(tree_job, path, overwrite=True)
    assert path.read_bytes() == content
    # A symlink at the destination is neither followed nor replaced unasked.
    victim = tmp_path / "victim"
    victim.write_bytes(b"keep")
    link = tmp_path / "link.json"
    os.symlink(victim, link)
    with pytest.raises(xrl.FailedPrecondition):
        client.download(tree_job, link)
    client.download(tree_job, link, overwrite=True)
    assert victim.read_bytes() == b"keep" and not link.is_symlink()
    assert not list(tmp_path.glob("*.part.*"))
    with pytest.raises(xrl.NotFound):
        client.download("j0123456789abcdef")


def test_distill_result_tree_is_the_typed_model(tree_job):
    assert isinstance(tree_job.result.tree, models_pb2.TreeModel)
    assert tree_job.result.student == jobs_pb2.STUDENT_TREE
