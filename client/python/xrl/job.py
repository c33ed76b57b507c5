"""xrl.Job: a handle on one job of xrld (train, collect, distill, evaluate, pipeline, upload)."""
import sys
import time

import grpc

from xrl import _messages, errors
from xrl.v1 import jobs_pb2

FINAL_STATES = ("SUCCEEDED", "FAILED", "CANCELLED")


def state_name(number):
    """"QUEUED", "RUNNING", ... of a JobState value."""
    return jobs_pb2.JobState.Name(number)


class Job:
    """A job as the client last saw it, with the calls that act on it.

    The typed message is `.message` (xrl.v1.Job). Reads (`.state`, `.progress`, ...) are of that
    snapshot; `.refresh()`, `.wait()` and `.watch()` update it. A Job is not thread-safe.
    """

    def __init__(self, client, message):
        self._client = client
        self.message = message

    # -- the snapshot --------------------------------------------------------------------------
    @property
    def id(self):
        return self.message.id

    @property
    def kind(self):
        """train, collect, distill, evaluate, pipeline or upload."""
        return self.message.kind

    @property
    def state(self):
        """QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED."""
        return state_name(self.message.state)

    @property
    def done(self):
        return self.message.done

    @property
    def progress(self):
        """Fraction done, 0..1."""
        return self.message.progress

    @property
    def parent(self):
        """The id of the pipeline that submitted this job, or None."""
        return self.message.parent or None

    @property
    def spec(self):
        """The kind's spec as the server stored it (every default filled in), e.g. a TrainSpec."""
        case = self.message.spec.WhichOneof("kind")
        return getattr(self.message.spec, case) if case else None

    @property
    def metrics(self):
        """The kind's progress figures (TrainMetrics, DistillMetrics, PipelineMetrics) or None.
        Only in full-view snapshots (get, wait, watch)."""
        case = self.message.metrics.WhichOneof("kind")
        return getattr(self.message.metrics, case) if case else None

    @property
    def error(self):
        """The server's JobError (code, message) of a FAILED or CANCELLED job, else None."""
        return self.message.error if self.message.HasField("error") else None

    @property
    def result(self):
        """The kind's typed result (TrainResult, DatasetResult, DistillResult, EvaluateResult,
        PipelineResult) once SUCCEEDED, else None. Fetches the full view if this snapshot is a
        basic one (from client.jobs())."""
        if self.message.state != jobs_pb2.SUCCEEDED:
            return None
        if not self.message.HasField("response"):
            self.refresh()
        case = self.message.response.WhichOneof("kind")
        return getattr(self.message.response, case) if case else None

    def to_dict(self):
        """The job as a dict of Python values (proto field names, enums by name; see
        xrl.to_dict), the result under ["response"][kind]."""
        return _messages.to_dict(self.message)

    def __repr__(self):
        return f"Job(id={self.id!r}, kind={self.kind!r}, state={self.state!r})"

    def __eq__(self, other):
        return isinstance(other, Job) and other.id == self.id

    def __hash__(self):
        return hash(self.id)

    # -- calls ---------------------------------------------------------------------------------
    def refresh(self, view="full"):
        """Reads the job again (GetJob); returns self."""
        self.message = self._client._get_job_message(self.id, view)
        return self

    def cancel(self):
        """Asks the server to cancel (best effort: a running job ends within about a second);
        returns self with the server's answer (it may still be RUNNING)."""
        self.message = self._client._cancel_job_message(self.id)
        return self

    def delete(self):
        """Removes the finished job and its artifact (FailedPrecondition while another job uses
        it)."""
        self._client.delete(self.id)

    def children(self, **filters):
        """A pipeline's child jobs (client.jobs(parent=self))."""
        return self._client.jobs(parent=self.id, **filters)

    def watch(self, progress=None, timeout=None):
        """Yields a Job snapshot now and whenever the job changes, until it is done (the last one
        is the finished job). Each update also becomes this Job's snapshot.

        progress: draw a tqdm progress bar (tqdm installed): True, False, or None = only in a
        notebook or on a terminal. timeout: seconds for the whole watch (DeadlineExceeded
        past it); None waits as long as the job runs. Leaving the loop early ends the stream.
        """
        bar = _ProgressBar(self) if _want_bar(progress) else None
        call = self._client._watch_call(self.id, timeout)
        try:
            for message in call:
                self.message = message
                if bar is not None:
                    bar.update(self)
                yield Job(self._client, message)
        except grpc.RpcError as e:
            if e.code() == grpc.StatusCode.DEADLINE_EXCEEDED:
                raise errors.DeadlineExceeded(
                    f"job {self.id} is still {self.state} after {timeout} s") from None
            raise errors.from_rpc_error(e, self._client.target) from None
        finally:
            call.cancel()
            if bar is not None:
                bar.close()

    def wait(self, timeout=None, progress=False):
        """Blocks until the job is done; returns self if it SUCCEEDED, else raises
        xrl.JobFailed (xrl.JobCancelled) with the server's error. timeout: seconds
        (xrl.DeadlineExceeded past it); progress as for watch()."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while not self.message.done:
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                raise errors.DeadlineExceeded(
                    f"job {self.id} is still {self.state} after {timeout} s")
            # The stream ends with the finished job, or early when the server shuts down (the
            # next watch then raises Unavailable).
            for _ in self.watch(progress=progress, timeout=remaining):
                pass
        if self.message.WhichOneof("result") is None:
            self.refresh()  # a basic-view snapshot of a finished job: fetch its outcome
        if self.message.state == jobs_pb2.SUCCEEDED:
            return self
        error = self.error
        code = errors.status_code(error.code) if error is not None else grpc.StatusCode.UNKNOWN
        text = error.message if error is not None else "no error recorded"
        cls = errors.JobCancelled if self.message.state == jobs_pb2.CANCELLED else errors.JobFailed
        raise cls(self, code, text)


def _in_notebook():
    shell = sys.modules.get("IPython")
    if shell is None or "ipykernel" not in sys.modules:
        return False
    try:
        return shell.get_ipython().__class__.__name__ == "ZMQInteractiveShell"
    except Exception:  # noqa: BLE001 - any IPython oddity means "not a notebook"
        return False


def _tqdm_class():
    try:
        import tqdm  # noqa: F401
    except ImportError:
        return None
    if _in_notebook():
        try:
            from tqdm.notebook import IProgress
            from tqdm.notebook import tqdm as notebook_tqdm
            if IProgress is not None:  # None without ipywidgets: the text bar then
                return notebook_tqdm
        except ImportError:
            pass
    from tqdm.std import tqdm as text_tqdm
    return text_tqdm


def _want_bar(progress):
    if progress is False or _tqdm_class() is None:
        return False
    if progress:
        return True
    return _in_notebook() or sys.stderr.isatty()


class _ProgressBar:
    """A tqdm bar of a job's progress in percent, its state and kind's figures as postfix."""

    def __init__(self, job):
        cls = _tqdm_class()
        self._bar = cls(total=100, desc=f"{job.kind} {job.id}", unit="%", file=sys.stderr,
                        bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed} {postfix}")
        self._shown = 0

    def update(self, job):
        now = int(round(100 * min(max(job.progress, 0.0), 1.0)))
        if now > self._shown:
            self._bar.update(now - self._shown)
            self._shown = now
        postfix = {"state": job.state}
        metrics = job.metrics
        if job.kind == "train" and metrics is not None:
            postfix["steps"] = metrics.timesteps
            postfix["return"] = f"{metrics.mean_return:.1f}"
        elif job.kind == "pipeline" and metrics is not None:
            postfix["children"] = len(metrics.children)
            postfix["agents"] = len(metrics.agents)
        self._bar.set_postfix(postfix, refresh=True)

    def close(self):
        self._bar.close()
