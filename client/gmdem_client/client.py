"""The HTTP client of gmdemd (standard library only).

>>> from gmdem_client import Client
>>> c = Client()                          # GMDEM_URL / GMDEM_TOKEN, default http://127.0.0.1:8080
>>> job = c.submit_job(json.load(open("schemas/examples/tensile-small.json")))
>>> done = c.wait(job)                    # progress bar on stderr
>>> c.result(done["id"])["peak_force_N"]

Every method maps to one endpoint of the API (schemas/openapi.json). HTTP errors raise the
typed exceptions of :mod:`gmdem_client.errors` with the server's problem details; connection errors are
retried with exponential backoff (``retries`` times) and then raise :class:`ServerUnreachable`. HTTP
errors are never retried.
"""

from __future__ import annotations

import http.client
import ipaddress
import json
import os
import random
import socket
import sys
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request
import uuid
from typing import Any, Iterator

from . import __version__
from .errors import (
    JobFailed,
    NotFound,
    ProblemError,
    ServerUnreachable,
    WaitTimeout,
    problem_from_response,
)
from .progress import NullProgress, ProgressBar
from .sse import Event, parse_stream

__all__ = ["Client", "DEFAULT_URL", "TERMINAL_STATUSES", "job_id_of"]

DEFAULT_URL = "http://127.0.0.1:8080"
TERMINAL_STATUSES = frozenset({"succeeded", "failed", "cancelled"})


def job_id_of(job: Any) -> str:
    """A job id from an id string or a job dict (as the server returns)."""
    if isinstance(job, dict):
        if "id" not in job:
            raise ValueError("this dict has no 'id': pass a job as the server returned it, or its id")
        return str(job["id"])
    return str(job)


def _quote(segment: Any) -> str:
    return urllib.parse.quote(str(segment), safe="")


def _is_loopback(host: str | None) -> bool:
    if not host:
        return False
    if host == "localhost" or host.endswith(".localhost"):
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _reason(exc: BaseException) -> str:
    if isinstance(exc, urllib.error.URLError) and not isinstance(exc, urllib.error.HTTPError):
        r = exc.reason
        if isinstance(r, BaseException):
            return _reason(r)
        return str(r)
    if isinstance(exc, ConnectionRefusedError):
        return "connection refused"
    if isinstance(exc, (socket.timeout, TimeoutError)):
        return "timed out"
    if isinstance(exc, socket.gaierror):
        return f"cannot resolve host ({exc.strerror or exc})"
    text = str(exc) or type(exc).__name__
    return text


def _never_sent(exc: BaseException) -> bool:
    """True when the request certainly never reached the server (so even a POST may be retried)."""
    if isinstance(exc, urllib.error.URLError) and not isinstance(exc, urllib.error.HTTPError):
        exc = exc.reason if isinstance(exc.reason, BaseException) else exc
    return isinstance(exc, (ConnectionRefusedError, socket.gaierror))


_CONNECTION_ERRORS = (urllib.error.URLError, OSError, http.client.HTTPException)


