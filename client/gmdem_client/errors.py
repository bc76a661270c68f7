"""Typed exceptions of the gmdem client.

Every HTTP error the server answers is an RFC 9457 problem (application/problem+json):
``{"type", "title", "status", "detail", "errors": [{"pointer", "message"}]}``. The client raises a
:class:`ProblemError` (or the subclass for its status) that carries those fields. Connection failures
(refused, reset, DNS, timeouts while connecting) raise :class:`ServerUnreachable`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

__all__ = [
    "GmdemError",
    "ServerUnreachable",
    "ProblemError",
    "ValidationError",
    "NotFound",
    "Conflict",
    "Unauthorized",
    "FieldError",
    "JobFailed",
    "WaitTimeout",
    "problem_from_response",
]


class GmdemError(Exception):
    """Base class of every exception the client raises on purpose."""


class ServerUnreachable(GmdemError):
    """The daemon could not be reached (connection refused, reset, DNS failure, timeout), after retries."""

    def __init__(self, url: str, reason: str, attempts: int = 1):
        self.url = url
        self.reason = reason
        self.attempts = attempts
        tries = f" after {attempts} attempts" if attempts > 1 else ""
        super().__init__(f"cannot reach gmdemd at {url}{tries}: {reason}")


@dataclass(frozen=True)
class FieldError:
    """One offending field of a request body: an RFC 6901 pointer ("" = the document) and a reason."""

    pointer: str
    message: str

    def __str__(self) -> str:
        return f"{self.pointer}: {self.message}"


class ProblemError(GmdemError):
    """An HTTP error answered by the server, with its RFC 9457 problem details."""

    def __init__(
        self,
        status: int,
        type: str = "about:blank",
        title: str = "",
        detail: str = "",
        errors: list[FieldError] | None = None,
        body: dict[str, Any] | None = None,
        method: str = "",
        url: str = "",
    ):
        self.status = int(status)
        self.type = type or "about:blank"
        self.title = title or ""
        self.detail = detail or ""
        self.errors = list(errors or [])
        self.body = dict(body or {})
        self.method = method
        self.url = url
        super().__init__(self._summary())

    def _summary(self) -> str:
        head = f"{self.status} {self.title}".strip()
        if self.detail:
            head += f": {self.detail}"
        lines = [head]
        lines += [f"  {e}" for e in self.errors]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """The problem as a JSON-ready dict (what the server sent, normalised)."""
        d = dict(self.body)
        d.update({"type": self.type, "title": self.title, "status": self.status, "detail": self.detail})
        if self.errors or "errors" in self.body:
            d["errors"] = [{"pointer": e.pointer, "message": e.message} for e in self.errors]
        return d


class ValidationError(ProblemError):
    """400 or 422: the request (usually the job body) is not valid; ``errors`` names each field."""


class NotFound(ProblemError):
    """404: no such job, artifact, parameter set or route."""


class Conflict(ProblemError):
    """409: the resource is not in a state that allows this (no result yet, job already finished)."""


class Unauthorized(ProblemError):
    """401: the server wants a bearer token (GMDEM_TOKEN / --token) and got none or a wrong one."""


class JobFailed(GmdemError):
    """Raised by :meth:`Client.wait` with ``raise_on_failure=True`` when the job ends failed or cancelled."""

    def __init__(self, job: dict[str, Any]):
        self.job = job
        self.status = job.get("status", "")
        self.problem = job.get("problem") or {}
        why = self.problem.get("detail") or self.problem.get("title") or ""
        super().__init__(f"job {job.get('id', '?')} {self.status}" + (f": {why}" if why else ""))


class WaitTimeout(GmdemError, TimeoutError):
    """:meth:`Client.wait` ran past its timeout; the job is still running on the server."""

    def __init__(self, job_id: str, timeout: float, last: dict[str, Any] | None = None):
        self.job_id = job_id
        self.timeout = timeout
        self.last = last
        super().__init__(f"job {job_id} did not finish within {timeout:g} s")


_BY_STATUS = {400: ValidationError, 422: ValidationError, 401: Unauthorized, 404: NotFound, 409: Conflict}


def problem_class(status: int) -> type[ProblemError]:
    return _BY_STATUS.get(int(status), ProblemError)


def _field_errors(raw: Any) -> list[FieldError]:
    out: list[FieldError] = []
    if not isinstance(raw, list):
        return out
    for e in raw:
        if isinstance(e, dict):
            out.append(FieldError(str(e.get("pointer", "")), str(e.get("message", ""))))
        else:
            out.append(FieldError("", str(e)))
    return out


def problem_from_response(
    status: int,
    body: bytes | str | None,
    content_type: str = "",
    reason: str = "",
    method: str = "",
    url: str = "",
) -> ProblemError:
    """Build the typed exception for an HTTP error answer.

    A JSON body (problem+json or plain JSON) gives the fields; anything else becomes the detail (truncated),
    and the title falls back to the HTTP reason phrase.
    """
    if isinstance(body, bytes):
        text = body.decode("utf-8", "replace")
    else:
        text = body or ""
    data: dict[str, Any] = {}
    if text.strip():
        try:
            parsed = json.loads(text)
            if isinstance(parsed, dict):
                data = parsed
        except ValueError:
            pass
    cls = problem_class(status)
    if data:
        return cls(
            status=int(data.get("status") or status) if str(data.get("status", "")).isdigit() else status,
            type=str(data.get("type") or "about:blank"),
            title=str(data.get("title") or reason or ""),
            detail=str(data.get("detail") or ""),
            errors=_field_errors(data.get("errors")),
            body=data,
            method=method,
            url=url,
        )
    detail = text.strip()
    if len(detail) > 500:
        detail = detail[:500] + "..."
    return cls(status=status, title=reason or "HTTP error", detail=detail, method=method, url=url)
