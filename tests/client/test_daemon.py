"""End to end: the client and its CLI against a real gmdemd (GMDEMD), started per class."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
import time
import unittest

from gmdem_client import Client, Conflict, NotFound, Unauthorized, ValidationError
from gmdem_client.sweep import run_sweep

from .daemon_support import DaemonTestCase, free_port, long_tensile, tiny_tensile

SUMMARY_KEYS = ["peak_force_N", "yield_strength_kN_per_m", "elongation_at_yield", "secant_modulus_MPa",
                "initial_modulus_MPa", "broken_bonds", "steps", "wall_seconds"]


class ClientAgainstDaemonTest(DaemonTestCase):
    job: dict = {}

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.c = Client(cls.url, token=None, retries=1, backoff=0.05)
        # One tiny job that most tests read from.
        submitted = cls.c.submit_job(tiny_tensile())
        cls.job = cls.c.wait(submitted, progress=False, timeout=120)

    def need_job(self):
        """The class's tiny job, which must have succeeded."""
        self.assertEqual(self.job.get("status"), "succeeded", f"{self.job}\n{self.log_tail()}")
        return self.job

    def test_health_openapi_metrics(self):
        self.assertEqual(self.c.health().get("status"), "ok")
        doc = self.c.openapi()
        self.assertTrue(str(doc.get("openapi", "")).startswith("3."))
        self.assertIn("/v1/jobs", doc.get("paths", {}))
        kinds = self.c.job_kinds()
        if kinds is not None:  # None: the document names its kinds only behind external $refs
            self.assertTrue({"tensile", "puncture"} <= kinds, kinds)
        self.assertIn("gmdem", self.c.metrics())

    def test_job_and_result_fields(self):
        self.need_job()
        j = self.c.get_job(self.job["id"])
        for k in ("id", "kind", "status", "progress", "created_at", "started_at", "finished_at", "attempts",
                  "engine_version", "parameters"):
            self.assertIn(k, j)
        self.assertEqual(j["parameters"].get("set"), "meidani2017-hdpe")
        self.assertGreaterEqual(j["parameters"].get("revision") or 0, 1)
        r = self.c.result(self.job["id"])
        for k in SUMMARY_KEYS:
            self.assertIn(k, r)
        self.assertGreater(r["peak_force_N"], 0)
        self.assertGreater(r["steps"], 0)

    def test_curve_json_and_csv_agree(self):
        self.need_job()
        cj = self.c.curve(self.job["id"])
        text = self.c.curve(self.job["id"], format="csv")
        rows = list(csv.reader(io.StringIO(text)))
        self.assertEqual(rows[0], cj["columns"])
        self.assertEqual(len(rows) - 1, len(cj["rows"]))
        self.assertGreater(len(cj["rows"]), 5)
        fi = cj["columns"].index("force_N")
        for a, b in zip(cj["rows"], rows[1:]):
            self.assertTrue(math.isclose(float(b[fi]), a[fi], rel_tol=1e-9, abs_tol=1e-300))

    def test_artifacts_and_download(self):
        self.need_job()
        arts = {a["name"]: a for a in self.c.artifacts(self.job["id"])}
        self.assertIn("result.h5", arts)
        with tempfile.TemporaryDirectory() as d:
            dest = os.path.join(d, "r.h5")
            n = self.c.download_artifact(self.job["id"], "result.h5", dest)
            self.assertEqual(n, arts["result.h5"]["size_bytes"])
            self.assertEqual(os.path.getsize(dest), n)
            with open(dest, "rb") as f:
                self.assertEqual(f.read(8), b"\x89HDF\r\n\x1a\n")
        with self.assertRaises(NotFound):
            self.c.download_artifact(self.job["id"], "nope.h5", os.path.join(tempfile.gettempdir(), "x"))

    def test_validation_error_has_pointers(self):
        bad = tiny_tensile()
        bad["specimen"]["colour"] = "blue"
        bad["loading"]["numerical_speed_mm_s"] = 0
        with self.assertRaises(ValidationError) as cm:
            self.c.submit_job(bad)
        e = cm.exception
        self.assertIn(e.status, (400, 422))
        pointers = {fe.pointer for fe in e.errors}
        self.assertIn("/specimen/colour", pointers, e.errors)
        with self.assertRaises(ValidationError):
            self.c.submit_job({"kind": "tensile", "parameters": "no-such-set", "specimen": {"shape": "rectangle"}})

    def test_unknown_job_is_not_found(self):
        for jid in ("no-such-job", "j" + "0" * 20):
            with self.assertRaises(NotFound):
                self.c.get_job(jid)
        with self.assertRaises(NotFound):
            self.c.cancel("no-such-job")

    def test_idempotency_and_list(self):
        job = tiny_tensile(label=f"idem {time.time()}")
        job["priority"] = -5
        a = self.c.submit_job(job, idempotency_key="client-test-idem-1")
        b = self.c.submit_job(job, idempotency_key="client-test-idem-1")
        self.assertEqual(a["id"], b["id"])
        other = dict(job, label=job["label"] + " changed")
        with self.assertRaises(ValidationError):  # same key, different body: 422
            self.c.submit_job(other, idempotency_key="client-test-idem-1")
        listed = [j["id"] for j in self.c.list_jobs(page_size=1)]
        self.assertIn(a["id"], listed)
        self.assertIn(self.job["id"], listed)
        self.assertEqual(len(listed), len(set(listed)))
        self.assertEqual([j["id"] for j in self.c.list_jobs(label=job["label"])], [a["id"]])
        self.assertTrue(all(j["status"] == "succeeded" for j in self.c.list_jobs(status="succeeded")))
        self.c.wait(a, progress=False, timeout=120)

    def test_cancel(self):
        j = self.c.submit_job(long_tensile())
        c = self.c.cancel(j)
        self.assertIn(c["status"], ("queued", "running", "cancelled"))
        final = self.c.wait(j, progress=False, timeout=30)
        self.assertEqual(final["status"], "cancelled")
        with self.assertRaises(Conflict):
            self.c.result(j)
        with self.assertRaises(Conflict):
            self.c.cancel(j)

    def test_events_parse(self):
        self.need_job()
        evs = list(self.c.events(self.job["id"], read_timeout=30))
        self.assertGreaterEqual(len(evs), 2)
        self.assertEqual(evs[-1].event, "status")
        self.assertEqual(evs[-1].json()["status"], "succeeded")
        types = {e.event for e in evs}
        self.assertIn("status", types)
        for e in evs:
            self.assertIsInstance(e.json(), dict)
        ids = [int(e.id) for e in evs if e.id is not None]
        self.assertEqual(ids, sorted(ids))
        # Resume after the first event: the rest only.
        if ids:
            rest = list(self.c.events(self.job["id"], last_event_id=str(ids[0]), read_timeout=30))
            self.assertEqual(len(rest), len(evs) - 1)

    def test_wait_with_events_and_polling(self):
        j = self.c.submit_job(tiny_tensile("client test: wait"))
        err = io.StringIO()
        final = self.c.wait(j, progress=True, stream=err, timeout=120)
        self.assertEqual(final["status"], "succeeded")
        self.assertIn("succeeded", err.getvalue())
        again = self.c.wait(j, progress=False, use_events=False, timeout=10)
        self.assertEqual(again["status"], "succeeded")

    def test_parameter_sets(self):
        sets = {s["name"]: s for s in self.c.list_parameter_sets()}
        self.assertIn("meidani2017-hdpe", sets)
        base = self.c.get_parameter_set("meidani2017-hdpe", revision=1)
        params = dict(base["parameters"], normal_cohesion_Pa=2e9)
        a = self.c.create_parameter_set("client-test-set", params, description="test")
        b = self.c.create_parameter_set({"name": "client-test-set", "parameters": params})
        self.assertEqual(b["revision"], a["revision"] + 1)
        self.assertEqual(self.c.get_parameter_set("client-test-set")["revision"], b["revision"])
        self.assertEqual(self.c.get_parameter_set("client-test-set", revision=a["revision"])["revision"], a["revision"])
        with self.assertRaises(NotFound):
            self.c.get_parameter_set("client-test-set", revision=99)
        with self.assertRaises(ValidationError):
            self.c.create_parameter_set("Bad Name!", params)

    def test_sweep_client_side(self):
        # Low enough that both peak before max_strain 0.1 (1e9 would still be loading at 0.1).
        sets = [("parameters.overrides.normal_cohesion_Pa", [2.5e8, 5e8]),
                ("parameters.overrides.shear_cohesion_Pa", [2.5e8, 5e8])]
        res = run_sweep(self.c, tiny_tensile("client test: sweep"), sets, progress=False, mode="client",
                        poll_interval=0.2, timeout=180)
        self.assertEqual(len(res.rows), 2)
        recs = res.records()
        self.assertEqual([r["status"] for r in recs], ["succeeded", "succeeded"])
        self.assertEqual([r["parameters.overrides.normal_cohesion_Pa"] for r in recs], [2.5e8, 5e8])
        # Twice the cohesion, (about) twice the peak force of a brittle bond network (the paper's figure 7).
        ratio = recs[1]["peak_force_N"] / recs[0]["peak_force_N"]
        self.assertGreater(ratio, 1.6)
        self.assertLess(ratio, 2.4)
        for r in recs:
            j = self.c.get_job(r["job_id"])
            self.assertEqual(j["job"]["parameters"]["overrides"]["normal_cohesion_Pa"],
                             r["parameters.overrides.normal_cohesion_Pa"])


