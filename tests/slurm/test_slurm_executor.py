"""gmdemd --executor slurm against a real single-node Slurm (tests/slurm/slurm-cluster starts it for this module
and stops it at the end): results equal to a local run, a sweep as wide as the node allows, cancel, and the
faults Slurm 22.05 is known for (a controller killed with -9 loses fresh jobs and reuses their ids; a daemon
killed with -9 leaves its Slurm jobs running). Run by ctest with GMDEMD, GMDEM_CLI and PYTHONPATH=client set."""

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

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(REPO, "client"))
from gmdem_client import Client  # noqa: E402

CLUSTER = os.path.join(REPO, "tests", "slurm", "slurm-cluster")
EXAMPLES = os.path.join(REPO, "schemas", "examples")
GMDEMD = os.environ.get("GMDEMD", "")
GMDEM = os.environ.get("GMDEM_CLI", "")
BASE = None  # the cluster's folder
TERMINAL = ("succeeded", "failed", "cancelled")


def skip_reason() -> str | None:
    if not (GMDEMD and os.access(GMDEMD, os.X_OK) and GMDEM and os.access(GMDEM, os.X_OK)):
        return "GMDEMD and GMDEM_CLI must name the built binaries (ctest sets them)"
    if os.geteuid() != 0:
        return "slurmd must run as root: run the Slurm tests as root"
    if not shutil.which("slurmctld") or not shutil.which("sbatch"):
        return "Slurm is not installed: scripts/install-deps installs slurmctld slurmd munge slurm-client"
    return None


def setUpModule():
    global BASE
    if skip_reason():
        return
    BASE = tempfile.mkdtemp(prefix="gmdem-slurm-")
    os.environ["SLURM_CONF"] = os.path.join(BASE, "slurm.conf")
    subprocess.run([CLUSTER, "start", BASE, "2"], check=True, timeout=60)


def tearDownModule():
    if BASE:
        subprocess.run([CLUSTER, "stop", BASE], timeout=60)
        shutil.rmtree(BASE, ignore_errors=True)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def tensile(label: str, speed_mm_s: float = 500, **changes) -> dict:
    with open(os.path.join(EXAMPLES, "tensile-small.json"), encoding="utf-8") as f:
        job = json.load(f)
    job["label"] = label
    job["loading"]["numerical_speed_mm_s"] = speed_mm_s
    job.update(changes)
    return job


def slurm_runs(name: str) -> list[dict]:
    """Every run of a Slurm job name the controller remembers or the jobcomp file recorded."""
    out = subprocess.run(["sacct", "-c", "-n", "-P", "-o", "JobIDRaw,JobName,State,Start,End", f"--name={name}"],
                         capture_output=True, text=True, timeout=30).stdout
    runs = []
    for line in out.splitlines():
        f = line.split("|")
        if len(f) >= 5 and f[1] == name:
            runs.append({"id": f[0], "state": f[2], "start": f[3], "end": f[4]})
    return runs


