"""Exceptions of the railstab client.

Every failed call raises a subclass of :class:`RailstabError` that carries
the gRPC status code name and the server's message unchanged (docs/api.md,
"Validation and errors"). A rejected spec raises :class:`SpecError`, whose
``field`` is the spec path the message names, e.g.
``linear_simulation.bogie.frame_mass``.
"""
from __future__ import annotations

import re
from typing import TYPE_CHECKING, Optional

import grpc

if TYPE_CHECKING:  # no import cycle at run time
    from .models import Job

__all__ = [
    "RailstabError", "SpecError", "LimitError", "NotFoundError", "PreconditionError",
    "AuthenticationError", "UnavailableError", "JobFailedError", "from_rpc_error",
]

# A server message starts with the field's path: "optimisation.case.speed must be ...".
_FIELD_AT_START = re.compile(r"^([a-z_][a-z0-9_]*(?:\.[a-z_][a-z0-9_]*|\[\d+\])*)\b")


class RailstabError(Exception):
    """A call failed. ``code`` is the gRPC status name ("NOT_FOUND", ...)."""

    def __init__(self, message: str, code: str = "UNKNOWN") -> None:
        super().__init__(message)
        self.code = code
        self.message = message

    def __str__(self) -> str:
        return f"{self.code}: {self.message}"


class SpecError(RailstabError, ValueError):
    """The spec was rejected (INVALID_ARGUMENT), by the server or while parsing it.

    ``field`` is the path of the offending field when the message names one
    (``None`` otherwise).
    """

    def __init__(self, message: str, code: str = "INVALID_ARGUMENT",
                 field: Optional[str] = None) -> None:
        super().__init__(message, code)
        self.field = field if field is not None else _field_of(message)


class LimitError(RailstabError):
    """Beyond a server limit, or the queue is full (RESOURCE_EXHAUSTED)."""

    def __init__(self, message: str, code: str = "RESOURCE_EXHAUSTED") -> None:
        super().__init__(message, code)
        self.field = _field_of(message)


class NotFoundError(RailstabError, LookupError):
    """Unknown job id or result file (NOT_FOUND)."""


class PreconditionError(RailstabError):
    """E.g. a result fetched before the job finished (FAILED_PRECONDITION)."""


class AuthenticationError(RailstabError):
    """Token auth is on and the call has no or a wrong token (UNAUTHENTICATED)."""


class UnavailableError(RailstabError):
    """The server is unreachable or shutting down (UNAVAILABLE)."""


class JobFailedError(RailstabError):
    """``Client.run(..., check=True)``: the job did not end SUCCEEDED.

    ``job`` is the finished :class:`railstab.Job`.
    """

    def __init__(self, job: "Job") -> None:
        text = f"job {job.id} ended {job.state}"
        if job.message:
            text += f": {job.message}"
        super().__init__(text, job.state)
        self.job = job


def _field_of(message: str) -> Optional[str]:
    match = _FIELD_AT_START.match(message)
    if not match or "." not in match.group(1) and "_" not in match.group(1):
        return None
    return match.group(1)


_BY_CODE = {
    grpc.StatusCode.INVALID_ARGUMENT: SpecError,
    grpc.StatusCode.RESOURCE_EXHAUSTED: LimitError,
    grpc.StatusCode.NOT_FOUND: NotFoundError,
    grpc.StatusCode.FAILED_PRECONDITION: PreconditionError,
    grpc.StatusCode.UNAUTHENTICATED: AuthenticationError,
    grpc.StatusCode.UNAVAILABLE: UnavailableError,
}


def from_rpc_error(error: grpc.RpcError) -> RailstabError:
    """The client exception for a failed gRPC call, with the server's message."""
    code = error.code() if hasattr(error, "code") else grpc.StatusCode.UNKNOWN
    details = (error.details() if hasattr(error, "details") else None) or str(error)
    cls = _BY_CODE.get(code, RailstabError)
    return cls(details, code.name)