class CliAgainstDaemonTest(DaemonTestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.jobfile = os.path.join(self.tmp.name, "job.json")
        with open(self.jobfile, "w") as f:
            json.dump(tiny_tensile("cli test"), f)

    def test_submit_wait_result_curve_artifacts_plot(self):
        p = self.cli("submit", self.jobfile, "--wait", "--no-progress", "--json", "--label", "cli test 0")
        self.assertEqual(p.returncode, 0, p.stderr + self.log_tail())
        job = json.loads(p.stdout)
        self.assertEqual(job["status"], "succeeded")
        self.assertEqual(job["label"], "cli test 0")
        jid = job["id"]
        p = self.cli("result", jid, "--json")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("peak_force_N", json.loads(p.stdout))
        p = self.cli("status", jid)
        self.assertEqual(p.returncode, 0)
        self.assertIn("succeeded", p.stdout)
        out_csv = os.path.join(self.tmp.name, "c.csv")
        p = self.cli("curve", jid, "--csv", "-o", out_csv)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(out_csv) as f:
            self.assertIn("force_N", f.readline())
        p = self.cli("artifacts", jid, "--json")
        names = [a["name"] for a in json.loads(p.stdout)["artifacts"]]
        self.assertIn("result.h5", names)
        dest = os.path.join(self.tmp.name, "result.h5")
        p = self.cli("artifacts", jid, "--download", "result.h5", "-o", dest, "--json")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(json.loads(p.stdout)["size_bytes"], os.path.getsize(dest))
        png = os.path.join(self.tmp.name, "curve.png")
        p = self.cli("plot", jid, "-o", png, "--json")
        self.assertEqual(p.returncode, 0, p.stderr)
        out = json.loads(p.stdout)
        if out.get("png"):
            with open(png, "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        else:
            self.assertTrue(os.path.exists(out["csv"]))
        p = self.cli("list", "--label", "cli test 0", "--json")
        self.assertEqual([j["id"] for j in json.loads(p.stdout)["jobs"]], [jid])
        p = self.cli("params", "get", "meidani2017-hdpe", "--revision", "1", "--json")
        self.assertEqual(json.loads(p.stdout)["name"], "meidani2017-hdpe")

    def test_exit_code_2_validation(self):
        bad = tiny_tensile()
        bad["specimen"]["colour"] = "blue"
        path = os.path.join(self.tmp.name, "bad.json")
        with open(path, "w") as f:
            json.dump(bad, f)
        p = self.cli("submit", path)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertTrue(any(line.startswith("/specimen/colour: ") for line in p.stderr.splitlines()), p.stderr)
        self.assertEqual(self.cli("status", "no-such-job").returncode, 2)
        self.assertEqual(self.cli("sweep", self.jobfile, "--set", "nonsense").returncode, 2)
        self.assertEqual(self.cli("submit").returncode, 2)

    def test_exit_code_1_cancelled(self):
        path = os.path.join(self.tmp.name, "long.json")
        with open(path, "w") as f:
            json.dump(long_tensile(), f)
        p = self.cli("submit", path, "--json")
        self.assertEqual(p.returncode, 0, p.stderr)
        jid = json.loads(p.stdout)["id"]
        self.assertEqual(self.cli("cancel", jid).returncode, 0)
        p = self.cli("wait", jid, "--no-progress")
        self.assertEqual(p.returncode, 1, p.stdout + p.stderr)
        self.assertIn("cancelled", p.stdout)
        self.assertEqual(self.cli("result", jid).returncode, 1)

    def test_exit_code_3_unreachable(self):
        p = self.cli("--retries", "1", "status", "x", url=f"http://127.0.0.1:{free_port()}")
        self.assertEqual(p.returncode, 3, p.stderr)
        self.assertIn("cannot reach", p.stderr)

    def test_sweep_writes_one_row_per_child(self):
        table = os.path.join(self.tmp.name, "table.csv")
        p = self.cli("sweep", self.jobfile, "--set", "parameters.overrides.particle_modulus_Pa=1.5e9,3e9,6e9",
                     "--no-progress", "-o", table, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr + self.log_tail())
        with open(table) as f:
            recs = list(csv.DictReader(f))
        self.assertEqual(len(recs), 3)
        for col in ("parameters.overrides.particle_modulus_Pa", "peak_force_N", "secant_modulus_MPa", "job_id",
                    "status"):
            self.assertIn(col, recs[0])
        self.assertEqual([r["status"] for r in recs], ["succeeded"] * 3)
        mod = [float(r["initial_modulus_MPa"] or r["secant_modulus_MPa"]) for r in recs]
        self.assertLess(mod[0], mod[1])
        self.assertLess(mod[1], mod[2])
        # Server-side, each row is a child job of the sweep: listed by parent (client and CLI).
        c = Client(self.url, token=None, retries=1)
        kids = {r["job_id"]: c.get_job(r["job_id"]) for r in recs}
        self.assertEqual(len(kids), 3)
        parents = {k.get("parent_id") for k in kids.values()}
        self.assertEqual(len(parents), 1, kids)
        parent = parents.pop()
        self.assertIsNotNone(parent)
        self.assertEqual({j["id"] for j in c.list_jobs(parent_id=parent)}, set(kids))
        p = self.cli("--json", "list", "--parent", parent)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual({j["id"] for j in json.loads(p.stdout)["jobs"]}, set(kids))


if __name__ == "__main__":
    unittest.main()


class TokenProtectedDaemonTest(DaemonTestCase):
    """--token-file: every route but /v1/health needs the bearer token; the client sends GMDEM_TOKEN."""

    workers = 0  # queue only: nothing needs to run here
    token = "client-test-token-0123456789"

    @classmethod
    def setUpClass(cls):
        cls._token_dir = tempfile.mkdtemp(prefix="gmdem-client-token-")
        path = os.path.join(cls._token_dir, "token")
        with open(path, "w") as f:
            f.write(cls.token + "\n")
        cls.extra_args = ["--token-file", path]
        super().setUpClass()

    @classmethod
    def tearDownClass(cls):
        super().tearDownClass()
        import shutil

        shutil.rmtree(cls._token_dir, ignore_errors=True)

    def test_token_required_and_sent(self):
        anon = Client(self.url, token=None, retries=0)
        self.assertEqual(anon.health()["status"], "ok")
        with self.assertRaises(Unauthorized):
            anon.list_parameter_sets()
        with self.assertRaises(Unauthorized):
            Client(self.url, token="wrong", retries=0).list_parameter_sets()
        old = os.environ.get("GMDEM_TOKEN")
        os.environ["GMDEM_TOKEN"] = self.token
        try:
            c = Client(self.url, retries=0)
            self.assertIn("meidani2017-hdpe", [s["name"] for s in c.list_parameter_sets()])
            self.assertNotIn(self.token, repr(c))
        finally:
            if old is None:
                os.environ.pop("GMDEM_TOKEN", None)
            else:
                os.environ["GMDEM_TOKEN"] = old
        p = self.cli("params", "list")
        self.assertEqual(p.returncode, 2)
        self.assertIn("GMDEM_TOKEN", p.stderr)
        self.assertNotIn(self.token, p.stderr + p.stdout)
        p = self.cli("--token", self.token, "params", "list", "--json")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertNotIn(self.token, p.stderr + p.stdout)
