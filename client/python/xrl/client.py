"""xrl.Client: the calls of xrld's EnvironmentService, JobService and ArtifactService."""
import io
import os

import grpc

from xrl import _files, _messages, errors
from xrl.env import Env, Explanation
from xrl.job import Job
from xrl.tree import Tree
from xrl.v1 import (artifacts_pb2, artifacts_pb2_grpc, environment_pb2, environment_pb2_grpc,
                    jobs_pb2, jobs_pb2_grpc)

DEFAULT_TARGET = "127.0.0.1:50051"
# The environments of the paper, what xrlctl's `--env all` means.
PAPER_ENVS = ("CartPole-v1", "MountainCar-v0", "Acrobot-v1")
CONTINUOUS_ENVS = ("Pendulum-v1", "MountainCarContinuous-v0")
# xrlctl pipeline's environment sets ("all" keeps its meaning from before the continuous ones).
ENV_SETS = {"paper": PAPER_ENVS, "all": PAPER_ENVS, "continuous": CONTINUOUS_ENVS}
# The server refuses teacher models above 64 MiB (ArtifactService.ImportTeacher).
MAX_TEACHER_BYTES = 64 << 20
# The server refuses uploads above 256 MiB (ArtifactService.UploadDataset).
MAX_UPLOAD_BYTES = 256 << 20
# Downloads are abandoned past this size (xrlctl's limit).
MAX_DOWNLOAD_BYTES = 1 << 30
_CHUNK_BYTES = 1 << 20
# A PEM bundle of root certificates is a few hundred KiB at most.
_MAX_PEM_BYTES = 4 << 20

_STUDENTS = {"tree": jobs_pb2.STUDENT_TREE, "logreg": jobs_pb2.STUDENT_LOGREG,
             "oblique": jobs_pb2.STUDENT_OBLIQUE}
_METHODS = {"bc": jobs_pb2.METHOD_BC, "dagger": jobs_pb2.METHOD_DAGGER,
            "viper": jobs_pb2.METHOD_VIPER, "tune": jobs_pb2.METHOD_TUNE}
_VIEWS = {"basic": jobs_pb2.JOB_VIEW_BASIC, "full": jobs_pb2.JOB_VIEW_FULL}
_Q_ESTIMATORS = {"critic": jobs_pb2.Q_ESTIMATOR_CRITIC, "rollout": jobs_pb2.Q_ESTIMATOR_ROLLOUT}


def _choice(value, choices, enum, what):
    """An enum value from its short name ("dagger"), full name ("METHOD_DAGGER") or number."""
    if isinstance(value, int) and not isinstance(value, bool):
        if value in enum.values():
            return value
    elif isinstance(value, str):
        if value.lower() in choices:
            return choices[value.lower()]
        if value in enum.keys():
            return enum.Value(value)
    raise errors.InvalidArgument(f"{what} {value!r} is not one of {', '.join(choices)}")


def job_id(ref):
    """The id of a job reference: an xrl.Job or an id string."""
    if isinstance(ref, Job):
        return ref.id
    if isinstance(ref, str):
        return ref
    raise TypeError(f"a job reference is an xrl.Job or a job id, not {type(ref).__name__}")


def _read_text_file(path, limit, what):
    with open(path, "rb") as f:
        data = f.read(limit + 1)
    if len(data) > limit:
        raise errors.InvalidArgument(f"{what} {path!r} is larger than {limit} bytes")
    return data


