"""Client behaviour against a small in-process stub of the API (no gmdemd needed): pagination, typed
errors, no retry on HTTP errors, retry on connection errors, SSE following, downloads, progress lines."""

import contextlib
import io
import json
import os
import socket
import tempfile
import threading
import time
import unittest
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from urllib.parse import parse_qs, urlsplit

from gmdem_client import Client, Conflict, NotFound, ServerUnreachable, Unauthorized, ValidationError
from gmdem_client.cli import main as cli_main
from gmdem_client.progress import ProgressBar, format_duration
from gmdem_client.sweep import run_sweep


class Stub(BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    calls: list = []
    jobs = [{"id": f"j{i}", "kind": "tensile", "status": "succeeded", "label": "x"} for i in range(5)]
    artifact = os.urandom(300_000)
    token = None
    has_sweep = False

    def log_message(self, *a):
        pass

    def _send(self, status, body, ctype="application/json", extra=()):
        data = body if isinstance(body, bytes) else json.dumps(body).encode()
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(data)))
        for k, v in extra:
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(data)

    def _problem(self, status, title, detail="", errors=None):
        body = {"type": "urn:gmdem:problem:x", "title": title, "status": status, "detail": detail}
        if errors is not None:
            body["errors"] = errors
        self._send(status, body, "application/problem+json")

    def do_GET(self):
        self._route("GET")

    def do_POST(self):
        self._route("POST")

    def _route(self, method):
        u = urlsplit(self.path)
        q = {k: v[0] for k, v in parse_qs(u.query).items()}
        length = int(self.headers.get("Content-Length") or 0)
        body = self.rfile.read(length) if length else b""
        Stub.calls.append((method, u.path, q, dict(self.headers), body))
        if Stub.token and self.headers.get("Authorization") != f"Bearer {Stub.token}":
            return self._problem(401, "Unauthorized", "a bearer token is required")
        p = u.path
        if method == "GET" and p == "/v1/jobs":
            size = int(q.get("page_size", 2))
            start = int(q["page_token"][1:]) if "page_token" in q else 0
            page = Stub.jobs[start:start + size]
            nxt = f"p{start + size}" if start + size < len(Stub.jobs) else None
            return self._send(200, {"jobs": page, "next_page_token": nxt})
        if method == "POST" and p == "/v1/jobs":
            doc = json.loads(body)
            if doc.get("kind") == "sweep" and Stub.has_sweep:
                return self._send(201, {"id": "jsweep", "status": "queued", "kind": "sweep"})
            if doc.get("kind") != "tensile":
                return self._problem(422, "Invalid", "see errors", [{"pointer": "/kind", "message": "unknown kind"}])
            return self._send(201, {"id": "jnew", "status": "queued", "kind": "tensile"},
                              extra=[("Location", "/v1/jobs/jnew")])
        if method == "GET" and p == "/v1/openapi.json" and Stub.has_sweep:
            return self._send(200, {"openapi": "3.1.0", "paths": {}, "components": {"schemas": {
                "Job": {"properties": {"kind": {"enum": ["tensile", "puncture", "sweep"]}}}}}})
        if method == "GET" and p == "/v1/jobs/jsweep":
            return self._send(200, {"id": "jsweep", "status": "succeeded", "kind": "sweep",
                                    "children": ["jnew", "jnew"]})
        if method == "GET" and p == "/v1/jobs/jsweep/result":
            return self._send(200, {"table": {"columns": ["x", "peak_force_N"], "rows": [[1, 2.0], [2, 4.0]]}})
        if method == "GET" and p == "/v1/jobs/jsweep/events":
            return self._send(200, b'id: 1\nevent: status\ndata: {"status":"succeeded"}\n\n', "text/event-stream")
        if method == "GET" and p == "/v1/jobs/boom":
            return self._problem(500, "Internal", "kaboom")
        if method == "GET" and p == "/v1/jobs/jnew":
            return self._send(200, {"id": "jnew", "status": "succeeded", "kind": "tensile",
                                    "progress": {"fraction": 1.0, "step": 30}})
        if method == "GET" and p == "/v1/jobs/jrun":
            return self._send(200, {"id": "jrun", "status": "running", "progress": {"fraction": 0.1, "step": 1}}
                              if not getattr(Stub, "jrun_done", False) else {"id": "jrun", "status": "succeeded"})
        if method == "GET" and p == "/v1/jobs/jrun/events":
            text = ('id: 1\nevent: status\ndata: {"status":"running"}\n\n: keep-alive\n\n'
                    'id: 2\nevent: progress\ndata: {"fraction":0.5,"step":10,"message":"m"}\n\n'
                    'id: 3\nevent: status\ndata: {"status":"succeeded"}\n\n')
            Stub.jrun_done = True
            return self._send(200, text.encode(), "text/event-stream")
        if method == "GET" and p == "/v1/jobs/jnew/result":
            return self._problem(409, "No result yet", "job jnew is queued")
        if method == "GET" and p == "/v1/jobs/jnew/artifacts/result.h5":
            return self._send(200, Stub.artifact, "application/x-hdf5")
        if method == "GET" and p == "/v1/jobs/jnew/curve":
            if q.get("format") == "csv":
                return self._send(200, b"a,b\n1,2\n", "text/csv; charset=utf-8")
            return self._send(200, {"columns": ["a", "b"], "rows": [[1, 2]]})
        if method == "GET" and p == "/v1/health":
            return self._send(200, {"status": "ok"})
        if method == "GET" and p == "/metrics":
            return self._send(200, b"gmdem_jobs 1\n", "text/plain; version=0.0.4")
        return self._problem(404, "Not found", f"no route {p}")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StubClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Stub)
        cls.thread = threading.Thread(target=cls.httpd.serve_forever, daemon=True)
        cls.thread.start()
        cls.url = f"http://127.0.0.1:{cls.httpd.server_address[1]}"

    @classmethod
    def tearDownClass(cls):
        cls.httpd.shutdown()
        cls.httpd.server_close()

    def setUp(self):
        Stub.calls.clear()
        Stub.token = None
        Stub.jrun_done = False
        Stub.has_sweep = False
        self.c = Client(self.url, token=None, retries=2, backoff=0.01)

    def test_env_defaults(self):
        old = dict(os.environ)
        try:
            os.environ["GMDEM_URL"] = self.url + "/"
            os.environ["GMDEM_TOKEN"] = "s3cret"
            c = Client()
            self.assertEqual(c.url, self.url)
            self.assertNotIn("s3cret", repr(c))
            Stub.token = "s3cret"
            self.assertEqual(c.health()["status"], "ok")
        finally:
            os.environ.clear()
            os.environ.update(old)

    def test_pagination_follows_tokens(self):
        ids = [j["id"] for j in self.c.list_jobs(page_size=2)]
        self.assertEqual(ids, ["j0", "j1", "j2", "j3", "j4"])
        self.assertEqual([c[2].get("page_token") for c in Stub.calls], [None, "p2", "p4"])
        self.assertEqual(len(list(self.c.list_jobs(page_size=2, limit=3))), 3)

    def test_submit_sends_idempotency_key_and_maps_422(self):
        j = self.c.submit_job({"kind": "tensile"}, idempotency_key="k1")
        self.assertEqual(j["id"], "jnew")
        self.assertEqual(Stub.calls[-1][3].get("Idempotency-Key"), "k1")
        self.c.submit_job({"kind": "tensile"})
        self.assertTrue(Stub.calls[-1][3].get("Idempotency-Key", "").startswith("gmdem-client-"))
        with self.assertRaises(ValidationError) as cm:
            self.c.submit_job({"kind": "nope"})
        self.assertEqual(cm.exception.errors[0].pointer, "/kind")

    def test_http_errors_are_typed_and_never_retried(self):
        n = len(Stub.calls)
        with self.assertRaises(NotFound):
            self.c.get_job("missing")
        with self.assertRaises(Conflict):
            self.c.result("jnew")
        with self.assertRaises(Exception) as cm:
            self.c.get_job("boom")
        self.assertEqual(cm.exception.status, 500)
        self.assertEqual(len(Stub.calls) - n, 3)  # one request each
        Stub.token = "t"
        with self.assertRaises(Unauthorized):
            self.c.health()

    def test_connection_errors_retry_then_raise(self):
        c = Client(f"http://127.0.0.1:{free_port()}", retries=2, backoff=0.01)
        t = time.monotonic()
        with self.assertRaises(ServerUnreachable) as cm:
            c.health()
        self.assertEqual(cm.exception.attempts, 3)
        self.assertIn("refused", cm.exception.reason)
        self.assertLess(time.monotonic() - t, 5)

    def test_curve_and_metrics_and_download(self):
        self.assertEqual(self.c.curve("jnew"), {"columns": ["a", "b"], "rows": [[1, 2]]})
        self.assertEqual(self.c.curve("jnew", format="csv"), "a,b\n1,2\n")
        self.assertIn("gmdem_jobs", self.c.metrics())
        with tempfile.TemporaryDirectory() as d:
            n = self.c.download_artifact("jnew", "result.h5", d)
            self.assertEqual(n, len(Stub.artifact))
            with open(os.path.join(d, "result.h5"), "rb") as f:
                self.assertEqual(f.read(), Stub.artifact)
            self.assertEqual(os.listdir(d), ["result.h5"])  # no temporary left behind
            with self.assertRaises(NotFound):
                self.c.download_artifact("jnew", "nope.h5", os.path.join(d, "x"))
            self.assertEqual(os.listdir(d), ["result.h5"])

    def test_wait_follows_events(self):
        err = io.StringIO()
        final = self.c.wait("jrun", progress=True, stream=err)
        self.assertEqual(final["status"], "succeeded")
        self.assertTrue(any(c[1] == "/v1/jobs/jrun/events" for c in Stub.calls))
        self.assertIn("succeeded", err.getvalue())
        self.assertNotIn("\r", err.getvalue())  # not a tty: plain lines

    def test_events_generator(self):
        evs = list(self.c.events("jrun"))
        self.assertEqual([e.event for e in evs], ["status", "progress", "status"])
        self.assertEqual(evs[1].json()["step"], 10)

    def test_sweep_auto_without_server_kind_runs_children(self):
        sets = [("loading.max_strain", [0.1, 0.2])]
        res = run_sweep(self.c, {"kind": "tensile", "parameters": "p"}, sets, progress=False, poll_interval=0.01)
        self.assertEqual(res.mode, "client")
        posts = [json.loads(c[4]) for c in Stub.calls if c[0] == "POST" and c[1] == "/v1/jobs"]
        self.assertEqual([p["kind"] for p in posts], ["sweep", "tensile", "tensile"])
        self.assertEqual([p["loading"]["max_strain"] for p in posts[1:]], [0.1, 0.2])
        self.assertEqual(len(res.rows), 2)
        self.assertEqual(res.header[0], "loading.max_strain")

    def test_sweep_uses_server_kind_when_listed(self):
        Stub.has_sweep = True
        res = run_sweep(self.c, {"kind": "tensile"}, [("x", [1, 2])], progress=False)
        self.assertEqual(res.mode, "server")
        # A server-side sweep's rows all come from the sweep job itself: job_id names it.
        self.assertEqual(res.header, ["x", "peak_force_N", "job_id"])
        self.assertEqual([r[:2] for r in res.rows], [[1, 2.0], [2, 4.0]])
        self.assertEqual(len({r[2] for r in res.rows}), 1)
        posts = [json.loads(c[4]) for c in Stub.calls if c[0] == "POST"]
        self.assertEqual(posts, [{"kind": "sweep", "base": {"kind": "tensile"}, "overrides": [{"x": 1}, {"x": 2}]}])

    def test_cli_exit_codes(self):
        def run(*argv):
            out, err = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                rc = cli_main(["--url", self.url, *argv])
            return rc, out.getvalue(), err.getvalue()

        rc, out, _ = run("status", "jnew", "--json")
        self.assertEqual((rc, json.loads(out)["id"]), (0, "jnew"))
        rc, _, err = run("status", "missing")
        self.assertEqual(rc, 2)
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump({"kind": "nope"}, f)
        try:
            rc, out, err = run("submit", f.name, "--json")
            self.assertEqual(rc, 2)
            self.assertIn("/kind: unknown kind", err.splitlines())
            self.assertEqual(json.loads(out)["error"]["errors"][0]["pointer"], "/kind")
        finally:
            os.unlink(f.name)
        rc, _, err = run("submit", "/nonexistent/job.json")
        self.assertEqual(rc, 2)
        rc, _, err = run("--retries", "0", "--url", f"http://127.0.0.1:{free_port()}", "health")
        self.assertEqual(rc, 3)
        self.assertIn("cannot reach", err)


