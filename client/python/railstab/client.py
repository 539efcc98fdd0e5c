"""The railstab client: :class:`Client` and :class:`JobWatch`.

One :class:`Client` holds one gRPC channel to a ``railstab-server`` and
calls its ``railstab.v1.JobService`` (proto/railstab/v1/job_service.proto,
docs/api.md). Errors are raised as :mod:`railstab.errors` exceptions with the
server's message.
"""
from __future__ import annotations

import io
import os
import threading
import time
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, Iterator, List, Optional, Union

import grpc

from .errors import (JobFailedError, RailstabError, UnavailableError, from_rpc_error)
from .models import (Event, Job, ParetoFront, StateChange, event_from_proto, job_from_proto)
from .progress import ProgressPrinter
from .specs import SpecLike, load_spec
from .v1 import job_service_pb2 as pb
from .v1 import job_service_pb2_grpc as pb_grpc

__all__ = ["Client", "JobWatch", "DEFAULT_ADDRESS"]

DEFAULT_ADDRESS = "127.0.0.1:50051"
PathLike = Union[str, "os.PathLike[str]"]
TlsOption = Union[bool, PathLike, bytes]

# After a cut the channel tries to reconnect quickly and often (gRPC's
# default backoff grows to 120 s between attempts).
_CHANNEL_OPTIONS = [
    ("grpc.initial_reconnect_backoff_ms", 100),
    ("grpc.min_reconnect_backoff_ms", 100),
    ("grpc.max_reconnect_backoff_ms", 2000),
]
# Status codes after which a watch reconnects and resumes.
_RESUMABLE = {grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.INTERNAL, grpc.StatusCode.UNKNOWN}


def _pandas():
    try:
        import pandas
    except ImportError as e:
        raise ImportError("railstab: result tables need pandas "
                          "(Debian: apt-get install python3-pandas)") from e
    return pandas


def _credentials(tls: TlsOption) -> Optional[grpc.ChannelCredentials]:
    if tls is False or tls is None:
        return None
    if tls is True:
        return grpc.ssl_channel_credentials()
    if isinstance(tls, bytes):
        return grpc.ssl_channel_credentials(root_certificates=tls)
    return grpc.ssl_channel_credentials(root_certificates=Path(tls).read_bytes())


