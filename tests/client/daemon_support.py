"""Start a real gmdemd for a test class: a free loopback port, a temporary --data-dir, wait for /v1/health,
terminate (then kill) in tearDownClass. ``GMDEMD`` names the binary; without it the tests skip."""

from __future__ import annotations

import copy
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLIENT_DIR = os.path.join(REPO, "client")
EXAMPLES = os.path.join(REPO, "schemas", "examples")


def gmdemd_path() -> str | None:
    p = os.environ.get("GMDEMD")
    return p if p and os.path.isfile(p) and os.access(p, os.X_OK) else None


def skip_reason() -> str:
    p = os.environ.get("GMDEMD")
    if not p:
        return "GMDEMD is not set: set it to the gmdemd binary (ctest sets it) to run the client against a real daemon"
    return f"GMDEMD={p} is not an executable file: build it first (cmake --build BUILD --target gmdemd)"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def example(name: str) -> dict:
    with open(os.path.join(EXAMPLES, name), encoding="utf-8") as f:
        return json.load(f)


def tiny_tensile(label: str = "client test: tiny tensile") -> dict:
    """tensile-small.json shrunk further so a run takes about a second."""
    job = copy.deepcopy(example("tensile-small.json"))
    job["label"] = label
    job["specimen"].update({"width_mm": 1.5, "length_mm": 6})
    job["loading"]["max_strain"] = 0.1
    return job


def long_tensile(label: str = "client test: long tensile (cancelled)") -> dict:
    """A job that runs long enough to be cancelled while it runs (the paper's 1-layer specimen)."""
    job = copy.deepcopy(example("paper-tensile-1layer.json"))
    job["label"] = label
    return job


class DaemonTestCase(unittest.TestCase):
    """Base class: ``cls.url`` is a running gmdemd's base URL; its stderr goes to ``cls.log_path``."""

    workers = 2
    extra_args: list[str] = []
    proc: subprocess.Popen | None = None

    @classmethod
    def setUpClass(cls):
        binary = gmdemd_path()
        if binary is None:
            raise unittest.SkipTest(skip_reason())
        cls.tmp = tempfile.mkdtemp(prefix="gmdem-client-test-")
        cls.data_dir = os.path.join(cls.tmp, "var")
        cls.log_path = os.path.join(cls.tmp, "gmdemd.log")
        cls.port = free_port()
        cls.url = f"http://127.0.0.1:{cls.port}"
        cmd = [binary, "--listen", f"127.0.0.1:{cls.port}", "--data-dir", cls.data_dir,
               "--workers", str(cls.workers), *cls.extra_args]
        cls._log = open(cls.log_path, "wb")
        env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
        cls.proc = subprocess.Popen(cmd, stdout=cls._log, stderr=subprocess.STDOUT, env=env)
        deadline = time.monotonic() + 30
        while True:
            if cls.proc.poll() is not None:
                cls._stop()
                raise RuntimeError(f"gmdemd exited with {cls.proc.returncode} at start:\n{cls.log_tail()}")
            try:
                with urllib.request.urlopen(cls.url + "/v1/health", timeout=1) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                cls._stop()
                raise RuntimeError(f"gmdemd did not answer /v1/health within 30 s:\n{cls.log_tail()}")
            time.sleep(0.05)

    @classmethod
    def log_tail(cls, n: int = 4000) -> str:
        try:
            with open(cls.log_path, "rb") as f:
                return f.read()[-n:].decode("utf-8", "replace")
        except OSError:
            return "(no log)"

    @classmethod
    def _stop(cls):
        p = cls.proc
        if p is not None and p.poll() is None:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=5)
        if getattr(cls, "_log", None):
            cls._log.close()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def tearDownClass(cls):
        cls._stop()

    def cli(self, *argv: str, url: str | None = None, timeout: float = 120, input: str | None = None,
            cwd: str | None = None) -> subprocess.CompletedProcess:
        """Run ``python3 -m gmdem_client --url URL ARGV...`` in a subprocess."""
        env = dict(os.environ)
        env["PYTHONPATH"] = CLIENT_DIR + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        env.pop("GMDEM_TOKEN", None)
        return subprocess.run([sys.executable, "-m", "gmdem_client", "--url", url or self.url, *argv],
                              capture_output=True, text=True, timeout=timeout, env=env, input=input, cwd=cwd)