class ProgressBarTest(unittest.TestCase):
    def test_plain_lines_and_eta(self):
        t = [0.0]
        s = io.StringIO()
        bar = ProgressBar("job j", stream=s, tty=False, plain_interval=5, clock=lambda: t[0])
        bar.update(fraction=0.0, step=0, status="running")
        t[0] = 10
        bar.update(fraction=0.5, step=100)
        self.assertAlmostEqual(bar.eta(), 10.0)
        self.assertIn("ETA 0:10", bar.line())
        t[0] = 11
        bar.update(fraction=0.55)  # throttled: less than 5 s since the last line
        bar.close("succeeded")
        lines = s.getvalue().splitlines()
        self.assertEqual(len(lines), 3)
        self.assertIn("100.0%", lines[-1])
        self.assertIn("succeeded", lines[-1])

    def test_tty_redraws_in_place(self):
        s = io.StringIO()
        bar = ProgressBar("job j", stream=s, tty=True, tty_interval=0)
        bar.update(fraction=0.25, step=5, status="running")
        bar.close("succeeded")
        self.assertTrue(s.getvalue().startswith("\r"))
        self.assertIn("[######", s.getvalue())
        self.assertTrue(s.getvalue().endswith("\n"))

    def test_format_duration(self):
        self.assertEqual(format_duration(83), "1:23")
        self.assertEqual(format_duration(3725), "1:02:05")
        self.assertEqual(format_duration(None), "--:--")


if __name__ == "__main__":
    unittest.main()
