"""Python client of railstab, the railway hunting-stability simulation service.

    import railstab
    with railstab.Client("127.0.0.1:50051") as client:
        job = client.run("examples/paper_table1_tau30.json")
        print(job.state, job.summary["y_s"], job.summary["phi_s"])
        df = client.timeseries(job.id)

The messages and gRPC stubs, ``railstab.v1``, are generated from the
project's proto/ by the CMake build (into ``<build>/python``) or by
``pip install ./client/python``; docs/python-client.md has the details.
"""
from __future__ import annotations

try:
    from .v1 import job_service_pb2 as _job_service_pb2  # noqa: F401
except ImportError as _e:  # pragma: no cover - depends on the installation
    if getattr(_e, "name", "") in ("grpc", "google", "google.protobuf"):
        raise ImportError(f"railstab needs {_e.name} (Debian: apt-get install python3-grpcio "
                          "python3-protobuf)") from _e
    raise ImportError(
        "railstab: the generated modules railstab.v1 are missing. Build them with the "
        "project's CMake build and use PYTHONPATH=<build>/python, or install with "
        "`pip install ./client/python` (docs/python-client.md)") from _e
del _job_service_pb2

from .client import DEFAULT_ADDRESS, Client, JobWatch
from .errors import (AuthenticationError, JobFailedError, LimitError, NotFoundError,
                     PreconditionError, RailstabError, SpecError, UnavailableError)
from .models import (TERMINAL_STATES, Event, Job, Log, ParetoFront, Progress, StateChange,
                     SummaryEvent, TimeHistory)
from .specs import load_spec

__version__ = "0.1.0"

__all__ = [
    "Client", "JobWatch", "DEFAULT_ADDRESS", "Job", "Event", "StateChange", "Progress",
    "TimeHistory", "ParetoFront", "Log", "SummaryEvent", "TERMINAL_STATES", "load_spec",
    "RailstabError", "SpecError", "LimitError", "NotFoundError", "PreconditionError",
    "AuthenticationError", "UnavailableError", "JobFailedError", "__version__",
]
