#!/usr/bin/env python3
"""The discrepancy analysis on the synthetic datasets (tests/synthetic), on the reduced strip: one row per case.

Usage: discrepancy_table.py [BUILD_DIR] [--families] [--only SUBSTRING]
  (default build/release; needs gmdem and gmdem_synthetic_datasets built; --only: the datasets whose name holds
  SUBSTRING, e.g. xmd)
docs/discrepancy.md's synthetic-data table is this script's output; with --families, the datasets of the three
generator families (tests/synthetic/hdpe_families.hpp) instead, for its "End to end" table.
"""
import json
import os
import subprocess
import sys
import tempfile

argv = sys.argv[1:]
only = argv.pop(argv.index("--only") + 1) if "--only" in argv[:-1] else ""
args = [a for a in argv if a not in ("--families", "--only")]
families = "--families" in argv
build = args[0] if args else "build/release"
gmdem = os.path.join(build, "engine", "gmdem")
writer = os.path.join(build, "tests", "gmdem_synthetic_datasets")
with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([writer, tmp] + (["--families"] if families else []), check=True, stdout=subprocess.DEVNULL)
    names = sorted(f[:-9] for f in os.listdir(tmp) if f.endswith(".job.json") and only in f)
    print(f"{'dataset':<30} {'named (kept)':<40} {'parameters':<44} {'held-out error':<16} {'unexplained':<24} runs  wall s")
    for name in names:
        out = os.path.join(tmp, name + ".out")
        p = subprocess.run([gmdem, "discrepancy", os.path.join(tmp, name + ".job.json"), "--out", out, "-q", "-j", "1"],
                           capture_output=True, text=True)
        if p.returncode != 0:
            print(f"{name:<30} FAILED: {p.stderr.strip()}")
            continue
        r = json.load(open(os.path.join(out, "result.json")))
        named = ", ".join(f["effect"] for f in r["findings"]) or "-"
        params = "; ".join(", ".join(f"{q['name']}={q['value']:.3g}" for q in f["parameters"]) for f in r["findings"]) or "-"
        ho = "; ".join(f"{f['heldout_error_before']:.3f}->{f['heldout_error_after']:.3f}" for f in r["findings"]
                       if f.get("heldout_error_before") is not None) or "-"
        unexpl = ", ".join(u["where"].get("region", u["where"].get("kind", "?")) for u in r["unexplained"]) or "-"
        print(f"{name:<30} {named:<40} {params:<44} {ho:<16} {unexpl:<24} {r['provenance']['runs']:>4}  "
              f"{r['provenance']['wall_seconds']:.1f}")
