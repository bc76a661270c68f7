#!/usr/bin/env python3
"""The whole discrepancy analysis over many datasets of the generator families (tests/synthetic/hdpe_families.hpp):
per family and hidden effect (or two together), how often each condition effect is named, how often every
hidden one is kept, and how often its held-out error, and its peak change error (the held-out peak's error less the
reference condition's, which a condition effect is judged on), are at least halved (docs/discrepancy.md, "End to end
on the three families").

Each kept condition effect's 95 % interval is checked against the size the noise-free data project onto the
extension's form (the generator's peak factors, NAME.truth.json): (v / v_ref)^m for rate, 1 + c (T - T_ref) for
temperature, each with a free level, least squares on ln(peak); a of XMD/MD = (1 - a) / (1 + a) at the reference.

Usage: discrepancy_power.py [BUILD_DIR] [--seeds N] [--family eyring|voce|jc] [--case C] [--jobs J] [--option KEY=JSON]...
                            [--keep DIR | --from DIR] [--check]
  (default build/release, 10 seeds, every family and every case but rate2, which --case rate2 runs; 2 analyses
  at a time of one thread each; needs gmdem and gmdem_synthetic_datasets built; --option sets one of the jobs' options, e.g. fit_method="levenberg-marquardt";
  --from DIR tallies the result files an earlier --keep DIR wrote instead of running the analyses; --check exits 1
  unless false naming is at most 5 % per effect, each hidden effect named in at least 90 % of its datasets and at
  least 90 % of the kept sizes within their intervals)
"""
import argparse
import collections
import concurrent.futures
import json
import os
import shutil
import statistics
import subprocess
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("build", nargs="?", default="build/release")
ap.add_argument("--seeds", type=int, default=10)
ap.add_argument("--family", choices=["eyring", "voce", "jc"])
ap.add_argument("--case", choices=["null", "temp", "xmd", "rate", "ratetemp", "rate2"])
ap.add_argument("--jobs", type=int, default=2)
ap.add_argument("--option", action="append", default=[], metavar="KEY=JSON")
ap.add_argument("--keep", metavar="DIR", help="copy each analysis's result.json to DIR/NAME.json")
ap.add_argument("--from", dest="from_dir", metavar="DIR", help="read DIR/NAME.json instead of running NAME")
ap.add_argument("--check", action="store_true",
                help="exit 1 unless the bars below hold (make validate runs it on the Johnson-Cook and Eyring families)")
a = ap.parse_args()
# The bars --check holds the tallies to (docs/discrepancy.md): false naming, power, interval coverage.
MAX_FALSE_NAMING, MIN_NAMED, MIN_WITHIN = 0.05, 0.90, 0.90
gmdem = os.path.join(a.build, "engine", "gmdem")
writer = os.path.join(a.build, "tests", "gmdem_synthetic_datasets")
HIDDEN = {"null": [], "temp": ["temperature_dependence"], "xmd": ["anisotropy"], "rate": ["rate_dependence"],
          "ratetemp": ["rate_dependence", "temperature_dependence"], "rate2": ["rate_dependence"]}
CONDITION = ["rate_dependence", "temperature_dependence", "anisotropy"]
# Run only when --case names them: rate2 (2 %/decade over nine speeds, 0.5-5000 mm/min) asks how small a rate
# effect the whole analysis keeps, below the lab rows' sizes (docs/discrepancy.md, "End to end").
ON_REQUEST = {"rate2"}


def all_halved(findings, errors):
    """Whether every finding's error, and its part beyond the noise, is at least halved; errors(f) gives
    (before, after, beyond the noise before, after) or None where f has none."""
    whole = beyond = bool(findings)
    for f in findings:
        e = errors(f) if f is not None else None
        if not e or not e[0]:
            return False, False
        whole = whole and e[1] <= 0.5 * e[0]
        beyond = beyond and bool(e[2]) and e[3] <= 0.5 * e[2]
    return whole, beyond


def curve_errors(f):
    b = f.get("heldout_beyond_noise") or {}
    return (f.get("heldout_error_before"), f.get("heldout_error_after"), b.get("error_before"), b.get("error_after"))


