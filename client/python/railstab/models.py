"""Typed views of the API's messages: :class:`Job` and the watch events.

Each class is a plain dataclass built from its ``railstab.v1`` message
(``job_service.proto``); the message itself stays available as ``.proto``.
Names and units are the proto's: states by name ("RUNNING"), times as
timezone-aware ``datetime`` in UTC, durations in seconds, summaries as dicts
keyed by the summary fields of ``result.proto`` (the names of summary.json).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Any, Dict, List, Optional

from google.protobuf import json_format

from .v1 import job_service_pb2 as pb

__all__ = [
    "TERMINAL_STATES", "Job", "Event", "StateChange", "Progress", "TimeHistory",
    "ParetoFront", "Log", "SummaryEvent", "job_from_proto", "event_from_proto",
    "summary_to_dict",
]

# States after which a job does not change again (QUEUED after a restart is not one).
TERMINAL_STATES = frozenset({"SUCCEEDED", "FAILED", "CANCELLED", "INTERRUPTED"})


def _time(ts) -> Optional[datetime]:
    if ts.seconds == 0 and ts.nanos == 0:
        return None
    return datetime.fromtimestamp(ts.seconds + ts.nanos * 1e-9, tz=timezone.utc)


def summary_to_dict(summary) -> Dict[str, Any]:
    """The set kind of a ``railstab.v1.Summary`` as a dict; {} when none is set.

    Keys are the proto field names, every field present (``"stable": False``
    is kept); an ``optional`` field that is not set (e.g. no critical speed in
    the range) is absent. The vehicle and actuator kinds are flat named values.
    """
    kind = summary.WhichOneof("kind")
    if kind is None:
        return {}
    return json_format.MessageToDict(getattr(summary, kind), preserving_proto_field_name=True,
                                     including_default_value_fields=True)


@dataclass
class Job:
    """A job as the server reports it (``railstab.v1.Job``).

    ``state`` is the state name ("QUEUED", "RUNNING", "SUCCEEDED", "FAILED",
    "CANCELLED", "INTERRUPTED"); ``summary`` the summary of a finished job
    (``summary_kind`` says which: "linear_simulation", "optimisation", ...);
    ``result_files`` maps file names to sizes in bytes.
    """

    id: str
    name: str
    kind: str
    state: str
    message: str
    progress: float
    eta_s: float
    created_at: Optional[datetime]
    started_at: Optional[datetime]
    finished_at: Optional[datetime]
    summary: Dict[str, Any]
    summary_kind: Optional[str]
    result_files: Dict[str, int]
    last_sequence: int
    spec: Optional[Dict[str, Any]] = None
    proto: Any = field(default=None, repr=False, compare=False)

    @property
    def done(self) -> bool:
        """True once the job is in a terminal state."""
        return self.state in TERMINAL_STATES

    @property
    def succeeded(self) -> bool:
        return self.state == "SUCCEEDED"


def job_from_proto(job: pb.Job) -> Job:
    """A :class:`Job` from a ``railstab.v1.Job`` message."""
    spec = None
    if job.HasField("spec"):
        spec = json_format.MessageToDict(job.spec, preserving_proto_field_name=True)
    return Job(
        id=job.id, name=job.name, kind=job.kind, state=pb.JobState.Name(job.state),
        message=job.message, progress=job.progress, eta_s=job.eta_s,
        created_at=_time(job.created_at), started_at=_time(job.started_at),
        finished_at=_time(job.finished_at), summary=summary_to_dict(job.summary),
        summary_kind=job.summary.WhichOneof("kind"),
        result_files={f.name: f.size_bytes for f in job.result_files},
        last_sequence=job.last_sequence, spec=spec, proto=job)


@dataclass
class Event:
    """One event of a job's stream; ``sequence`` counts 1, 2, 3, ... per job."""

    job_id: str
    sequence: int
    time: Optional[datetime]


@dataclass
class StateChange(Event):
    """The job changed state; the last event of a job is a terminal one."""

    state: str
    message: str

    @property
    def terminal(self) -> bool:
        return self.state in TERMINAL_STATES


@dataclass
class Progress(Event):
    fraction: float   # [0, 1]
    eta_s: float      # s, estimated remaining
    elapsed_s: float  # s since the job started running


@dataclass
class TimeHistory(Event):
    """Rows of the time history, every ``stride``-th sample (timeseries.csv has all)."""

    columns: List[str]
    first_sample: int
    stride: int
    rows: List[List[float]]


@dataclass
class ParetoFront(Event):
    """One generation's feasible non-dominated set (optimisation jobs).

    ``points``: dicts with kp, ki, kd, y_s (m), phi_s (rad), by increasing y_s;
    ``reference_point``: {"y_s", "phi_s"}; ``hypervolume`` in m rad.
    """

    generation: int
    points: List[Dict[str, float]]
    evaluations: int
    hypervolume: float
    reference_point: Dict[str, float]
    elapsed_s: float
    exact_verified: bool


@dataclass
class Log(Event):
    level: str  # "info", "warn", "error"
    text: str


@dataclass
class SummaryEvent(Event):
    """The job's summary, as in :attr:`Job.summary`."""

    summary: Dict[str, Any]
    summary_kind: Optional[str]


_POINT_FIELDS = ("kp", "ki", "kd", "y_s", "phi_s")


def event_from_proto(event: pb.JobEvent) -> Event:
    """The typed event of a ``railstab.v1.JobEvent`` (a plain :class:`Event` if it has no payload)."""
    base = dict(job_id=event.job_id, sequence=event.sequence, time=_time(event.time))
    kind = event.WhichOneof("payload")
    if kind == "state_change":
        p = event.state_change
        return StateChange(**base, state=pb.JobState.Name(p.state), message=p.message)
    if kind == "progress":
        p = event.progress
        return Progress(**base, fraction=p.fraction, eta_s=p.eta_s, elapsed_s=p.elapsed_s)
    if kind == "time_history":
        p = event.time_history
        return TimeHistory(**base, columns=list(p.columns), first_sample=p.first_sample,
                           stride=p.stride, rows=[list(r.values) for r in p.rows])
    if kind == "pareto_front":
        p = event.pareto_front
        return ParetoFront(
            **base, generation=p.generation,
            points=[{f: getattr(pt, f) for f in _POINT_FIELDS} for pt in p.points],
            evaluations=p.evaluations, hypervolume=p.hypervolume,
            reference_point={"y_s": p.reference_point.y_s, "phi_s": p.reference_point.phi_s},
            elapsed_s=p.elapsed_s, exact_verified=p.exact_verified)
    if kind == "log":
        return Log(**base, level=event.log.level, text=event.log.text)
    if kind == "summary":
        return SummaryEvent(**base, summary=summary_to_dict(event.summary),
                            summary_kind=event.summary.WhichOneof("kind"))
    return Event(**base)