def ended_slurm_runs(name: str, timeout_s: float = 30) -> list[dict]:
    """slurm_runs once Slurm has recorded the end of every run of name: a worker commits its result (and the
    daemon reports the job done) a moment before slurmctld sees the batch job end and writes its record."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not any(line.split("|")[0] == name for line in live_slurm_jobs()):
            runs = slurm_runs(name)
            if all(r["end"] not in ("", "Unknown") for r in runs):
                return runs
        time.sleep(0.2)
    return slurm_runs(name)


def live_slurm_jobs() -> list[str]:
    out = subprocess.run(["squeue", "--me", "-h", "-o", "%j|%T"], capture_output=True, text=True, timeout=30).stdout
    return [l for l in out.splitlines() if l.strip()]


class Daemon:
    """One gmdemd --executor slurm with its data dir (the shared dir is the same folder: one machine)."""

    def __init__(self, data_dir: str, *extra: str, env: dict | None = None, executor: str = "slurm"):
        self.data_dir = data_dir
        self.extra = extra
        self.executor = executor
        self.env = dict(os.environ, **(env or {}))
        self.port = free_port()
        self.proc = None
        self.client = Client(f"http://127.0.0.1:{self.port}", retries=5)

    def start(self):
        os.makedirs(self.data_dir, exist_ok=True)
        self.log = open(os.path.join(self.data_dir, "gmdemd.log"), "ab")
        self.proc = subprocess.Popen(
            [GMDEMD, "--listen", f"127.0.0.1:{self.port}", "--data-dir", self.data_dir, "--schema-dir",
             os.path.join(REPO, "schemas"), "--executor", self.executor, "--worker-binary", GMDEM,
             *(["--slurm-poll-ms", "200"] if self.executor == "slurm" else ["--workers", "2"]), *self.extra],
            stdout=self.log, stderr=subprocess.STDOUT, env=self.env)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                self.client.health()
                return self
            except Exception:
                if self.proc.poll() is not None:
                    raise RuntimeError("gmdemd exited at start:\n" + self.log_tail())
                time.sleep(0.05)
        raise RuntimeError("gmdemd did not answer:\n" + self.log_tail())

    def log_tail(self) -> str:
        with open(os.path.join(self.data_dir, "gmdemd.log"), "rb") as f:
            return f.read()[-4000:].decode("utf-8", "replace")

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=10)
        self.log.close()

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc:
            self.log.close()

    def submit(self, job: dict) -> str:
        return self.client.submit_job(job)["id"]

    def wait(self, job_id: str, want=TERMINAL, timeout: float = 180) -> dict:
        deadline = time.monotonic() + timeout
        while True:
            job = self.client.get_job(job_id)
            if job["status"] in want or time.monotonic() > deadline:
                return job
            time.sleep(0.1)


@unittest.skipIf(skip_reason(), skip_reason() or "")
class SlurmExecutor(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="gmdem-slurm-daemon-")
        self.daemons = []

    def tearDown(self):
        if self._failed():
            self._print_slurm_state()
        for d in self.daemons:
            d.stop()
        # Nothing of this test may be left in Slurm for the next one.
        subprocess.run(["scancel", "--me"], timeout=30)
        deadline = time.monotonic() + 30
        while live_slurm_jobs() and time.monotonic() < deadline:
            time.sleep(0.1)
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _failed(self) -> bool:
        result = self._outcome.result
        mine = [t for t, _ in getattr(result, "failures", []) + getattr(result, "errors", [])]
        return any(t is self for t in mine) or any(e for _, e in getattr(self._outcome, "errors", []))

    def _print_slurm_state(self):
        """What Slurm and the daemons saw, for a case that failed: the cluster folder goes at the end."""
        out = [f"==== Slurm state after {self._testMethodName}"]
        for cmd in (["squeue", "-t", "all", "-o", "%i|%j|%T|%r|%V|%S"], ["sinfo", "-R"], ["scontrol", "show", "node"]):
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=30)
            out += ["$ " + " ".join(cmd), r.stdout + r.stderr]
        logs = [os.path.join(BASE, "log", f) for f in ("slurmctld.log", "slurmd.log")]
        for path in logs + [os.path.join(d.data_dir, "gmdemd.log") for d in self.daemons]:
            try:
                with open(path, encoding="utf-8", errors="replace") as f:
                    out += [f"---- last lines of {path}"] + f.read().splitlines()[-80:]
            except OSError as e:
                out.append(f"---- {path}: {e}")
        print("\n".join(out), file=sys.stderr, flush=True)

    def daemon(self, name: str, *extra: str, env: dict | None = None, executor: str = "slurm") -> Daemon:
        d = Daemon(os.path.join(self.tmp, name), *extra, env=env, executor=executor)
        self.daemons.append(d)
        return d.start()

    def test_a_tensile_job_through_slurm_gives_the_local_result_bit_for_bit(self):
        d = self.daemon("slurm")
        jid = d.submit(tensile("through slurm"))
        job = d.wait(jid)
        self.assertEqual(job["status"], "succeeded", job)
        # The same job with `gmdem run` on this machine.
        with open(os.path.join(self.tmp, "job.json"), "w") as f:
            json.dump(tensile("through slurm"), f)
        subprocess.run([GMDEM, "run", os.path.join(self.tmp, "job.json"), "--out", os.path.join(self.tmp, "local"),
                        "-q", "--threads", "1"], check=True, capture_output=True, env=dict(
                            os.environ, GMDEM_SCHEMA_DIR=os.path.join(REPO, "schemas")))
        with open(os.path.join(self.tmp, "local", "summary.json")) as f:
            local = json.load(f)
        remote = d.client.result(jid)
        for s in (local, remote):
            s.pop("wall_seconds")
        self.assertEqual(remote, local)
        with open(os.path.join(self.tmp, "local", "curve.csv")) as f:
            rows = [[float(x) for x in line.split(",")] for line in f.read().splitlines()[1:]]
        self.assertEqual(d.client.curve(jid)["rows"], rows)
        runs = ended_slurm_runs("gmdem-" + jid)
        self.assertEqual([r["state"] for r in runs], ["COMPLETED"], runs)

    def test_a_sweep_of_eight_children_runs_two_at_a_time_and_tabulates_like_a_local_one(self):
        with open(os.path.join(EXAMPLES, "sweep-small.json"), encoding="utf-8") as f:
            sweep = json.load(f)
        sweep["grid"] = {"parameters.overrides.particle_modulus_Pa": [1.5e9, 2e9, 2.5e9, 3e9, 3.5e9, 4e9, 4.5e9, 5e9]}
        sweep["base"]["loading"]["max_strain"] = 0.3
        # Children of a few seconds each: Slurm records start and end to the second.
        sweep["base"]["loading"]["numerical_speed_mm_s"] = 40
        d = self.daemon("slurm")
        jid = d.submit(sweep)
        job = d.wait(jid, timeout=300)
        self.assertEqual(job["status"], "succeeded", job)
        table = d.client.result(jid)["table"]
        self.assertEqual(len(table["rows"]), 8)
        # Two CPUs: at most two children at once, and at some moment two.
        children = [r[table["columns"].index("job_id")] for r in table["rows"]]
        spans = []
        for cid in children:
            runs = [r for r in ended_slurm_runs("gmdem-" + cid) if r["state"] == "COMPLETED"]
            self.assertEqual(len(runs), 1, runs)
            spans.append((runs[0]["start"], runs[0]["end"]))
        events = sorted([(s, 1) for s, _ in spans] + [(e, -1) for _, e in spans], key=lambda x: (x[0], x[1]))
        width = peak = 0
        for _, step in events:
            width += step
            peak = max(peak, width)
        self.assertEqual(peak, 2, spans)
        # The local executor's table (job ids and wall times aside).
        local = self.daemon("local", executor="local")
        lid = local.submit(sweep)
        self.assertEqual(local.wait(lid, timeout=300)["status"], "succeeded")
        ltable = local.client.result(lid)["table"]
        drop = [table["columns"].index(c) for c in ("job_id", "wall_seconds") if c in table["columns"]]
        strip = lambda t: [[v for i, v in enumerate(r) if i not in drop] for r in t["rows"]]
        self.assertEqual(strip(table), strip(ltable))

    def test_cancel_of_a_pending_and_of_a_running_slurm_job(self):
        d = self.daemon("slurm")
        # Three slow jobs on two CPUs: two run, one waits in Slurm's queue (which one is Slurm's choice: the
        # daemon submits them from several threads).
        ids = [d.submit(tensile(f"slow {i}", speed_mm_s=2)) for i in range(3)]
        deadline = time.monotonic() + 60
        running, pending = [], []
        while time.monotonic() < deadline:
            states = dict(line.split("|") for line in live_slurm_jobs())
            running = [j for j in ids if states.get("gmdem-" + j) == "RUNNING"]
            pending = [j for j in ids if states.get("gmdem-" + j) == "PENDING"]
            if len(running) == 2 and len(pending) == 1:
                break
            time.sleep(0.1)
        self.assertEqual((len(running), len(pending)), (2, 1), states)
        pending = pending[0]
        d.client.cancel(pending)
        d.client.cancel(running[0])
        self.assertEqual(d.wait(pending, timeout=30)["status"], "cancelled")
        self.assertEqual(d.wait(running[0], timeout=30)["status"], "cancelled")
        names = [line.split("|")[0] for line in live_slurm_jobs()]
        self.assertNotIn("gmdem-" + pending, names)
        self.assertNotIn("gmdem-" + running[0], names)
        self.assertIn("gmdem-" + running[1], names)

    def test_a_daemon_killed_with_9_reattaches_loses_nothing_and_runs_nothing_twice(self):
        data = os.path.join(self.tmp, "slurm")
        d = self.daemon("slurm")
        ids = [d.submit(tensile(f"reattach {i}", speed_mm_s=50 if i % 2 else 20)) for i in range(6)]
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and sum(1 for j in ids if d.client.get_job(j)["status"] == "running") < 2:
            time.sleep(0.1)
        d.kill9()
        self.daemons.remove(d)
        time.sleep(3)  # some Slurm jobs finish while no daemon watches
        again = Daemon(data)
        self.daemons.append(again)
        again.start()
        for j in ids:
            job = again.wait(j, timeout=240)
            self.assertEqual(job["status"], "succeeded", job)
            self.assertEqual(job["attempts"], 1, job)
            runs = ended_slurm_runs("gmdem-" + j)
            self.assertEqual(len(runs), 1, f"{j} ran {len(runs)} times: {runs}")

    def test_every_accepted_job_succeeds_when_slurmctld_is_killed_with_9_during_a_burst(self):
        # The crash must cost only this test's jobs. slurmctld saves its state up to 5 s late, so a kill -9
        # right after the previous test brings back that test's cancelled jobs: PENDING, or RUNNING on no
        # process and holding both CPUs for minutes. A normal restart first saves their ends.
        subprocess.run([CLUSTER, "restart-ctld", BASE], check=True, timeout=60)
        d = self.daemon("slurm")
        ids = []
        for i in range(10):
            ids.append(d.submit(tensile(f"burst {i}")))
            if i == 4:
                subprocess.run([CLUSTER, "kill-ctld", BASE], check=True, timeout=30)
        time.sleep(2)
        subprocess.run([CLUSTER, "start-ctld", BASE], check=True, timeout=60)
        for j in ids:
            job = d.wait(j, timeout=300)
            self.assertEqual(job["status"], "succeeded", job)

    def test_a_worker_that_crashes_under_slurm_fails_alone_naming_the_signal(self):
        d = self.daemon("slurm", env={"GMDEM_TEST_WORKER_FAULT": "segv", "GMDEM_TEST_WORKER_FAULT_LABEL": "crash-me"})
        crash = d.submit(tensile("crash-me"))
        fine = d.submit(tensile("fine"))
        job = d.wait(crash)
        self.assertEqual(job["status"], "failed", job)
        self.assertEqual(job["problem"]["type"], "urn:gmdem:problem:worker-crashed", job["problem"])
        self.assertIn("signal 11", job["problem"]["detail"])
        self.assertEqual(d.wait(fine)["status"], "succeeded")

    def test_jobs_over_their_memory_or_time_limit_fail_alone_with_that_reason(self):
        d = self.daemon("slurm", "--job-memory-mb", "400", "--job-timeout", "2",
                        env={"GMDEM_TEST_WORKER_FAULT": "alloc", "GMDEM_TEST_WORKER_FAULT_LABEL": "greedy"})
        greedy = d.submit(tensile("greedy"))
        slow = d.submit(tensile("slow", speed_mm_s=1))
        fine = d.submit(tensile("fine"))
        g = d.wait(greedy)
        self.assertEqual(g["status"], "failed", g)
        self.assertEqual(g["problem"]["type"], "urn:gmdem:problem:memory-limit", g["problem"])
        s = d.wait(slow)
        self.assertEqual(s["status"], "failed", s)
        self.assertEqual(s["problem"]["type"], "urn:gmdem:problem:time-limit", s["problem"])
        self.assertEqual(d.wait(fine)["status"], "succeeded")


if __name__ == "__main__":
    unittest.main()
