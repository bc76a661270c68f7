#!/usr/bin/python3
"""The paper's Tables 4 and 5: calibrate on the tensile targets of Table 2, then predict the puncture test.

Submits one ``calibration`` job (alpha fixed at 0.3; E_i to the modulus, or, as here where Table 2 gives
none, to the secant from the origin to the yield point; then Cn = Cs to the yield strength; then the puncture
test run once with the calibrated set, a prediction), prints the calibrated set and the comparison with
Tables 4 and 5, and writes tables_4_5.csv (+ tables_4_5.png when matplotlib imports).

Default: calibrated on the small 3 x 12 mm strip (schemas/examples/calibration-small.json: one 0.3 mm layer
standing for the 1.5 mm sheet, forces scaled by thickness), puncture predicted on the paper's full 1-layer
ASTM D4833 disc (paper-puncture-1layer.json, ~25,000 spheres, about half a minute): a scaled-down disc's
force is not comparable with the paper's 101 N / 96 N, puncture force does not scale with the disc's size
in proportion. --full: calibrated on the paper's 1-layer Type IV (calibration-paper-table2.json), then the
calibrated set also runs the 6-layer (1.5 mm) tensile and puncture specimens (long: tens of minutes).

Table 2 (Layfield HDPE, 1.5 mm): yield strength 22 kN/m, elongation at yield 12 %, puncture 480 N.
Paper's Table 4 (numerical): 23 kN/m / 12.2 % (0.3 mm), 25 kN/m / 12.5 % (1.5 mm).
Paper's Table 5 (numerical): 101 N (0.3 mm), 505 N (1.5 mm) against 96 N (480 N x 0.3/1.5) and 480 N measured.

    /usr/bin/python3 client/examples/tables_4_5_calibrate_then_predict.py --url http://127.0.0.1:8080 --out out
    /usr/bin/python3 client/examples/tables_4_5_calibrate_then_predict.py --full     # the paper's specimens
"""

from __future__ import annotations

import argparse
import json
import os
import sys

from _common import REPO, Client, GmdemError, ProblemError, ServerUnreachable, pyplot
from gmdem_client import ValidationError
from gmdem_client.sweep import write_csv

EX = os.path.join(REPO, "schemas", "examples")
SHEET_MM = 1.5
TARGETS = {  # Table 2; the paper gives no measured modulus
    "yield_strength_kN_per_m": 22.0,
    "elongation_at_yield": 0.12,
    "puncture_resistance_N": 480.0,
    "thickness_mm": SHEET_MM,
    "strain_definition": "d6693-grip",
    "thickness_scaling": "proportional",
}
PAPER = {  # (test, layers) -> metric -> (paper's numerical, experiment): Tables 4 and 5
    ("tensile", 1): {"yield_strength_kN_per_m": (23.0, 22.0), "elongation_at_yield": (0.122, 0.12)},
    ("tensile", 6): {"yield_strength_kN_per_m": (25.0, 22.0), "elongation_at_yield": (0.125, 0.12)},
    ("puncture", 1): {"puncture_resistance_N": (101.0, 96.0)},
    ("puncture", 6): {"puncture_resistance_N": (505.0, 480.0)},
}


def load(name: str) -> dict:
    with open(os.path.join(EX, name), encoding="utf-8") as f:
        return json.load(f)


def thickness_mm(summary: dict) -> float:
    return float((summary.get("specimen") or {}).get("nominal_thickness_mm") or SHEET_MM)


