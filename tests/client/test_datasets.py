"""Measured datasets: the CSV import (no server needed), and the client and CLI against a real gmdemd."""

from __future__ import annotations

import json
import os
import tempfile
import unittest

from gmdem_client import Client, NotFound, ValidationError
from gmdem_client.dataset_csv import CsvImportError, build_dataset, read_curve_csv, test_from_csv

from .daemon_support import REPO, DaemonTestCase

SHIPPED = "meidani2017-layfield-hdpe"


def shipped() -> dict:
    with open(os.path.join(REPO, "schemas", "datasets", SHIPPED + ".json"), encoding="utf-8") as f:
        return json.load(f)


def write(folder: str, name: str, text: str) -> str:
    path = os.path.join(folder, name)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


class CsvImportTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_columns_in_either_order_are_stored_in_schema_order(self):
        p = write(self.d, "a.csv", "force_per_width_kN_per_m,strain\n0,0\n# comment\n\n15.5,0.05\n22,0.12\n")
        curve = read_curve_csv(p, "tensile")
        self.assertEqual(curve["columns"], ["strain", "force_per_width_kN_per_m"])
        self.assertEqual(curve["rows"], [[0.0, 0.0], [0.05, 15.5], [0.12, 22.0]])

    def test_bad_files_name_file_and_line(self):
        p = write(self.d, "b.csv", "strain,force_per_width_kN_per_m\n0,0\n0.1,x\n")
        with self.assertRaisesRegex(CsvImportError, r"b\.csv:3: not a number"):
            read_curve_csv(p, "tensile")
        p = write(self.d, "c.csv", "displacement_mm,force_N\n0,0\n1,2\n")
        with self.assertRaisesRegex(CsvImportError, r"c\.csv:1: a tensile curve's header"):
            read_curve_csv(p, "tensile")
        self.assertEqual(read_curve_csv(p, "puncture")["rows"], [[0.0, 0.0], [1.0, 2.0]])
        p = write(self.d, "d.csv", "strain,force_per_width_kN_per_m\n0,0,1\n")
        with self.assertRaisesRegex(CsvImportError, r"d\.csv:2: 3 values"):
            read_curve_csv(p, "tensile")
        p = write(self.d, "e.csv", "strain,force_per_width_kN_per_m\n0,0\n")
        with self.assertRaisesRegex(CsvImportError, "at least 2 rows"):
            read_curve_csv(p, "tensile")
        p = write(self.d, "f.csv", "strain,force_per_width_kN_per_m\n0,0\n1,inf\n")
        with self.assertRaisesRegex(CsvImportError, "finite"):
            read_curve_csv(p, "tensile")

    def test_sidecar_overrides_the_flags(self):
        write(self.d, "md-50.csv", "strain,force_per_width_kN_per_m\n0,0\n0.12,22\n")
        write(self.d, "xmd-500.csv", "strain,force_per_width_kN_per_m\n0,0\n0.1,25\n")
        write(self.d, "xmd-500.test.json", json.dumps({"speed_mm_min": 500, "direction": "XMD", "id": "x500",
                                                       "summary": {"yield_strength_kN_per_m": 25}}))
        defaults = {"kind": None, "standard": None, "speed_mm_min": 50, "temperature_C": 23, "direction": "MD",
                    "thickness_mm": None}
        doc = build_dataset("lab-a", {"polymer": "HDPE", "thickness_mm": 1.5, "description": None},
                            [os.path.join(self.d, "md-50.csv"), os.path.join(self.d, "xmd-500.csv")], defaults)
        self.assertEqual(doc["material"], {"polymer": "HDPE", "thickness_mm": 1.5})
        a, b = doc["tests"]
        self.assertEqual((a["id"], a["kind"], a["standard"], a["speed_mm_min"], a["direction"]),
                         ("md-50", "tensile", "ASTM-D6693-IV", 50, "MD"))
        self.assertEqual((b["id"], b["speed_mm_min"], b["direction"], b["temperature_C"]), ("x500", 500, "XMD", 23))
        self.assertEqual(b["summary"], {"yield_strength_kN_per_m": 25})
        self.assertNotIn("thickness_mm", a)

    def test_missing_conditions_and_duplicate_ids(self):
        p = write(self.d, "g.csv", "strain,force_per_width_kN_per_m\n0,0\n0.1,1\n")
        with self.assertRaisesRegex(CsvImportError, "no speed_mm_min"):
            test_from_csv(p, {"temperature_C": 23})
        sub = os.path.join(self.d, "sub")
        os.mkdir(sub)
        q = write(sub, "g.csv", "strain,force_per_width_kN_per_m\n0,0\n0.1,1\n")
        with self.assertRaisesRegex(CsvImportError, "already used"):
            build_dataset("x", {"polymer": "HDPE", "thickness_mm": 1}, [p, q], {"speed_mm_min": 50, "temperature_C": 23})


