"""xrl: the Python client of xrld (explainable RL through behavioural cloning).

    import xrl
    client = xrl.Client("127.0.0.1:50051")
    teacher = client.train("CartPole-v1", seed=0).wait()
    dataset = client.collect(teacher).wait()
    tree = client.distill(dataset, max_depth=2, method="dagger").wait()
    print(client.rules(tree, format="text"))
    print(client.evaluate(tree, episodes=100).wait().result.mean_return)

The typed messages are those of proto/xrl/v1 (xrl.v1.jobs_pb2, models_pb2, artifacts_pb2,
environment_pb2), generated when the package is built.
"""
from xrl._messages import to_dict
from xrl.client import PAPER_ENVS, Client, job_id
from xrl.env import Env, Explanation
from xrl.errors import (Aborted, AlreadyExists, Cancelled, DataLoss, DeadlineExceeded, Error,
                        FailedPrecondition, Internal, InvalidArgument, JobCancelled, JobFailed,
                        NotFound, OutOfRange, PermissionDenied, ResourceExhausted, Unauthenticated,
                        Unavailable, Unimplemented, Unknown)
from xrl.env_server import EnvServer, serve_env
from xrl.frames import paper_table, plot_returns, results_frame
from xrl.job import Job
from xrl.tree import Tree

__version__ = "0.1.0"

__all__ = [
    "Aborted", "AlreadyExists", "Cancelled", "Client", "DataLoss", "DeadlineExceeded", "Env",
    "EnvServer", "Error", "Explanation",
    "FailedPrecondition", "Internal", "InvalidArgument", "Job", "JobCancelled", "JobFailed",
    "NotFound", "OutOfRange", "PAPER_ENVS", "PermissionDenied", "ResourceExhausted", "Tree",
    "Unauthenticated", "Unavailable", "Unimplemented", "Unknown", "job_id", "paper_table",
    "plot_returns", "results_frame", "serve_env", "to_dict",
]