def fail_problem(e: ProblemError) -> int:
    print(f"error: {e.status} {e.title}: {e.detail}", file=sys.stderr)
    for fe in e.errors:
        print(f"{fe.pointer}: {fe.message}", file=sys.stderr)
    return 2


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", help="gmdemd base URL (default $GMDEM_URL)")
    ap.add_argument("--full", action="store_true", help="the paper's specimens (1 and 6 layers): long")
    ap.add_argument("--out", default=".", help="folder for the CSV and PNG (default .)")
    ap.add_argument("--output-set", help="name of the calibrated parameter set (default calibrated-table2, "
                                         "calibrated-table2-small without --full)")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args()
    c = Client(args.url)
    try:
        has = c.has_kind("calibration")
    except ServerUnreachable as e:
        print(f"error: {e}\nstart the daemon first (make serve) or set GMDEM_URL", file=sys.stderr)
        return 3
    if has is False:
        print("this gmdemd has no 'calibration' job kind (its OpenAPI document does not list it): nothing to run",
              file=sys.stderr)
        return 2
    # has is None: the OpenAPI document does not enumerate kinds; submitting tells (422 naming /kind).
    if args.full:
        calibration = load("calibration-paper-table2.json")
    else:
        calibration = load("calibration-small.json")
        calibration["puncture"] = load("paper-puncture-1layer.json")
    calibration["label"] = "tables 4-5: calibrate on Table 2" + ("" if args.full else " (small strip)")
    calibration["targets"] = dict(TARGETS)
    calibration["stiffness_ratio"] = 0.3
    calibration["output_set"] = args.output_set or ("calibrated-table2" if args.full else "calibrated-table2-small")
    try:
        job = c.submit_job(calibration)
        final = c.wait(job, progress=not args.no_progress)
    except ValidationError as e:
        if any(fe.pointer == "/kind" for fe in e.errors):
            print("this gmdemd has no 'calibration' job kind: nothing to run", file=sys.stderr)
            return 2
        return fail_problem(e)
    except ProblemError as e:
        return fail_problem(e)
    except ServerUnreachable as e:
        print(f"error: {e}", file=sys.stderr)
        return 3
    if final["status"] != "succeeded":
        print(f"calibration {final['id']} {final['status']}: {(final.get('problem') or {}).get('detail', '')}",
              file=sys.stderr)
        return 1
    s = final.get("summary") or c.result(final)
    params = s["parameters"]
    stored = s.get("stored_parameter_set") or {}
    prov = s.get("provenance") or {}
    runs = (prov.get("iterations") or {}).get("runs")
    print(f"calibration {final['id']}: {runs} runs, {prov.get('wall_seconds', 0):.1f} s of engine time; "
          f"stored as {stored.get('name')} revision {stored.get('revision')}")
    print(f"  E_i = {params['particle_modulus_Pa']:.4g} Pa, Cn = {params['normal_cohesion_Pa']:.4g} Pa, "
          f"Cs = {params['shear_cohesion_Pa']:.4g} Pa, alpha = {params['stiffness_ratio']:g}"
          "  (paper's Table 3: 3e9, 1e9, 1e9, 0.3)")
    st = s.get("specimen_targets") or {}
    print(f"  on the {st.get('specimen_thickness_mm')} mm specimens, targets scaled to them from the {SHEET_MM} mm sheet:")
    for metric, e in (s.get("final") or {}).items():
        print(f"    {metric:<24} {e['simulated']:10.4g}  target {e['target']:10.4g}  "
              f"error {100 * e['relative_error']:+6.2f} %{'' if e.get('fitted') else '  (not fitted)'}")

    # One row per (test, layers, metric): gmdem on the specimen, gmdem per the sheet's convention, paper, lab.
    rows: list[list] = []
    factor = lambda t: t / SHEET_MM  # noqa: E731 - proportional thickness scaling of forces per width
    t1 = float(st.get("specimen_thickness_mm") or SHEET_MM)
    f = s["final"]
    rows.append(["tensile", 1, t1, "yield_strength_kN_per_m", f["yield_strength_kN_per_m"]["simulated"],
                 f["yield_strength_kN_per_m"]["simulated"] / factor(t1), *PAPER[("tensile", 1)]["yield_strength_kN_per_m"],
                 final["id"]])
    rows.append(["tensile", 1, t1, "elongation_at_yield", f["elongation_at_yield"]["simulated"],
                 f["elongation_at_yield"]["simulated"], *PAPER[("tensile", 1)]["elongation_at_yield"], final["id"]])
    p = s.get("puncture") or {}
    if p.get("status") == "succeeded":
        tp = float(p.get("specimen_thickness_mm", 0.3))
        # Table 5 gives the 0.3 mm result as is (101 N against 480 N x 0.3/1.5 = 96 N): no rescaling.
        rows.append(["puncture", 1, tp, "puncture_resistance_N", p["predicted_N"], p["predicted_N"],
                     *PAPER[("puncture", 1)]["puncture_resistance_N"], final["id"]])
    else:
        print(f"warning: the puncture prediction did not run: {p.get('error', p)}", file=sys.stderr)
    if args.full:
        ref = {"set": stored.get("name", calibration["output_set"])}
        if stored.get("revision"):
            ref["revision"] = stored["revision"]
        try:
            jobs = []
            for kind, fname in (("tensile", "paper-tensile-6layer.json"), ("puncture", "paper-puncture-6layer.json")):
                j = load(fname)
                j["parameters"] = ref
                jobs.append((kind, c.submit_job(j)))
            for kind, j in jobs:
                done = c.wait(j, progress=not args.no_progress)
                ds = done.get("summary") or {}
                t = thickness_mm(ds)
                for metric, (paper_num, paper_exp) in PAPER[(kind, 6)].items():
                    v = ds.get(metric)
                    sheet = v / factor(t) if (v is not None and metric == "yield_strength_kN_per_m") else v
                    rows.append([kind, 6, t, metric, v, sheet, paper_num, paper_exp, done["id"]])
        except GmdemError as e:
            print(f"error: {e}", file=sys.stderr)
            return 1
    header = ["test", "layers", "specimen_thickness_mm", "metric", "gmdem_specimen", "gmdem", "paper_numerical",
              "experiment", "job_id"]
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "tables_4_5.csv")
    write_csv(path, header, rows)
    print("\nTables 4 and 5 (tensile per the 1.5 mm sheet, forces per width scaled by 1.5 mm / specimen):")
    print(f"{'test':<9} {'layers':>6} {'metric':<24} {'gmdem':>9} {'paper':>8} {'exp.':>8}")
    for r in rows:
        g = f"{r[5]:.4g}" if isinstance(r[5], (int, float)) else "-"
        print(f"{r[0]:<9} {r[1]:>6} {r[3]:<24} {g:>9} {r[6]:>8g} {r[7]:>8g}")
    print(f"wrote {path}")
    plt = pyplot()
    if plt and rows:
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
        names = {"yield_strength_kN_per_m": "yield strength", "elongation_at_yield": "elong. at yield",
                 "puncture_resistance_N": "puncture"}
        labels = [f"{names.get(r[3], r[3])}\n{r[1]} layer{'s' if r[1] > 1 else ''}" for r in rows]
        xs = list(range(len(rows)))
        rel = lambda v, e: (v / e) if isinstance(v, (int, float)) and e else 0  # noqa: E731
        ax.bar([x - 0.2 for x in xs], [rel(r[5], r[7]) for r in rows], 0.4, label="gmdem (calibrated) / experiment")
        ax.bar([x + 0.2 for x in xs], [rel(r[6], r[7]) for r in rows], 0.4, label="paper / experiment")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xticks(xs, labels, fontsize=8)
        ax.set_ylabel("ratio to Table 2 (measured)")
        ax.set_title("Tables 4-5: calibrated on Table 2's tensile targets, puncture predicted", fontsize=10)
        ax.legend(fontsize=8, loc="upper left")
        ax.set_ylim(0, max(1.6, 1.1 * max(max(rel(r[5], r[7]), rel(r[6], r[7])) for r in rows)))
        fig.tight_layout()
        png = os.path.join(args.out, "tables_4_5.png")
        fig.savefig(png)
        print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
