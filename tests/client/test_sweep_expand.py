"""Sweep expansion, dotted paths and the CSV table (no server needed)."""

import csv
import io
import unittest

from gmdem_client.sweep import (
    METRICS,
    apply_overrides,
    child_jobs,
    csv_text,
    expand,
    parse_set,
    parse_value,
    rows_for_children,
    set_path,
    sweep_job,
    _table_from_server,
)

BASE = {"kind": "tensile", "label": "small", "parameters": "meidani2017-hdpe",
        "specimen": {"shape": "rectangle", "sphere_diameter_mm": 0.3},
        "numerics": {"snapshot_strains": [0.06]}}
CN = "parameters.overrides.normal_cohesion_Pa"
CS = "parameters.overrides.shear_cohesion_Pa"


class ParseSetTest(unittest.TestCase):
    def test_numbers_strings_and_json(self):
        self.assertEqual(parse_set(f"{CN}=5e8,1e9,2e9"), (CN, [5e8, 1e9, 2e9]))
        self.assertEqual(parse_set("specimen.shape=rectangle, astm-d6693-iv"),
                         ("specimen.shape", ["rectangle", "astm-d6693-iv"]))
        self.assertEqual(parse_set("numerics.snapshot_strains=[0.05,0.1],[]"),
                         ("numerics.snapshot_strains", [[0.05, 0.1], []]))
        self.assertEqual(parse_set('label="a,b",c'), ("label", ["a,b", "c"]))
        self.assertEqual(parse_value("true"), True)
        self.assertEqual(parse_value("3"), 3)

    def test_bad_specs(self):
        for bad in ["nopath", "=1,2", "a..b=1", "a=1,,2", "a="]:
            with self.assertRaises(ValueError, msg=bad):
                parse_set(bad)


class ExpandTest(unittest.TestCase):
    def test_zip_with_broadcast(self):
        pts = expand([(CN, [1, 2, 3]), (CS, [1, 2, 3]), ("loading.max_strain", [0.1])])
        self.assertEqual(len(pts), 3)
        self.assertEqual(pts[1], {CN: 2, CS: 2, "loading.max_strain": 0.1})

    def test_zip_length_mismatch(self):
        with self.assertRaisesRegex(ValueError, "same length"):
            expand([(CN, [1, 2]), (CS, [1, 2, 3])])

    def test_grid(self):
        pts = expand([("a", [1, 2]), ("b", ["x", "y", "z"])], grid=True)
        self.assertEqual(len(pts), 6)
        self.assertEqual(pts[0], {"a": 1, "b": "x"})
        self.assertEqual(pts[1], {"a": 1, "b": "y"})
        self.assertEqual(pts[-1], {"a": 2, "b": "z"})

    def test_empty_and_duplicate(self):
        with self.assertRaises(ValueError):
            expand([])
        with self.assertRaisesRegex(ValueError, "twice"):
            expand([("a", [1]), ("a", [2])])


class SetPathTest(unittest.TestCase):
    def test_nested_create(self):
        d = {}
        set_path(d, "loading.max_strain", 0.1)
        self.assertEqual(d, {"loading": {"max_strain": 0.1}})

    def test_set_name_becomes_set_with_overrides(self):
        job = apply_overrides(BASE, {CN: 5e8, CS: 5e8})
        self.assertEqual(job["parameters"], {"set": "meidani2017-hdpe",
                                             "overrides": {"normal_cohesion_Pa": 5e8, "shear_cohesion_Pa": 5e8}})
        self.assertEqual(BASE["parameters"], "meidani2017-hdpe")  # the base is not touched

    def test_existing_set_object_keeps_revision(self):
        d = {"parameters": {"set": "s", "revision": 2, "overrides": {"density_kg_m3": 900}}}
        set_path(d, CN, 1e9)
        self.assertEqual(d["parameters"], {"set": "s", "revision": 2,
                                           "overrides": {"density_kg_m3": 900, "normal_cohesion_Pa": 1e9}})

    def test_inline_parameters(self):
        d = {"parameters": {"inline": {"particle_modulus_Pa": 3e9}}}
        set_path(d, "parameters.overrides.particle_modulus_Pa", 6e9)
        self.assertEqual(d["parameters"], {"inline": {"particle_modulus_Pa": 6e9}})

    def test_list_index(self):
        d = {"numerics": {"snapshot_strains": [0.06]}}
        set_path(d, "numerics.snapshot_strains.0", 0.05)
        set_path(d, "numerics.snapshot_strains.1", 0.08)
        self.assertEqual(d["numerics"]["snapshot_strains"], [0.05, 0.08])
        with self.assertRaises(ValueError):
            set_path(d, "numerics.snapshot_strains.5", 1)

    def test_through_a_scalar_is_an_error(self):
        with self.assertRaisesRegex(ValueError, "not an object"):
            set_path({"kind": "tensile"}, "kind.x", 1)


class TableTest(unittest.TestCase):
    def test_child_labels(self):
        jobs = child_jobs(BASE, expand([(CN, [5e8, 1e9])]))
        self.assertEqual(jobs[0]["label"], "small [sweep 1/2: normal_cohesion_Pa=500000000.0]")
        self.assertEqual(jobs[1]["parameters"]["overrides"]["normal_cohesion_Pa"], 1e9)

    def test_rows_and_csv(self):
        points = expand([(CN, [5e8, 1e9])])
        done = [
            {"id": "j1", "status": "succeeded", "summary": {"peak_force_N": 12.5, "steps": 100, "wall_seconds": 0.1}},
            {"id": "j2", "status": "failed", "problem": {"detail": "x"}},
        ]
        header, rows = rows_for_children(points, done)
        self.assertEqual(header, [CN] + METRICS + ["job_id", "status"])
        text = csv_text(header, rows)
        recs = list(csv.DictReader(io.StringIO(text)))
        self.assertEqual(len(recs), 2)
        self.assertEqual(float(recs[0][CN]), 5e8)
        self.assertEqual(float(recs[0]["peak_force_N"]), 12.5)
        self.assertEqual(recs[0]["puncture_resistance_N"], "")
        self.assertEqual(recs[1]["status"], "failed")
        self.assertEqual(recs[1]["job_id"], "j2")

    def test_full_float_precision(self):
        text = csv_text(["x"], [[0.1 + 0.2]])
        self.assertEqual(float(text.splitlines()[1]), 0.1 + 0.2)

    def test_server_sweep_body(self):
        sets = [(CN, [1, 2]), (CS, [1, 2])]
        b = sweep_job(BASE, sets, grid=False)
        self.assertEqual(b["kind"], "sweep")
        self.assertEqual(b["base"], BASE)
        self.assertEqual(b["overrides"], [{CN: 1, CS: 1}, {CN: 2, CS: 2}])
        g = sweep_job(BASE, sets, grid=True)
        self.assertEqual(g["grid"], {CN: [1, 2], CS: [1, 2]})

    def test_server_table_shapes(self):
        self.assertEqual(_table_from_server({"columns": ["a"], "rows": [[1]]}), (["a"], [[1]]))
        self.assertEqual(_table_from_server({"table": {"columns": ["a"], "rows": [{"a": 1}]}}), (["a"], [[1]]))
        cols, rows = _table_from_server({"children": [{"job_id": "j", "overrides": {CN: 1}, "summary": {"steps": 3}}]})
        self.assertEqual(cols, ["job_id", CN, "steps"])
        self.assertEqual(rows, [["j", 1, 3]])
        self.assertIsNone(_table_from_server({"nothing": 1}))


if __name__ == "__main__":
    unittest.main()