class Client:
    """A connection to one gmdemd.

    ``url``: base URL (else ``$GMDEM_URL``, else ``http://127.0.0.1:8080``); ``token``: bearer token (else
    ``$GMDEM_TOKEN``, else the first line of the file ``$GMDEM_TOKEN_FILE``); ``timeout``: seconds per
    request; ``retries``: extra attempts on connection errors, ``backoff`` the first pause (doubled each
    time, at most ``max_backoff``).
    """

    def __init__(
        self,
        url: str | None = None,
        token: str | None = None,
        timeout: float = 30.0,
        retries: int = 3,
        backoff: float = 0.25,
        max_backoff: float = 8.0,
    ):
        url = url or os.environ.get("GMDEM_URL") or DEFAULT_URL
        if "://" not in url:
            url = "http://" + url
        parsed = urllib.parse.urlsplit(url)
        if parsed.scheme not in ("http", "https") or not parsed.netloc:
            raise ValueError(f"not an http(s) URL: {url!r}")
        self.url = url.rstrip("/")
        if token is None:
            token = os.environ.get("GMDEM_TOKEN") or None
            tf = os.environ.get("GMDEM_TOKEN_FILE")
            if token is None and tf:
                with open(tf, encoding="utf-8") as f:
                    token = f.readline().strip() or None
        self._token = token or None
        self.timeout = float(timeout)
        self.retries = max(0, int(retries))
        self.backoff = float(backoff)
        self.max_backoff = float(max_backoff)
        handlers: list[Any] = []
        if _is_loopback(parsed.hostname):
            handlers.append(urllib.request.ProxyHandler({}))  # never send loopback traffic to a proxy
        self._opener = urllib.request.build_opener(*handlers)
        self.last_status: int | None = None
        self.last_headers: Any = None
        self.user_agent = f"gmdem-client/{__version__} python/{sys.version_info[0]}.{sys.version_info[1]}"

    def __repr__(self) -> str:  # the token is never shown
        return f"Client(url={self.url!r}, token={'set' if self._token else 'none'})"

    @property
    def has_token(self) -> bool:
        return self._token is not None

    # ------------------------------------------------------------------ HTTP core

    def _url(self, path: str, query: dict[str, Any] | None = None) -> str:
        url = self.url + path
        if query:
            q = {k: v for k, v in query.items() if v is not None and v != ""}
            if q:
                url += "?" + urllib.parse.urlencode(q)
        return url

    def _open(
        self,
        method: str,
        path: str,
        *,
        query: dict[str, Any] | None = None,
        body: Any = None,
        headers: dict[str, str] | None = None,
        timeout: float | None = None,
        retry_unsent_only: bool = False,
    ) -> http.client.HTTPResponse:
        """Open a request and return the response (status < 400); the caller reads and closes it."""
        url = self._url(path, query)
        hdrs = {"User-Agent": self.user_agent, "Accept": "application/json"}
        data = None
        if body is not None:
            data = body if isinstance(body, bytes) else json.dumps(body).encode("utf-8")
            hdrs["Content-Type"] = "application/json"
        if self._token:
            hdrs["Authorization"] = "Bearer " + self._token
        if headers:
            hdrs.update(headers)
        attempt = 0
        while True:
            attempt += 1
            req = urllib.request.Request(url, data=data, headers=hdrs, method=method)
            try:
                return self._opener.open(req, timeout=timeout if timeout is not None else self.timeout)
            except urllib.error.HTTPError as e:
                try:
                    payload = e.read()
                except Exception:  # noqa: BLE001 - the status alone is enough
                    payload = b""
                finally:
                    e.close()
                ctype = e.headers.get("Content-Type", "") if e.headers else ""
                raise problem_from_response(e.code, payload, ctype, e.reason or "", method, path) from None
            except _CONNECTION_ERRORS as e:
                retryable = not retry_unsent_only or _never_sent(e)
                if attempt > self.retries or not retryable:
                    raise ServerUnreachable(self.url, _reason(e), attempt) from None
                self._sleep_backoff(attempt)

    def _sleep_backoff(self, attempt: int) -> None:
        pause = min(self.backoff * (2 ** (attempt - 1)), self.max_backoff)
        time.sleep(pause * (0.8 + 0.4 * random.random()))

    def _request(self, method: str, path: str, *, raw: bool = False, retry_unsent_only: bool = False,
                 **kw: Any) -> Any:
        """One request, read whole: parsed JSON for JSON answers, text otherwise (bytes with raw=True)."""
        attempt = 0
        while True:
            attempt += 1
            resp = self._open(method, path, retry_unsent_only=retry_unsent_only, **kw)
            try:
                payload = resp.read()
                ctype = resp.headers.get("Content-Type", "")
                status = resp.status
                headers = resp.headers
            except _CONNECTION_ERRORS as e:
                # The answer broke off mid-body: retry reads; never a POST that may have taken effect.
                if retry_unsent_only or method != "GET" or attempt > self.retries:
                    raise ServerUnreachable(self.url, _reason(e), attempt) from None
                self._sleep_backoff(attempt)
                continue
            finally:
                resp.close()
            self.last_status = status
            self.last_headers = headers
            if raw:
                return payload
            if "json" in ctype.lower() or (not ctype and payload[:1] in (b"{", b"[")):
                return json.loads(payload.decode("utf-8")) if payload.strip() else None
            return payload.decode("utf-8", "replace")

    # ------------------------------------------------------------------ jobs

    def submit_job(self, job: dict[str, Any], idempotency_key: str | None = None, label: str | None = None,
                   priority: int | None = None) -> dict[str, Any]:
        """POST /v1/jobs: validate and queue ``job``; returns the job (201, or 200 for an idempotent replay).

        Without ``idempotency_key`` a random one is sent, so that a retry after a lost connection cannot
        queue the job twice. ``label``/``priority`` override the job's own.
        """
        if not isinstance(job, dict):
            raise TypeError("job must be a dict (a job document as in schemas/)")
        if label is not None or priority is not None:
            job = dict(job)
            if label is not None:
                job["label"] = label
            if priority is not None:
                job["priority"] = priority
        key = idempotency_key or f"gmdem-client-{uuid.uuid4()}"
        # A POST with a key is safe to repeat: the server answers the same job again.
        return self._request("POST", "/v1/jobs", body=job, headers={"Idempotency-Key": key})

    def get_job(self, job: Any) -> dict[str, Any]:
        """GET /v1/jobs/{id}: status, progress, timestamps, attempts, parameters, summary or problem."""
        return self._request("GET", f"/v1/jobs/{_quote(job_id_of(job))}")

    def list_jobs(self, status: str | None = None, kind: str | None = None, label: str | None = None,
                  page_size: int | None = None, limit: int | None = None,
                  parent_id: str | None = None) -> Iterator[dict[str, Any]]:
        """GET /v1/jobs (newest first), following ``next_page_token`` until the end (or ``limit`` jobs);
        ``parent_id``: only that job's children (a sweep's or a calibration's runs)."""
        token = None
        n = 0
        while True:
            page = self._request("GET", "/v1/jobs", query={
                "status": status, "kind": kind, "label": label, "parent_id": parent_id, "page_size": page_size,
                "page_token": token})
            for j in page.get("jobs", []):
                yield j
                n += 1
                if limit is not None and n >= limit:
                    return
            token = page.get("next_page_token")
            if not token:
                return

    def cancel(self, job: Any) -> dict[str, Any]:
        """POST /v1/jobs/{id}:cancel: a queued job is cancelled now; a running one stops within ~1 s."""
        return self._request("POST", f"/v1/jobs/{_quote(job_id_of(job))}:cancel", body={})

    def result(self, job: Any) -> dict[str, Any]:
        """GET /v1/jobs/{id}/result: the summary of a succeeded job (Conflict while it has none)."""
        return self._request("GET", f"/v1/jobs/{_quote(job_id_of(job))}/result")

    def curve(self, job: Any, format: str = "json") -> Any:
        """GET /v1/jobs/{id}/curve: ``{"columns": [...], "rows": [[...]]}``, or the CSV text for format='csv'."""
        if format not in ("json", "csv"):
            raise ValueError("format must be 'json' or 'csv'")
        headers = {"Accept": "text/csv"} if format == "csv" else None
        out = self._request("GET", f"/v1/jobs/{_quote(job_id_of(job))}/curve", query={"format": format},
                            headers=headers)
        if format == "csv" and not isinstance(out, str):
            out = json.dumps(out)
        return out

    def artifacts(self, job: Any) -> list[dict[str, Any]]:
        """GET /v1/jobs/{id}/artifacts: ``[{name, size_bytes, content_type, href}]``."""
        out = self._request("GET", f"/v1/jobs/{_quote(job_id_of(job))}/artifacts")
        return out.get("artifacts", []) if isinstance(out, dict) else list(out or [])

    def download_artifact(self, job: Any, name: str, path: str | os.PathLike[str] | None = None,
                          chunk_size: int = 1 << 20) -> int:
        """GET /v1/jobs/{id}/artifacts/{name} streamed to ``path`` (a file, or a folder to put ``name`` in;
        default: ``name`` in the current folder). Written to a temporary file and renamed, so ``path`` is
        never half-written; checks Content-Length. Returns the number of bytes written."""
        dest = os.fspath(path) if path is not None else name
        if os.path.isdir(dest):
            dest = os.path.join(dest, os.path.basename(name))
        resp = self._open("GET", f"/v1/jobs/{_quote(job_id_of(job))}/artifacts/{_quote(name)}",
                          headers={"Accept": "*/*"}, timeout=max(self.timeout, 60.0))
        folder = os.path.dirname(os.path.abspath(dest))
        fd, tmp = tempfile.mkstemp(prefix=".gmdem-", suffix=".part", dir=folder)
        n = 0
        try:
            expected = resp.headers.get("Content-Length")
            with os.fdopen(fd, "wb") as f:
                while True:
                    try:
                        chunk = resp.read(chunk_size)
                    except _CONNECTION_ERRORS as e:
                        raise ServerUnreachable(self.url, f"download of {name} broke off: {_reason(e)}") from None
                    if not chunk:
                        break
                    f.write(chunk)
                    n += len(chunk)
            if expected is not None and expected.isdigit() and int(expected) != n:
                raise ServerUnreachable(self.url, f"download of {name} ended after {n} of {expected} bytes")
            os.replace(tmp, dest)
            tmp = None
        finally:
            resp.close()
            if tmp is not None and os.path.exists(tmp):
                os.unlink(tmp)
        return n

    # ------------------------------------------------------------------ events and waiting

    def events(self, job: Any, last_event_id: str | None = None, read_timeout: float = 120.0,
               reconnect: bool = True) -> Iterator[Event]:
        """GET /v1/jobs/{id}/events: Server-Sent Events (``status`` and ``progress``) until the job ends.

        Yields :class:`gmdem_client.sse.Event` (``.event``, ``.data``, ``.id``, ``.json()``). If the stream
        breaks before the job's terminal status event, it reconnects with Last-Event-ID (``reconnect``).
        """
        jid = job_id_of(job)
        last = last_event_id
        breaks = 0
        while True:
            headers = {"Accept": "text/event-stream", "Cache-Control": "no-cache"}
            if last is not None:
                headers["Last-Event-ID"] = last
            resp = self._open("GET", f"/v1/jobs/{_quote(jid)}/events", headers=headers, timeout=read_timeout)
            got = 0
            reason = "the server closed the stream before the job ended"
            try:
                for ev in parse_stream(resp):
                    got += 1
                    if ev.id is not None:
                        last = ev.id
                    yield ev
                    if ev.event == "status":
                        data = ev.json_or_none() or {}
                        if data.get("status") in TERMINAL_STATUSES:
                            return
            except _CONNECTION_ERRORS as e:
                reason = f"event stream broke off: {_reason(e)}"
                if not reconnect:
                    raise ServerUnreachable(self.url, reason) from None
            finally:
                resp.close()
            if not reconnect:
                return
            # Listen again from the last event seen; give up after `retries` connections with no event.
            breaks = 0 if got else breaks + 1
            if breaks > self.retries:
                raise ServerUnreachable(self.url, reason, breaks)
            if breaks:
                self._sleep_backoff(breaks)

    def wait(self, job: Any, progress: bool = True, timeout: float | None = None, poll_interval: float = 1.0,
             use_events: bool = True, raise_on_failure: bool = False, stream: Any = None,
             label: str | None = None) -> dict[str, Any]:
        """Wait until the job is succeeded, failed or cancelled; return the final job.

        Follows the job's event stream (or polls GET /v1/jobs/{id} every ``poll_interval`` s if events are
        unavailable). ``progress`` draws a bar on stderr (fraction, step, ETA) when stderr is a terminal and
        plain lines otherwise. ``timeout`` (s) raises :class:`WaitTimeout`; ``raise_on_failure`` raises
        :class:`JobFailed` for a failed or cancelled job.
        """
        jid = job_id_of(job)
        deadline = None if timeout is None else time.monotonic() + timeout
        # A UUID is long for a one-line bar: its first block names the job well enough there.
        short = jid.split("-")[0] if len(jid) > 16 and "-" in jid else jid
        bar = ProgressBar(label=label or f"job {short}", stream=stream) if progress else NullProgress()

        def remaining() -> float | None:
            return None if deadline is None else deadline - time.monotonic()

        current = self.get_job(jid)
        final: dict[str, Any] | None = None
        try:
            if current.get("status") in TERMINAL_STATUSES:
                final = current
            else:
                p = current.get("progress") or {}
                bar.update(fraction=p.get("fraction"), step=p.get("step"), status=current.get("status"),
                           message=p.get("message"), force=True, eta_s=p.get("eta_s"))
            if final is None and use_events:
                final = self._wait_events(jid, bar, remaining)
            while final is None:
                r = remaining()
                if r is not None and r <= 0:
                    raise WaitTimeout(jid, timeout or 0, current)
                time.sleep(poll_interval if r is None else max(0.0, min(poll_interval, r)))
                current = self.get_job(jid)
                p = current.get("progress") or {}
                bar.update(fraction=p.get("fraction"), step=p.get("step"), status=current.get("status"),
                           message=p.get("message"), eta_s=p.get("eta_s"))
                if current.get("status") in TERMINAL_STATUSES:
                    final = current
        except BaseException:
            bar.close()
            raise
        bar.close(final.get("status"))
        if raise_on_failure and final.get("status") != "succeeded":
            raise JobFailed(final)
        return final

    def _wait_events(self, jid: str, bar: Any, remaining: Any) -> dict[str, Any] | None:
        """Follow events until the job ends; None means "fall back to polling"."""
        last: str | None = None
        while True:
            r = remaining()
            if r is not None and r <= 0:
                raise WaitTimeout(jid, 0)
            read_timeout = 30.0 if r is None else max(0.5, min(30.0, r))
            try:
                for ev in self.events(jid, last_event_id=last, read_timeout=read_timeout, reconnect=False):
                    last = ev.id if ev.id is not None else last
                    data = ev.json_or_none() or {}
                    if ev.event == "progress":
                        bar.update(fraction=data.get("fraction"), step=data.get("step"),
                                   message=data.get("message"), status="running", eta_s=data.get("eta_s"))
                    elif ev.event == "status":
                        st = data.get("status")
                        if st in TERMINAL_STATUSES:
                            return self.get_job(jid)
                        bar.update(status=st, force=True)
                    r = remaining()
                    if r is not None and r <= 0:
                        raise WaitTimeout(jid, 0)
            except NotFound:
                # No event route on this server (or the job vanished): polling tells which.
                return None
            except ServerUnreachable:
                # A read timeout or a broken stream: check the job, then listen again from the last event.
                pass
            except ProblemError:
                return None
            j = self.get_job(jid)
            if j.get("status") in TERMINAL_STATUSES:
                return j

    # ------------------------------------------------------------------ parameter sets

    def create_parameter_set(self, name_or_doc: Any, parameters: dict[str, Any] | None = None,
                             description: str | None = None, source: str | None = None) -> dict[str, Any]:
        """POST /v1/parameter-sets: a new revision of a set. Pass a whole document ``{name, description?,
        source?, parameters}`` or its parts. Returns ``{name, revision, ...}``."""
        if isinstance(name_or_doc, dict):
            doc = dict(name_or_doc)
        else:
            doc = {"name": str(name_or_doc), "parameters": parameters if parameters is not None else {}}
            if description is not None:
                doc["description"] = description
            if source is not None:
                doc["source"] = source
        # Not repeated after a possibly delivered request: that would write two revisions.
        return self._request("POST", "/v1/parameter-sets", body=doc, retry_unsent_only=True)

    def list_parameter_sets(self) -> list[dict[str, Any]]:
        """GET /v1/parameter-sets: the latest revision of every set."""
        out = self._request("GET", "/v1/parameter-sets")
        return out.get("parameter_sets", []) if isinstance(out, dict) else list(out or [])

    def get_parameter_set(self, name: str, revision: int | None = None) -> dict[str, Any]:
        """GET /v1/parameter-sets/{name}[?revision=K] (latest revision without ``revision``)."""
        return self._request("GET", f"/v1/parameter-sets/{_quote(name)}", query={"revision": revision})

    # ------------------------------------------------------------------ measured datasets

    def datasets(self) -> list[dict[str, Any]]:
        """GET /v1/datasets: the latest revision of every dataset, ``[{name, revision, test_count, created_at,
        href}]`` (without the data)."""
        out = self._request("GET", "/v1/datasets")
        return out.get("datasets", []) if isinstance(out, dict) else list(out or [])

    def dataset(self, name: str, revision: int | None = None) -> dict[str, Any]:
        """GET /v1/datasets/{name}[?revision=K]: ``{name, revision, test_count, created_at, href, dataset}``;
        ``dataset`` is the document as posted (latest revision without ``revision``)."""
        return self._request("GET", f"/v1/datasets/{_quote(name)}", query={"revision": revision})

    def post_dataset(self, doc: dict[str, Any]) -> dict[str, Any]:
        """POST /v1/datasets: a new revision of ``doc["name"]`` (``last_status`` 201), or the latest revision
        unchanged when ``doc`` equals it (200). ``ValidationError`` lists one pointer per error."""
        if not isinstance(doc, dict):
            raise TypeError("doc must be a dict (a dataset document as in schemas/dataset.schema.json)")
        # Safe to repeat: the same document again writes no new revision.
        return self._request("POST", "/v1/datasets", body=doc)

    # ------------------------------------------------------------------ service

    def health(self) -> dict[str, Any]:
        """GET /v1/health (needs no token)."""
        return self._request("GET", "/v1/health")

    def openapi(self) -> dict[str, Any]:
        """GET /v1/openapi.json: the OpenAPI 3.1 document."""
        return self._request("GET", "/v1/openapi.json")

    def metrics(self) -> str:
        """GET /metrics: Prometheus text exposition."""
        out = self._request("GET", "/metrics", headers={"Accept": "text/plain"})
        return out if isinstance(out, str) else json.dumps(out)

    def job_kinds(self) -> set[str] | None:
        """The job kinds this server accepts, read from its OpenAPI document; None if it cannot be told."""
        try:
            doc = self.openapi()
        except ProblemError:
            return None
        kinds = kinds_in_openapi(doc)
        return kinds or None

    def has_kind(self, kind: str) -> bool | None:
        """Whether the server has job kind ``kind`` (True/False), or None when its OpenAPI does not say."""
        kinds = self.job_kinds()
        return None if kinds is None else kind in kinds


def kinds_in_openapi(doc: Any) -> set[str]:
    """Job kinds named in an OpenAPI document: every ``kind`` property's ``enum``/``const`` values, plus
    an ``x-gmdem-kinds`` list if the server publishes one."""
    found: set[str] = set()

    def walk(node: Any) -> None:
        if isinstance(node, dict):
            xk = node.get("x-gmdem-kinds") or node.get("x-job-kinds")
            if isinstance(xk, list):
                found.update(str(k) for k in xk)
            props = node.get("properties")
            if isinstance(props, dict) and isinstance(props.get("kind"), dict):
                k = props["kind"]
                if isinstance(k.get("enum"), list):
                    found.update(str(v) for v in k["enum"])
                if isinstance(k.get("const"), str):
                    found.add(k["const"])
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc)
    return found