class Client:
    """A connection to a railstab server.

    Args:
        address: ``host:port`` of ``railstab-server`` (default ``127.0.0.1:50051``).
        token: bearer token of a server started with ``--token-file``; sent as
            ``authorization: Bearer <token>`` on every call.
        tls: ``False`` (plain TCP, the default), ``True`` (TLS with the system's
            roots), or the CA certificate as a PEM path or bytes (the CLI's ``--ca-cert``).
        token_file: read the token from this file instead (whitespace stripped).
        timeout: seconds for each unary call (submit, get, list, cancel); None: no limit.
        reconnect_timeout: seconds a watch keeps trying to reconnect after a cut.

    The client is a context manager; :meth:`close` closes the channel.
    """

    def __init__(self, address: str = DEFAULT_ADDRESS, token: Optional[str] = None,
                 tls: TlsOption = False, *, token_file: Optional[PathLike] = None,
                 timeout: Optional[float] = 60.0, reconnect_timeout: float = 60.0) -> None:
        if token is None and token_file is not None:
            token = Path(token_file).read_text().strip()
        self.address = address
        self.timeout = timeout
        self.reconnect_timeout = reconnect_timeout
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()
        self._credentials = _credentials(tls)
        self._lock = threading.Lock()
        self._closed = False
        self._generation = 0
        self._channel, self._stub = self._open()

    # -- the channel ---------------------------------------------------------

    def _open(self):
        if self._credentials is None:
            channel = grpc.insecure_channel(self.address, options=_CHANNEL_OPTIONS)
        else:
            channel = grpc.secure_channel(self.address, self._credentials, options=_CHANNEL_OPTIONS)
        return channel, pb_grpc.JobServiceStub(channel)

    def _current(self):
        with self._lock:
            if self._closed:
                raise RailstabError("the client is closed", "CANCELLED")
            return self._generation, self._channel, self._stub

    def reconnect(self) -> None:
        """Closes the channel and opens a new one to the same address.

        Calls in flight end; a :meth:`watch` in progress resumes on the new
        channel from its last sequence number.
        """
        with self._lock:
            if self._closed:
                raise RailstabError("the client is closed", "CANCELLED")
            old = self._channel
            self._generation += 1
            self._channel, self._stub = self._open()
        old.close()

    def close(self) -> None:
        """Closes the channel; watches in progress end."""
        with self._lock:
            self._closed = True
            channel = self._channel
        channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def wait_until_ready(self, timeout: float = 10.0) -> None:
        """Waits until the channel is connected; :class:`UnavailableError` after ``timeout`` s."""
        _, channel, _ = self._current()
        try:
            grpc.channel_ready_future(channel).result(timeout=timeout)
        except grpc.FutureTimeoutError:
            raise UnavailableError(f"no server at {self.address} within {timeout} s",
                                   "UNAVAILABLE") from None

    def _unary(self, name: str, request: Any) -> Any:
        _, _, stub = self._current()
        try:
            return getattr(stub, name)(request, metadata=self._metadata, timeout=self.timeout)
        except grpc.RpcError as e:
            raise from_rpc_error(e) from None

    # -- jobs ----------------------------------------------------------------

    def submit(self, spec: SpecLike, *, base_dir: Optional[PathLike] = None) -> Job:
        """Validates and queues a job; returns it (``job.id``, state ``QUEUED``).

        ``spec``: a dict (proto3 JSON form of ``railstab.v1.JobSpec``), a JSON
        file path, JSON text or a JobSpec message. A track ``{"file": ...}``
        is read relative to the spec file (or ``base_dir``). Raises
        :class:`SpecError` (``.field`` names the field) for a rejected spec,
        :class:`LimitError` beyond a server limit.
        """
        request = pb.SubmitJobRequest(spec=load_spec(spec, base_dir))
        return job_from_proto(self._unary("SubmitJob", request).job)

    def get(self, job_id: str, include_spec: bool = False) -> Job:
        """The job's current record (``spec`` too with ``include_spec``)."""
        return job_from_proto(self._unary("GetJob", pb.GetJobRequest(job_id=job_id,
                                                                    include_spec=include_spec)))

    def jobs(self, states: Optional[Iterable[str]] = None,
             kinds: Optional[Iterable[str]] = None) -> List[Job]:
        """Every job, oldest first, optionally only some states ("RUNNING") and kinds."""
        request = pb.ListJobsRequest(states=[pb.JobState.Value(s) for s in states or []],
                                     kinds=list(kinds or []), page_size=500)
        jobs: List[Job] = []
        while True:
            response = self._unary("ListJobs", request)
            jobs.extend(job_from_proto(j) for j in response.jobs)
            if not response.next_page_token:
                return jobs
            request.page_token = response.next_page_token

    def cancel(self, job_id: str) -> Job:
        """Stops a queued or running job (within a second); returns the job.

        The job reaches ``CANCELLED`` shortly after: :meth:`wait` for it.
        """
        return job_from_proto(self._unary("CancelJob", pb.CancelJobRequest(job_id=job_id)))

    def delete(self, job_id: str) -> Job:
        """Removes a finished job with its events and result files; returns it as it was.

        A queued or running job raises :class:`PreconditionError` (cancel it first).
        """
        return job_from_proto(self._unary("DeleteJob", pb.DeleteJobRequest(job_id=job_id)))

    def watch(self, job_id: str, from_sequence: int = 1, *, reconnect: bool = True) -> "JobWatch":
        """The job's events from ``from_sequence``: stored ones, then live ones.

        Iterating yields typed events (:class:`StateChange`, :class:`Progress`,
        :class:`TimeHistory`, :class:`ParetoFront`, :class:`Log`,
        :class:`SummaryEvent`) and stops after the terminal state change. If the
        stream is cut (server restart, network, :meth:`reconnect`), the watch
        reconnects and resumes at its last sequence + 1: no gap, no duplicate.
        """
        return JobWatch(self, job_id, from_sequence, reconnect)

    def wait(self, job_id: str, on_event: Optional[Callable[[Event], None]] = None) -> Job:
        """Follows the job to its end (calling ``on_event`` per event) and returns it."""
        for event in self.watch(job_id):
            if on_event is not None:
                on_event(event)
        return self.get(job_id)

    def run(self, spec: SpecLike, progress: Union[bool, Callable[[Event], None]] = True, *,
            check: bool = False, base_dir: Optional[PathLike] = None) -> Job:
        """Submits ``spec``, waits for the job to end and returns it.

        ``progress``: True prints progress to stderr (state changes, every 10 %,
        each optimisation generation; a bar on a terminal), or a callable that
        gets every event. ``check``: raise :class:`JobFailedError` unless the
        job SUCCEEDED. Ctrl-C cancels the job and re-raises KeyboardInterrupt.
        """
        spec_pb = load_spec(spec, base_dir)
        job = self.submit(spec_pb)
        on_event: Optional[Callable[[Event], None]] = None
        if progress is True:
            generations = None
            if spec_pb.HasField("optimisation"):
                o = spec_pb.optimisation
                generations = o.generations if o.HasField("generations") else 100
            on_event = ProgressPrinter(job.id, generations)
        elif callable(progress):
            on_event = progress
        try:
            final = self.wait(job.id, on_event)
        except KeyboardInterrupt:
            try:
                self.cancel(job.id)
            finally:
                raise
        if check and not final.succeeded:
            raise JobFailedError(final)
        return final

    # -- results -------------------------------------------------------------

    def _fetch(self, job_id: str, file: str) -> Iterator[pb.ResultChunk]:
        _, _, stub = self._current()
        try:
            yield from stub.FetchResult(pb.FetchResultRequest(job_id=job_id, file=file),
                                        metadata=self._metadata)
        except grpc.RpcError as e:
            raise from_rpc_error(e) from None

    def fetch(self, job_id: str, file: str) -> bytes:
        """One result file of a finished job (``job.result_files``) as bytes."""
        data = bytearray()
        for chunk in self._fetch(job_id, file):
            if chunk.offset != len(data):
                raise RailstabError(f"{file}: chunk at offset {chunk.offset}, expected {len(data)}")
            data += chunk.data
        return bytes(data)

    def download(self, job_id: str, out_dir: PathLike) -> Dict[str, Path]:
        """Writes every result file of a finished job into ``out_dir``; name -> path.

        Each file is written under a temporary name and renamed once complete.
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        paths: Dict[str, Path] = {}
        handle = None
        try:
            for chunk in self._fetch(job_id, ""):
                if handle is None:
                    paths[chunk.file] = out / Path(chunk.file).name
                    handle = open(f"{paths[chunk.file]}.part", "wb")
                handle.write(chunk.data)
                if chunk.last:
                    handle.close()
                    handle = None
                    os.replace(f"{paths[chunk.file]}.part", paths[chunk.file])
        finally:
            if handle is not None:
                handle.close()
        return paths

    def table(self, job_id: str, file: str):
        """A CSV result file of a finished job as a pandas DataFrame."""
        return _pandas().read_csv(io.BytesIO(self.fetch(job_id, file)))

    def timeseries(self, job_id: str):
        """``timeseries.csv`` of a finished simulation: one row per sample, SI units.

        Columns ``t, y_w1, psi_w1, y_w2, psi_w2, y_f, psi_f, F_front, F_rear``
        and the further channels of docs/api.md ("Result files").
        """
        return self.table(job_id, "timeseries.csv")

    def pareto(self, job_id: str, generation: Optional[int] = None):
        """An optimisation's front as a DataFrame (kp, ki, kd, y_s, phi_s by increasing y_s;
        the final front also has the yaw gains, the exact check's least damping ratio,
        its frequency, the spectral radius and the actuator peaks: docs/api.md).

        ``generation=None``: the final front, ``pareto.csv`` of the finished job.
        An int: that generation's front from the job's events (0 = the initial
        population), also while the job runs (waits until it is reached).
        """
        if generation is None:
            return self.table(job_id, "pareto.csv")
        for front in self.fronts(job_id):
            if front.generation == generation:
                return _pandas().DataFrame(front.points, columns=["kp", "ki", "kd", "y_s", "phi_s"])
        raise RailstabError(f"job {job_id} has no Pareto front of generation {generation}", "NOT_FOUND")

    def fronts(self, job_id: str) -> Iterator[ParetoFront]:
        """Each generation's :class:`ParetoFront` event, as the job produces them."""
        for event in self.watch(job_id):
            if isinstance(event, ParetoFront):
                yield event


