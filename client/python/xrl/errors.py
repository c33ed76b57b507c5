"""The exceptions of the xrl client: one per gRPC status code, all under xrl.Error.

Every exception raised for a failed RPC carries the server's message (`message`, also `str(e)`)
and its gRPC status code (`code`, a grpc.StatusCode). A failed job is not a failed RPC: waiting
for one raises JobFailed (JobCancelled when it was cancelled), which carries the job and the
server's JobError.
"""
import grpc


class Error(Exception):
    """Base of every xrl client error. `code`: grpc.StatusCode; `message`: the server's text."""

    code = grpc.StatusCode.UNKNOWN

    def __init__(self, message, code=None):
        super().__init__(message)
        self.message = message
        if code is not None:
            self.code = code

    def __str__(self):
        return self.message


class Cancelled(Error):
    code = grpc.StatusCode.CANCELLED


class Unknown(Error):
    code = grpc.StatusCode.UNKNOWN


class InvalidArgument(Error, ValueError):
    """A bad field or value; the message names it and its allowed range."""
    code = grpc.StatusCode.INVALID_ARGUMENT


class DeadlineExceeded(Error, TimeoutError):
    """The call's deadline (Client(timeout=...)) or a wait's timeout passed."""
    code = grpc.StatusCode.DEADLINE_EXCEEDED


class NotFound(Error, LookupError):
    code = grpc.StatusCode.NOT_FOUND


class AlreadyExists(Error):
    code = grpc.StatusCode.ALREADY_EXISTS


class PermissionDenied(Error):
    code = grpc.StatusCode.PERMISSION_DENIED


class ResourceExhausted(Error):
    """A server limit: the job queue, open sessions, an upload above 256 MiB."""
    code = grpc.StatusCode.RESOURCE_EXHAUSTED


class FailedPrecondition(Error):
    """E.g. a reference to an unfinished job, rules of a student that is not a tree, a file that
    exists where the client was asked not to overwrite."""
    code = grpc.StatusCode.FAILED_PRECONDITION


class Aborted(Error):
    code = grpc.StatusCode.ABORTED


class OutOfRange(Error):
    code = grpc.StatusCode.OUT_OF_RANGE


class Unimplemented(Error):
    code = grpc.StatusCode.UNIMPLEMENTED


class Internal(Error):
    code = grpc.StatusCode.INTERNAL


class Unavailable(Error, ConnectionError):
    """xrld cannot be reached (or is shutting down)."""
    code = grpc.StatusCode.UNAVAILABLE


class DataLoss(Error):
    code = grpc.StatusCode.DATA_LOSS


class Unauthenticated(Error):
    """Missing or wrong bearer token (Client(token=...) / token_file=...)."""
    code = grpc.StatusCode.UNAUTHENTICATED


class JobFailed(Error):
    """A waited-for job ended FAILED (or CANCELLED: JobCancelled).

    `job`: the finished xrl.Job; `code`: the job error's grpc.StatusCode; `message`: the server's
    JobError message.
    """

    def __init__(self, job, code, message):
        super().__init__(f"job {job.id} ({job.kind}) {job.state}: {message}", code)
        self.job = job
        self.job_message = message


class JobCancelled(JobFailed):
    """A waited-for job ended CANCELLED."""


_BY_CODE = {cls.code: cls for cls in (
    Cancelled, Unknown, InvalidArgument, DeadlineExceeded, NotFound, AlreadyExists,
    PermissionDenied, ResourceExhausted, FailedPrecondition, Aborted, OutOfRange, Unimplemented,
    Internal, Unavailable, DataLoss, Unauthenticated)}

_BY_NUMBER = {code.value[0]: code for code in grpc.StatusCode}


def status_code(number):
    """The grpc.StatusCode of a google.rpc.Code number (JobError.code), UNKNOWN if none."""
    return _BY_NUMBER.get(number, grpc.StatusCode.UNKNOWN)


def error_for(code, message):
    """The exception instance for a grpc.StatusCode and message."""
    return _BY_CODE.get(code, Unknown)(message, code)


def from_rpc_error(err, target=None):
    """Maps a grpc.RpcError (a failed call) to the xrl exception carrying the server's message."""
    code = err.code() if callable(getattr(err, "code", None)) else grpc.StatusCode.UNKNOWN
    details = err.details() if callable(getattr(err, "details", None)) else str(err)
    details = details or (code.name if code else "unknown error")
    if code == grpc.StatusCode.UNAVAILABLE and target:
        details = f"cannot reach xrld at {target} ({details})"
    return error_for(code, details)