def change_errors(key):
    def errors(f):
        p = f.get(key) or {}
        return (p.get("error_before"), p.get("error_after"), p.get("beyond_noise_before"), p.get("beyond_noise_after"))
    return errors


def analyse(tmp, name):
    if a.from_dir:
        path = os.path.join(a.from_dir, name + ".json")
        return (name, json.load(open(path)), None) if os.path.exists(path) else (name, None, "no " + path)
    out = os.path.join(tmp, name + ".out")
    p = subprocess.run([gmdem, "discrepancy", os.path.join(tmp, name + ".job.json"), "--out", out, "-q", "-j", "1"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        return name, None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed"
    if a.keep:
        os.makedirs(a.keep, exist_ok=True)
        shutil.copy(os.path.join(out, "result.json"), os.path.join(a.keep, name + ".json"))
    return name, json.load(open(os.path.join(out, "result.json"))), None


def true_sizes(truth):
    """Each effect's parameter and the size the noise-free peak factors project onto it (the writer's
    tests/synthetic/projected_size.hpp)."""
    return {e: (p["parameter"], p["value"]) for e, p in truth["projected_sizes"].items()}


with tempfile.TemporaryDirectory() as tmp:
    subprocess.run([writer, tmp, "--families", "--seeds", str(a.seeds)], check=True, stdout=subprocess.DEVNULL)
    names = sorted(f[:-9] for f in os.listdir(tmp) if f.endswith(".job.json")
                   and (a.family is None or f.startswith(f"family-{a.family}-"))
                   and (f.split("-")[2] == a.case if a.case else f.split("-")[2] not in ON_REQUEST))
    for name in names if a.option else []:
        path = os.path.join(tmp, name + ".job.json")
        job = json.load(open(path))
        for kv in a.option:
            key, value = kv.split("=", 1)
            job.setdefault("options", {})[key] = json.loads(value)
        json.dump(job, open(path, "w"))
    tally = collections.defaultdict(
        lambda: {"n": 0, "failed": 0, "named": collections.Counter(), "kept": 0, "halved": 0,
                 "halved_beyond_noise": 0, "peak_halved": 0, "peak_halved_beyond_noise": 0,
                 "change_halved": 0, "change_halved_beyond_noise": 0, "gains": [],
                 "errors": [], "runs": [],
                 "sizes": collections.defaultdict(list)})
    sizes_by_effect = collections.defaultdict(list)  # (family, effect): [(within, size error, half-width)]
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for name, r, err in pool.map(lambda n: analyse(tmp, n), names):
            family, case = name.split("-")[1:3]
            t = tally[(family, case)]
            t["n"] += 1
            if r is None:
                t["failed"] += 1
                print(f"{name}: {err}")
                continue
            t["errors"].append((r["error_rms"]["baseline"], r["error_rms"]["selected"]))
            t["runs"].append(r["provenance"]["runs"])
            found = {f["effect"]: f for f in r["findings"]}
            for e in found:
                t["named"][e] += 1
            hidden = [found.get(e) for e in HIDDEN[case]]
            # Every hidden effect named and kept.
            if hidden and all(f is not None and f["kept"] for f in hidden):
                t["kept"] += 1
            # Every hidden effect's held-out curve error halved, and its peak change error (which a condition
            # effect's gain is judged on by default) and curve change error.
            halved, halved_beyond = all_halved(hidden, curve_errors)
            peak_halved, peak_halved_beyond = all_halved(hidden, change_errors("heldout_peak_change"))
            change_halved, change_halved_beyond = all_halved(hidden, change_errors("heldout_curve_change"))
            for f in hidden:
                if f is not None and f.get("heldout_error_before"):
                    t["gains"].append(1 - f["heldout_error_after"] / f["heldout_error_before"])
            sizes = true_sizes(json.load(open(os.path.join(tmp, name + ".truth.json"))))
            for e, f in zip(HIDDEN[case], hidden):
                if f is None or not f["kept"] or e not in sizes:
                    continue
                pname, true = sizes[e]
                p = next(p for p in f["parameters"] if p["name"] == pname)
                lo, hi = p["interval_95"]
                size = (lo <= true <= hi, abs(p["value"] / true - 1), 0.5 * (hi - lo) / abs(true))
                t["sizes"][e].append(size)
                sizes_by_effect[(family, e)].append(size)
            t["halved"] += halved
            t["halved_beyond_noise"] += halved_beyond
            t["peak_halved"] += peak_halved
            t["peak_halved_beyond_noise"] += peak_halved_beyond
            t["change_halved"] += change_halved
            t["change_halved_beyond_noise"] += change_halved_beyond
    print("| family | hidden | datasets | failed | rate named | temperature named | XMD named | hidden kept | hidden "
          "effect's held-out error halved (beyond the noise) | its peak change error halved (beyond the noise) | its curve change error halved (beyond the noise) | its median reduction where named | median error, baseline -> selected | median DEM runs | kept sizes within their 95 % interval | median size error (interval half-width), of the true size |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    misses = []  # the bars --check holds the rows to
    for (family, case), t in sorted(tally.items()):
        ok = t["n"] - t["failed"]
        if t["failed"]:
            misses.append(f"{family} {case}: {t['failed']} of {t['n']} analyses failed")
        for e in CONDITION:
            named = t["named"][e] / ok if ok else 0
            if e not in HIDDEN[case] and named > MAX_FALSE_NAMING:
                misses.append(f"{family} {case}: {e} named in {named:.2f} of the datasets without it")
            if e in HIDDEN[case] and named < MIN_NAMED:
                misses.append(f"{family} {case}: the hidden {e} named in {named:.2f} of the datasets")
        share = lambda e: f"{t['named'][e] / ok:.2f}" if ok else "-"
        halved = (f"{t['halved'] / ok:.2f} ({t['halved_beyond_noise'] / ok:.2f})"
                  if ok and HIDDEN[case] else "-")
        peak_halved = (f"{t['peak_halved'] / ok:.2f} ({t['peak_halved_beyond_noise'] / ok:.2f})"
                       if ok and HIDDEN[case] else "-")
        change_halved = (f"{t['change_halved'] / ok:.2f} ({t['change_halved_beyond_noise'] / ok:.2f})"
                         if ok and HIDDEN[case] else "-")
        kept = f"{t['kept'] / ok:.2f}" if ok and HIDDEN[case] else "-"
        gain = f"{statistics.median(t['gains']):.2f}" if t["gains"] else "-"
        covered = ", ".join(f"{e.split('_')[0]} {sum(x[0] for x in v)} of {len(v)}"
                            for e, v in sorted(t["sizes"].items())) or "-"
        every = [x for v in t["sizes"].values() for x in v]
        size_error = (f"{statistics.median(x[1] for x in every):.2f} ({statistics.median(x[2] for x in every):.2f})"
                      if every else "-")
        err = (f"{statistics.median(e[0] for e in t['errors']):.3f} -> "
               f"{statistics.median(e[1] for e in t['errors']):.3f}") if t["errors"] else "-"
        print(f"| {family} | {case} | {t['n']} | {t['failed']} | {share(CONDITION[0])} | {share(CONDITION[1])} | "
              f"{share(CONDITION[2])} | {kept} | {halved} | {peak_halved} | {change_halved} | {gain} | {err} | "
              f"{statistics.median(t['runs']) if t['runs'] else '-'} | {covered} | {size_error} |")
    print("\n| family | effect | kept sizes within their 95 % interval | median size error | median interval "
          "half-width (both of the true size) |\n|---|---|---|---|---|")
    for (family, e), v in sorted(sizes_by_effect.items()):
        if sum(x[0] for x in v) < MIN_WITHIN * len(v):
            misses.append(f"{family} {e}: {sum(x[0] for x in v)} of {len(v)} kept sizes within their interval")
        print(f"| {family} | {e} | {sum(x[0] for x in v)} of {len(v)} | {statistics.median(x[1] for x in v):.2f} | "
              f"{statistics.median(x[2] for x in v):.2f} |")
if a.check:
    for m in misses:
        print("check failed: " + m)
    print("check: " + ("failed" if misses else "every bar holds") +
          f" (false naming <= {MAX_FALSE_NAMING}, hidden effect named >= {MIN_NAMED}, sizes within >= {MIN_WITHIN})")
    raise SystemExit(1 if misses else 0)