class JobWatch:
    """An iterator over a job's events that survives a cut stream.

    Attributes: ``last_sequence`` (of the last event yielded), ``reconnects``
    (how often the stream was resumed), ``state`` (the terminal state, once
    reached), ``duplicates_dropped`` (events the server sent again; 0 against
    a correct server).
    """

    def __init__(self, client: Client, job_id: str, from_sequence: int, reconnect: bool) -> None:
        self.client = client
        self.job_id = job_id
        self.last_sequence = max(from_sequence, 1) - 1
        self.reconnects = 0
        self.duplicates_dropped = 0
        self.state: Optional[str] = None
        self._reconnect = reconnect
        self._call = None
        self._events = self._run()

    def __iter__(self) -> "JobWatch":
        return self

    def __next__(self) -> Event:
        return next(self._events)

    def close(self) -> None:
        """Stops the watch (cancels the stream)."""
        self._events.close()

    def _run(self) -> Iterator[Event]:
        client = self.client
        cut_at: Optional[float] = None
        connected = False
        while True:
            generation, channel, stub = client._current()
            request = pb.WatchJobRequest(job_id=self.job_id, from_sequence=self.last_sequence + 1)
            call = stub.WatchJob(request, metadata=client._metadata)
            error: Optional[grpc.RpcError] = None
            try:
                for message in call:
                    connected = True
                    cut_at = None
                    if message.sequence <= self.last_sequence:
                        self.duplicates_dropped += 1
                        continue
                    event = event_from_proto(message)
                    self.last_sequence = event.sequence
                    if isinstance(event, StateChange) and event.terminal:
                        self.state = event.state
                    yield event
                    if self.state is not None:
                        return
            except grpc.RpcError as e:
                error = e
            finally:
                call.cancel()
            if error is not None:
                code = error.code()
                replaced = code == grpc.StatusCode.CANCELLED and client._generation != generation
                resumable = replaced or (code in _RESUMABLE and connected)
                if not (self._reconnect and resumable) or client._closed:
                    raise from_rpc_error(error) from None
            else:
                # The stream ended without the terminal event: done only if the
                # job has ended and nothing is left to send.
                job = client.get(self.job_id)
                if job.done and job.last_sequence <= self.last_sequence:
                    self.state = job.state
                    return
                if not self._reconnect:
                    raise UnavailableError(f"watch of job {self.job_id} ended before the job",
                                           "UNAVAILABLE")
            now = time.monotonic()
            if cut_at is None:
                cut_at = now
            remaining = client.reconnect_timeout - (now - cut_at)
            if remaining <= 0:
                raise UnavailableError(
                    f"watch of job {self.job_id}: no server at {client.address} for "
                    f"{client.reconnect_timeout} s after the stream was cut at sequence "
                    f"{self.last_sequence}", "UNAVAILABLE")
            self.reconnects += 1
            _, channel, _ = client._current()
            try:
                grpc.channel_ready_future(channel).result(timeout=remaining)
            except grpc.FutureTimeoutError:
                pass  # the next attempt fails and the deadline above ends the watch
