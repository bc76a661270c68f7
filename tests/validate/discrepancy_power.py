#!/usr/bin/env python3
"""The whole discrepancy analysis over many datasets of the generator families (tests/synthetic/hdpe_families.hpp):
per family and hidden effect, how often each condition effect is named, and how often its held-out error is
at least halved (docs/discrepancy.md, "End to end on the three families").

Usage: discrepancy_power.py [BUILD_DIR] [--seeds N] [--family eyring|voce|jc] [--jobs J]
  (default build/release, 10 seeds, every family, 2 analyses at a time of one thread each; needs gmdem and
  gmdem_synthetic_datasets built)
"""
import argparse
import collections
import concurrent.futures
import json
import os
import statistics
import subprocess
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("build", nargs="?", default="build/release")
ap.add_argument("--seeds", type=int, default=10)
ap.add_argument("--family", choices=["eyring", "voce", "jc"])
ap.add_argument("--jobs", type=int, default=2)
a = ap.parse_args()
gmdem = os.path.join(a.build, "engine", "gmdem")
writer = os.path.join(a.build, "tests", "gmdem_synthetic_datasets")
HIDDEN = {"null": None, "temp": "temperature_dependence", "xmd": "anisotropy", "rate": "rate_dependence"}
CONDITION = ["rate_dependence", "temperature_dependence", "anisotropy"]


def analyse(tmp, name):
    out = os.path.join(tmp, name + ".out")
    p = subprocess.run([gmdem, "discrepancy", os.path.join(tmp, name + ".job.json"), "--out", out, "-q", "-j", "1"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return name, None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed"
    return name, json.load(open(os.path.join(out, "result.json"))), None


with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([writer, tmp, "--families", "--seeds", str(a.seeds)], check=True, stdout=subprocess.DEVNULL)
    names = sorted(f[:-9] for f in os.listdir(tmp) if f.endswith(".job.json")
                   and (a.family is None or f.startswith(f"family-{a.family}-")))
    tally = collections.defaultdict(
        lambda: {"n": 0, "failed": 0, "named": collections.Counter(), "halved": 0, "gains": []})
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for name, r, err in pool.map(lambda n: analyse(tmp, n), names):
            family, case = name.split("-")[1:3]
            t = tally[(family, case)]
            t["n"] += 1
            if r is None:
                t["failed"] += 1
                print(f"{name}: {err}")
                continue
            for f in r["findings"]:
                t["named"][f["effect"]] += 1
                if f["effect"] == HIDDEN[case] and f.get("heldout_error_before"):
                    t["gains"].append(1 - f["heldout_error_after"] / f["heldout_error_before"])
                    if f["heldout_error_after"] <= 0.5 * f["heldout_error_before"]:
                        t["halved"] += 1
    print("| family | hidden | datasets | failed | rate named | temperature named | XMD named | hidden effect's held-out "
          "error halved | its median reduction where named |")
    print("|---|---|---|---|---|---|---|---|---|")
    for (family, case), t in sorted(tally.items()):
        ok = t["n"] - t["failed"]
        share = lambda e: f"{t['named'][e] / ok:.2f}" if ok else "-"
        halved = f"{t['halved'] / ok:.2f}" if ok and HIDDEN[case] else "-"
        gain = f"{statistics.median(t['gains']):.2f}" if t["gains"] else "-"
        print(f"| {family} | {case} | {t['n']} | {t['failed']} | {share(CONDITION[0])} | {share(CONDITION[1])} | "
              f"{share(CONDITION[2])} | {halved} | {gain} |")