class Client:
    """A connection to xrld.

    target: "HOST:PORT" (default $XRL_SERVER, else 127.0.0.1:50051). token / token_file: the
    bearer token of a server started with --auth-token-file (token_file default
    $XRL_TOKEN_FILE; its first line is the token). tls_ca: a PEM file of the certificate(s) to
    trust for a server started with --tls-cert (default $XRL_TLS_CA); plaintext without it.
    timeout: seconds allowed to each call (None: no deadline); watching and waiting take their
    own timeouts.

    Wherever a job is referred to, an xrl.Job or its id is accepted. Failed calls raise the
    xrl.Error subclass of their gRPC status (xrl.InvalidArgument, xrl.NotFound, ...), carrying
    the server's message. A Client may be shared by threads; close() it (or use `with`).
    """

    def __init__(self, target=None, token=None, token_file=None, tls_ca=None, timeout=None):
        self.target = target or os.environ.get("XRL_SERVER") or DEFAULT_TARGET
        if token is None:
            token_file = token_file or os.environ.get("XRL_TOKEN_FILE") or None
            if token_file:
                text = _read_text_file(token_file, 64 << 10, "token_file").decode("utf-8")
                token = text.split("\n", 1)[0].strip()
                if not token:
                    raise errors.InvalidArgument(f"token_file {token_file!r} is empty")
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        self.timeout = timeout
        options = [
            # Fail fast (UNAVAILABLE) when xrld is not running instead of retrying.
            ("grpc.enable_retries", 0),
            # A full-view job (a frontier pipeline's result) can pass gRPC's 4 MiB default.
            ("grpc.max_receive_message_length", 64 << 20),
        ]
        tls_ca = tls_ca or os.environ.get("XRL_TLS_CA") or None
        if tls_ca:
            pem = tls_ca if isinstance(tls_ca, bytes) else _read_text_file(
                tls_ca, _MAX_PEM_BYTES, "tls_ca")
            credentials = grpc.ssl_channel_credentials(root_certificates=pem)
            self._channel = grpc.secure_channel(self.target, credentials, options)
        else:
            self._channel = grpc.insecure_channel(self.target, options)
        self._env = environment_pb2_grpc.EnvironmentServiceStub(self._channel)
        self._jobs = jobs_pb2_grpc.JobServiceStub(self._channel)
        self._artifacts = artifacts_pb2_grpc.ArtifactServiceStub(self._channel)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return f"Client(target={self.target!r})"

    # -- plumbing ------------------------------------------------------------------------------
    def _call(self, rpc, request, timeout=None):
        try:
            return rpc(request, timeout=timeout or self.timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise errors.from_rpc_error(e, self.target) from None

    def _submit(self, **spec):
        request = jobs_pb2.SubmitJobRequest(spec=jobs_pb2.JobSpec(**spec))
        return Job(self, self._call(self._jobs.SubmitJob, request))

    def _get_job_message(self, id_, view="full"):
        request = jobs_pb2.GetJobRequest(id=id_, view=_choice(view, _VIEWS, jobs_pb2.JobView,
                                                              "view"))
        return self._call(self._jobs.GetJob, request)

    def _cancel_job_message(self, id_):
        return self._call(self._jobs.CancelJob, jobs_pb2.CancelJobRequest(id=id_))

    def _watch_call(self, id_, timeout):
        """The WatchJob stream (a grpc call: iterate it, cancel() it)."""
        return self._jobs.WatchJob(jobs_pb2.WatchJobRequest(id=id_), timeout=timeout,
                                   metadata=self._metadata)

    # -- environments --------------------------------------------------------------------------
    def envs(self):
        """Every registered environment as an xrl.Env (id, observation_names, action_names,
        num_actions, continuous, max_episode_steps, reward_threshold; `.to_dict()`; the
        xrl.v1.EnvironmentSpec under `.message`)."""
        response = self._call(self._env.ListEnvironments, environment_pb2.ListEnvironmentsRequest())
        return [Env(e) for e in response.environments]

    def add_env(self, env_id, target, ppo_preset=""):
        """Registers an environment served at target ("HOST:PORT", e.g. xrl.serve_env(...).address;
        xrld must allow it with --allow-env-target) under env_id; returns its EnvironmentSpec.
        ppo_preset: a built-in id whose PPO preset training starts from."""
        request = environment_pb2.AddEnvRequest(env_id=env_id, target=target,
                                                ppo_preset=ppo_preset)
        return self._call(self._env.AddEnv, request).environment

    def remove_env(self, env_id):
        """Unregisters an environment added by add_env."""
        self._call(self._env.RemoveEnv, environment_pb2.RemoveEnvRequest(env_id=env_id))

    # -- jobs ----------------------------------------------------------------------------------
    def train(self, env_id, seed=0, timesteps=None, config=None):
        """Submits a PPO teacher's training. timesteps None: the preset's (CartPole-v1 100k,
        the others 1M). config: PpoOverrides fields as a dict ({"n_epochs": 10}) or message."""
        spec = jobs_pb2.TrainSpec(env_id=env_id, seed=seed)
        if timesteps is not None:
            spec.timesteps = timesteps
        spec.config.CopyFrom(_messages.from_value(config, jobs_pb2.PpoOverrides, "train config"))
        return self._submit(train=spec)

    def collect(self, teacher, steps=None, seed=None):
        """Submits the recording of a dataset by a trained teacher (a train job). steps None:
        the server's default (10000); seed None: the server's (20000)."""
        spec = jobs_pb2.CollectSpec(teacher=job_id(teacher))
        if steps is not None:
            spec.steps = steps
        if seed is not None:
            spec.seed = seed
        return self._submit(collect=spec)

    def distill(self, dataset, student="tree", max_depth=None, method="bc", *, iterations=None,
                steps_per_iteration=None, q_estimator=None, budget=None, search_episodes=None,
                exhaustive_grid=None, tree=None, logreg=None, dagger=None, tune=None,
                max_split_features=None, oblique=None):
        """Submits the fitting of a student to a dataset (a collect or upload job).

        student: "tree", "oblique" (splits on weighted sums of at most max_split_features
        features, None: the server's default, 2) or "logreg". method: "bc", "dagger", "viper" (collect datasets only) or
        "tune" (trees). max_depth: the tree's (None: the server's default, 3). iterations and
        steps_per_iteration: DAgger/VIPER rounds; q_estimator: VIPER's action values, "critic"
        (the server's default) or "rollout" (teachers without a critic, e.g. imported ones, need
        it; the proto names "Q_ESTIMATOR_ROLLOUT" also work); budget, search_episodes and
        exhaustive_grid (thresholds per feature of the exhaustive depth-2 search whose best tree
        is a second start of depth-2 MountainCar-v0 tunes: 0 turns it off, else 4..64; the
        server checks it): tuning. tree, logreg, dagger, tune, oblique: the full option messages
        (TreeOptions, ..., ObliqueOptions) as dicts or messages; the keyword arguments above
        override them (max_depth sets oblique's for student "oblique").
        """
        student_value = _choice(student, _STUDENTS, jobs_pb2.Student, "student")
        method_value = _choice(method, _METHODS, jobs_pb2.Method, "method")
        spec = jobs_pb2.DistillSpec(dataset=job_id(dataset), student=student_value,
                                    method=method_value)
        tree_options = _messages.from_value(tree, jobs_pb2.TreeOptions, "distill tree")
        oblique_options = _messages.from_value(oblique, jobs_pb2.ObliqueOptions, "distill oblique")
        if max_depth is not None:
            if student_value == jobs_pb2.STUDENT_OBLIQUE:
                oblique_options.max_depth = max_depth
            else:
                tree_options.max_depth = max_depth
        if max_split_features is not None:
            oblique_options.max_split_features = max_split_features
        dagger_options = _messages.from_value(dagger, jobs_pb2.DaggerOptions, "distill dagger")
        if iterations is not None:
            dagger_options.iterations = iterations
        if steps_per_iteration is not None:
            dagger_options.steps_per_iteration = steps_per_iteration
        if q_estimator is not None:
            dagger_options.q_estimator = _choice(q_estimator, _Q_ESTIMATORS, jobs_pb2.QEstimator,
                                                 "q_estimator")
        tune_options = _messages.from_value(tune, jobs_pb2.TuneOptions, "distill tune")
        if budget is not None:
            tune_options.budget = budget
        if search_episodes is not None:
            tune_options.search_episodes = search_episodes
        if exhaustive_grid is not None:
            tune_options.exhaustive_grid = exhaustive_grid
        # Only the options given are sent: the server refuses, e.g., tree options of a logreg.
        for name, options, given in (("tree", tree_options, tree is not None),
                                     ("oblique", oblique_options, oblique is not None),
                                     ("dagger", dagger_options, dagger is not None),
                                     ("tune", tune_options, tune is not None)):
            if given or options.ListFields():
                getattr(spec, name).CopyFrom(options)
        if logreg is not None:
            spec.logreg.CopyFrom(_messages.from_value(logreg, jobs_pb2.LogRegOptions,
                                                      "distill logreg"))
        return self._submit(distill=spec)

    def evaluate(self, policy, episodes=None, seed=None):
        """Submits the evaluation of a teacher or student (a train or distill job) over whole
        episodes. episodes None: the server's default (100); seed None: the server's (10000)."""
        spec = jobs_pb2.EvaluateSpec(policy=job_id(policy))
        if episodes is not None:
            spec.episodes = episodes
        if seed is not None:
            spec.seed = seed
        return self._submit(evaluate=spec)

    def pipeline(self, envs=None, seed=0, timesteps=None, steps=None, episodes=None,
                 depths=None, methods=None, logreg=None, command=None, tune=None,
                 q_estimator=None, teachers=None):
        """Submits the paper's whole experiment (xrlctl pipeline): per environment a teacher,
        its dataset, trees of each depth (default 1-4) by each method (default bc) and a
        logistic regression (logreg=False: none), all evaluated; then the report.
        envs: an id, a set ("paper" or "all": the paper's three; "continuous": Pendulum-v1 and
        MountainCarContinuous-v0) or a sequence of them. tune: the tune children's options
        (TuneOptions as a dict or message; only with the "tune" method). q_estimator: the viper
        children's, "critic" or "rollout" (only with the "viper" method). teachers: import
        (import_teacher) or train jobs, or their ids, used instead of training a teacher for
        their environments (each must be in envs). envs=None: the teachers' environments, or
        without teachers the paper's three. None arguments take the server's defaults."""
        if envs is None:
            env_ids = [] if teachers else list(PAPER_ENVS)
        else:
            env_ids = [envs] if isinstance(envs, str) else list(envs)
        env_ids = [e for env in env_ids for e in ENV_SETS.get(env, (env,))]
        spec = jobs_pb2.PipelineSpec(env_ids=env_ids, seed=seed)
        spec.teachers.extend(job_id(t) for t in (teachers or ()))
        for name, value in (("timesteps", timesteps), ("steps", steps), ("episodes", episodes),
                            ("logreg", logreg), ("command", command)):
            if value is not None:
                setattr(spec, name, value)
        spec.depths.extend(depths or ())
        spec.methods.extend(_choice(m, _METHODS, jobs_pb2.Method, "method")
                            for m in (methods or ()))
        if tune is not None:
            spec.tune.CopyFrom(_messages.from_value(tune, jobs_pb2.TuneOptions, "pipeline tune"))
        if q_estimator is not None:
            spec.q_estimator = _choice(q_estimator, _Q_ESTIMATORS, jobs_pb2.QEstimator,
                                       "q_estimator")
        return self._submit(pipeline=spec)

    def job(self, job, view="full"):
        """The job now (GetJob); view "full" (default) or "basic"."""
        return Job(self, self._get_job_message(job_id(job), view))

    def jobs(self, kind=None, state=None, parent=None, view="basic", page_size=None):
        """Iterates over the jobs in submission order, filtered (kind "train", ...; state
        "RUNNING", ...; parent: a pipeline), following every page of ListJobs."""
        request = jobs_pb2.ListJobsRequest(kind=kind or "",
                                           view=_choice(view, _VIEWS, jobs_pb2.JobView, "view"))
        if state is not None:
            states = {name: jobs_pb2.JobState.Value(name) for name in jobs_pb2.JobState.keys()
                      if name != "JOB_STATE_UNSPECIFIED"}
            request.state = _choice(state, {k.lower(): v for k, v in states.items()},
                                    jobs_pb2.JobState, "state")
        if parent is not None:
            request.parent = job_id(parent)
        if page_size is not None:
            request.page_size = page_size
        while True:
            response = self._call(self._jobs.ListJobs, request)
            for message in response.jobs:
                yield Job(self, message)
            if not response.next_page_token:
                return
            request.page_token = response.next_page_token

    def cancel(self, job):
        """CancelJob (best effort); the Job as the server answered."""
        return Job(self, self._cancel_job_message(job_id(job)))

    def delete(self, job):
        """Removes a finished job and its artifact."""
        self._call(self._jobs.DeleteJob, jobs_pb2.DeleteJobRequest(id=job_id(job)))

    # -- artifacts -----------------------------------------------------------------------------
    def upload_dataset(self, data, env_id):
        """Uploads a dataset as an "upload" job (already SUCCEEDED) that distill accepts.

        data: a CSV file's path (obs_0..obs_{k-1},action[,episode][,value][,prob_*]) or a pandas
        DataFrame with those columns (written with every float in round-trip form, so float32
        observations arrive bit for bit)."""
        if hasattr(data, "to_csv") and hasattr(data, "columns"):
            frame = data.copy()
            for column in frame.columns:
                if frame[column].dtype.kind == "f":
                    frame[column] = frame[column].astype("float64")
            buffer = io.StringIO()
            frame.to_csv(buffer, index=False, lineterminator="\n")
            source = io.BytesIO(buffer.getvalue().encode("utf-8"))
            size = source.getbuffer().nbytes
        else:
            path = os.fspath(data)
            size = os.path.getsize(path)
            source = open(path, "rb")  # noqa: SIM115 - closed below
        try:
            if size > MAX_UPLOAD_BYTES:
                raise errors.ResourceExhausted(
                    f"dataset of {size} bytes is above the server's limit of {MAX_UPLOAD_BYTES}")

            def chunks():
                yield artifacts_pb2.UploadDatasetChunk(env_id=env_id,
                                                       data=source.read(_CHUNK_BYTES))
                while True:
                    block = source.read(_CHUNK_BYTES)
                    if not block:
                        return
                    yield artifacts_pb2.UploadDatasetChunk(data=block)

            return Job(self, self._call(self._artifacts.UploadDataset, chunks()))
        finally:
            source.close()

    def import_teacher(self, model, env_id, output=None, output_kind="auto", obs_norm=None):
        """Imports an ONNX policy as a teacher (xrlctl teachers import): an "import" job, already
        SUCCEEDED, that collect, distill and evaluate accept like a trained teacher.

        model: the .onnx file's path or its bytes (xrl.export.export_policy writes one from a
        PyTorch module). output: the graph output that decides the action (None: the first).
        output_kind: "auto", "logits", "probabilities" or "action". obs_norm: the VecNormalize
        statistics the policy was trained behind, anything xrl.export.vec_normalize_stats
        reads (a VecNormalize, its obs_rms, a dict, a pickle path), or None."""
        if isinstance(model, (bytes, bytearray)):
            data = bytes(model)
        else:
            with open(os.fspath(model), "rb") as f:
                data = f.read(MAX_TEACHER_BYTES + 1)
        if len(data) > MAX_TEACHER_BYTES:
            raise errors.ResourceExhausted(
                f"the model is above the server's limit of {MAX_TEACHER_BYTES} bytes")
        header = artifacts_pb2.ImportTeacherChunk(env_id=env_id, output=output or "",
                                                  output_kind=output_kind or "auto")
        if obs_norm is not None:
            from xrl.export import vec_normalize_stats

            stats = vec_normalize_stats(obs_norm)
            header.obs_norm.mean.extend(stats["mean"])
            header.obs_norm.var.extend(stats["var"])
            header.obs_norm.clip_obs = stats["clip_obs"]
            header.obs_norm.epsilon = stats["epsilon"]

        def chunks():
            header.data = data[:_CHUNK_BYTES]
            yield header
            for begin in range(_CHUNK_BYTES, len(data), _CHUNK_BYTES):
                yield artifacts_pb2.ImportTeacherChunk(data=data[begin:begin + _CHUNK_BYTES])

        return Job(self, self._call(self._artifacts.ImportTeacher, chunks()))

    def rules(self, student, format="json"):  # noqa: A002 - the API's name
        """A distilled tree's rules: format "json" gives an xrl.Tree (the nested dict, with
        .predict(obs)); "text" (export_text style) and "dot" (Graphviz) give the str; a format
        the server answers in binary (its `data` field, e.g. an ONNX model) gives the bytes."""
        request = artifacts_pb2.GetRulesRequest(id=job_id(student), format=format)
        response = self._call(self._artifacts.GetRules, request)
        if response.format == "json":
            return Tree.from_json(response.content)
        if "data" in response.DESCRIPTOR.fields_by_name and response.data:
            return response.data
        return response.content

    def explain(self, policy, obs):
        """Why a teacher or student chooses its action for one observation (float32 values in
        the environment's units): an xrl.Explanation (action, action_name, model, path,
        features; every field of the xrl.v1.Explanation under `.message` reads through:
        probabilities, the tree's path, the logistic regression's contributions, the teacher's
        sensitivities, counterfactuals). `.to_dict()` (or xrl.to_dict) turns it into a dict;
        print() shows it readably."""
        request = artifacts_pb2.ExplainRequest(id=job_id(policy),
                                               observation=[float(v) for v in obs])
        return Explanation(self._call(self._artifacts.Explain, request).explanation)

    def regions(self, student, where="", action=None):
        """The tree's leaves (boxes) meeting a query box ("Pole Angle>0.1,Pole Angular
        Velocity<=0"), and with `action` whether the tree ever chooses it there: an
        xrl.v1.QueryRegionsResponse."""
        request = artifacts_pb2.QueryRegionsRequest(id=job_id(student), where=where)
        if action is not None:
            request.action = action
        return self._call(self._artifacts.QueryRegions, request)

    def download(self, job, path=None, overwrite=False):
        """A job's artifact file (JSON: model, dataset or report bundle): its bytes, or with
        `path` written there (an existing file only replaced when `overwrite`); returns path."""
        content = self._download_bytes(job_id(job))
        if path is None:
            return content
        _files.write_file(path, content, overwrite=overwrite)
        return os.fspath(path)

    def _download_bytes(self, id_, max_bytes=MAX_DOWNLOAD_BYTES):
        call = self._artifacts.DownloadArtifact(artifacts_pb2.DownloadArtifactRequest(id=id_),
                                                timeout=self.timeout, metadata=self._metadata)
        parts, size, total = [], 0, None
        try:
            for chunk in call:
                if total is None:
                    total = chunk.total_size
                size += len(chunk.data)
                if total > max_bytes or size > max_bytes:
                    raise errors.ResourceExhausted(
                        f"artifact {id_} is larger than {max_bytes} bytes")
                parts.append(chunk.data)
        except grpc.RpcError as e:
            raise errors.from_rpc_error(e, self.target) from None
        finally:
            call.cancel()
        if total is not None and size != total:
            raise errors.DataLoss(f"download of {id_} ended early ({size} of {total} bytes)")
        return b"".join(parts)

    def report(self, pipeline, out_dir, overwrite=False):
        """Downloads a SUCCEEDED pipeline's report bundle into out_dir (created) and returns the
        paths written, index.html first. The bundle's names are checked as xrlctl checks them:
        no path leaves out_dir, no symlink inside it is followed, nothing is written unless all
        pass, existing files are replaced only when `overwrite`."""
        job = pipeline if isinstance(pipeline, Job) else self.job(pipeline)
        if job.kind != "pipeline":
            raise errors.FailedPrecondition(
                f"job {job.id} is a {job.kind} job, not a pipeline: it has no report bundle")
        if job.state != "SUCCEEDED" or not job.message.HasField("response"):
            job = self.job(job.id)
        if job.state != "SUCCEEDED":
            raise errors.FailedPrecondition(
                f"pipeline {job.id} is {job.state}: it has no report bundle")
        written = _files.write_bundle(self._download_bytes(job.id), out_dir, overwrite=overwrite)
        listed = set(job.result.files)
        if listed != set(written):
            raise errors.DataLoss(
                f"the report bundle's {len(written)} files differ from the {len(listed)} the "
                f"pipeline's result lists (written to {os.fspath(out_dir)} all the same)")
        return [os.path.join(os.fspath(out_dir), p) for p in written]