class DatasetsAgainstDaemonTest(DaemonTestCase):
    workers = 0  # nothing runs: datasets only

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.c = Client(cls.url, token=None, retries=1, backoff=0.05)

    def test_shipped_dataset_is_served(self):
        names = {d["name"]: d for d in self.c.datasets()}
        self.assertIn(SHIPPED, names)
        self.assertEqual(names[SHIPPED]["test_count"], 3)
        got = self.c.dataset(SHIPPED, revision=1)
        self.assertEqual(got["dataset"], shipped())
        with self.assertRaises(NotFound):
            self.c.dataset("no-such-dataset")

    def test_post_new_revision_then_idempotent(self):
        doc = shipped()
        doc["name"] = "client-test-revisions"
        first = self.c.post_dataset(doc)
        self.assertEqual((self.c.last_status, first["revision"]), (201, 1))
        again = self.c.post_dataset(doc)
        self.assertEqual((self.c.last_status, again["revision"]), (200, 1))
        doc["notes"].append("second revision")
        second = self.c.post_dataset(doc)
        self.assertEqual((self.c.last_status, second["revision"]), (201, 2))
        self.assertEqual(self.c.dataset("client-test-revisions")["dataset"], doc)
        self.assertEqual(len(self.c.dataset("client-test-revisions", revision=1)["dataset"]["notes"]), 4)

    def test_bad_dataset_lists_pointers(self):
        doc = shipped()
        doc["name"] = "client-test-bad"
        doc["tests"][1]["id"] = doc["tests"][0]["id"]
        doc["tests"][2]["kind"] = "bend"
        with self.assertRaises(ValidationError) as cm:
            self.c.post_dataset(doc)
        pointers = {e.pointer for e in cm.exception.errors}
        self.assertEqual(pointers, {"/tests/1/id", "/tests/2/kind"}, cm.exception.errors)

    def test_cli_list_show_post_and_import(self):
        r = self.cli("datasets", "list")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(SHIPPED, r.stdout)
        r = self.cli("--json", "datasets", "show", SHIPPED)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(json.loads(r.stdout)["dataset"], shipped())
        r = self.cli("datasets", "show", SHIPPED)
        self.assertIn("puncture-0.3mm", r.stdout)
        self.assertEqual(self.cli("datasets", "show", "nope").returncode, 2)

        with tempfile.TemporaryDirectory() as d:
            bad = shipped()
            bad["tests"][0]["speed_mm_min"] = -5
            path = write(d, "bad.json", json.dumps(bad))
            r = self.cli("datasets", "post", path, "--name", "client-test-cli-bad")
            self.assertEqual(r.returncode, 2)
            self.assertIn("/tests/0/speed_mm_min: must be > 0", r.stderr)

            a = write(d, "md-1.csv", "strain,force_per_width_kN_per_m\n0,0\n0.06,16\n0.12,22\n0.2,18\n")
            b = write(d, "md-2.csv", "strain,force_per_width_kN_per_m\n0,0\n0.06,15.5\n0.12,21.5\n")
            p = write(d, "p-1.csv", "displacement_mm,force_N\n0,0\n5,300\n9,480\n")
            write(d, "p-1.test.json", json.dumps({"kind": "puncture", "speed_mm_min": 300, "direction": None}))
            args = ["datasets", "import", "--name", "client-test-import", "--polymer", "HDPE", "--thickness-mm", "1.5",
                    "--speed-mm-min", "50", "--temperature-C", "23", "--direction", "MD", a, b]
            r = self.cli(*args)  # no --post: printed only
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(len(json.loads(r.stdout)["tests"]), 2)
            with self.assertRaises(NotFound):
                self.c.dataset("client-test-import")
            r = self.cli(*args, "--post")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("revision 1", r.stdout)
            got = self.c.dataset("client-test-import")["dataset"]
            self.assertEqual([t["id"] for t in got["tests"]], ["md-1", "md-2"])
            self.assertEqual(got["tests"][0]["curve"]["rows"][2], [0.12, 22.0])
            # A puncture file beside tensile ones: its sidecar sets kind and speed; a null clears the direction.
            r = self.cli(*args, p, "--post")
            self.assertEqual(r.returncode, 0, r.stderr)
            got = self.c.dataset("client-test-import")
            self.assertEqual(got["revision"], 2)
            punct = got["dataset"]["tests"][2]
            self.assertEqual((punct["kind"], punct["standard"], punct["speed_mm_min"]), ("puncture", "ASTM-D4833", 300))
            self.assertNotIn("direction", punct)
            self.assertEqual(punct["curve"]["columns"], ["displacement_mm", "force_N"])
            # A file that is not a curve: exit 2 naming it, nothing posted.
            c = write(d, "broken.csv", "strain,force\n0,0\n")
            r = self.cli(*args, c, "--post")
            self.assertEqual(r.returncode, 2)
            self.assertIn("broken.csv:1", r.stderr)
            self.assertEqual(self.c.dataset("client-test-import")["revision"], 2)


if __name__ == "__main__":
    unittest.main()
