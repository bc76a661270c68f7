#!/usr/bin/python3
"""The paper's Tables 4 and 5: calibrate on the tensile targets of Table 2, then predict the puncture test.

Needs the server's ``calibration`` job kind (issue 5 item 3). A server without it: this script says so
and exits 2. With it: submits one calibration job (alpha fixed at 0.3; E_i to the modulus, or to the secant
from the origin to the yield point when no modulus is given; then Cn = Cs to the yield strength), then runs
the calibrated set on the tensile and puncture specimens and prints the comparison with Tables 4 and 5,
writing tables_4_5.csv (+ tables_4_5.png).

Table 2 (Layfield HDPE, 1.5 mm): yield strength 22 kN/m, elongation at yield 12 %, puncture 480 N.
Paper's Table 4 (numerical): 23 kN/m / 12.2 % (0.3 mm), 25 kN/m / 12.5 % (1.5 mm).
Paper's Table 5 (numerical): 505 N (1.5 mm), 101 N (0.3 mm) against 480 N and 96 N measured.

    python3 client/examples/tables_4_5_calibrate_then_predict.py            # small specimens
    python3 client/examples/tables_4_5_calibrate_then_predict.py --full     # the paper's specimens
"""

from __future__ import annotations

import json
import os
import sys

from _common import REPO, Client, GmdemError, ProblemError, ServerUnreachable, pyplot
from gmdem_client.sweep import write_csv

EX = os.path.join(REPO, "schemas", "examples")
TARGETS = {  # Table 2; the paper gives no measured modulus
    "yield_strength_kN_per_m": 22.0,
    "elongation_at_yield": 0.12,
    "puncture_resistance_N": 480.0,
    "thickness_mm": 1.5,
    "strain_definition": "d6693-grip",
}
PAPER = {  # Tables 4 and 5, numerical and experimental
    ("tensile", 1): {"yield_strength_kN_per_m": (23.0, 22.0), "elongation_at_yield": (0.122, 0.12)},
    ("tensile", 6): {"yield_strength_kN_per_m": (25.0, 22.0), "elongation_at_yield": (0.125, 0.12)},
    ("puncture", 1): {"puncture_resistance_N": (101.0, 96.0)},
    ("puncture", 6): {"puncture_resistance_N": (505.0, 480.0)},
}


def load(name: str) -> dict:
    with open(os.path.join(EX, name), encoding="utf-8") as f:
        return json.load(f)


def main() -> int:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", help="gmdemd base URL (default $GMDEM_URL)")
    ap.add_argument("--full", action="store_true", help="the paper's specimens (1 and 6 layers): long")
    ap.add_argument("--out", default=".")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args()
    c = Client(args.url)
    try:
        has = c.has_kind("calibration")
    except ServerUnreachable as e:
        print(f"error: {e}\nstart the daemon first (make serve) or set GMDEM_URL", file=sys.stderr)
        return 3
    if not has:
        print("this gmdemd has no 'calibration' job kind yet (issue 5 item 3; its OpenAPI document does not list "
              "it): nothing to run", file=sys.stderr)
        return 2
    tensile = load("paper-tensile-1layer.json" if args.full else "tensile-small.json")
    calibration = {
        "kind": "calibration",
        "label": "tables 4-5: calibrate on Table 2",
        "base": tensile,
        "targets": TARGETS,
        "stiffness_ratio": 0.3,
        "output_set": "calibrated-table2",
    }
    try:
        job = c.submit_job(calibration)
        final = c.wait(job, progress=not args.no_progress)
    except ProblemError as e:
        print(f"error: {e.status} {e.title}: {e.detail}", file=sys.stderr)
        for fe in e.errors:
            print(f"{fe.pointer}: {fe.message}", file=sys.stderr)
        return 2
    if final["status"] != "succeeded":
        print(f"calibration {final['id']} {final['status']}: {(final.get('problem') or {}).get('detail', '')}",
              file=sys.stderr)
        return 1
    summary = c.result(final)
    ps = summary.get("parameter_set") or {}
    name, rev = ps.get("name", "calibrated-table2"), ps.get("revision")
    print(f"calibrated parameter set {name} revision {rev}")
    for k in ("particle_modulus_Pa", "normal_cohesion_Pa", "shear_cohesion_Pa", "stiffness_ratio"):
        if k in (ps.get("parameters") or {}):
            print(f"  {k:<22} {ps['parameters'][k]:.4g}")
    params = {"set": name, **({"revision": rev} if rev else {})}
    specs = [("tensile", 1, "paper-tensile-1layer.json" if args.full else "tensile-small.json")]
    specs.append(("puncture", 1, "paper-puncture-1layer.json" if args.full else "puncture-small.json"))
    if args.full:
        specs += [("tensile", 6, "paper-tensile-6layer.json"), ("puncture", 6, "paper-puncture-6layer.json")]
    rows = []
    try:
        jobs = []
        for kind, layers, fname in specs:
            j = load(fname)
            j["parameters"] = params
            jobs.append((kind, layers, c.submit_job(j)))
        for kind, layers, j in jobs:
            done = c.wait(j, progress=not args.no_progress)
            s = done.get("summary") or {}
            for metric, (paper_num, paper_exp) in PAPER[(kind, layers)].items():
                rows.append([kind, layers, metric, s.get(metric), paper_num, paper_exp, done["id"], done["status"]])
    except GmdemError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    header = ["test", "layers", "metric", "gmdem", "paper_numerical", "experiment", "job_id", "status"]
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "tables_4_5.csv")
    write_csv(path, header, rows)
    print(f"{'test':<9} {'layers':>6} {'metric':<24} {'gmdem':>10} {'paper':>8} {'exp.':>8}")
    for r in rows:
        g = f"{r[3]:.4g}" if isinstance(r[3], (int, float)) else "-"
        print(f"{r[0]:<9} {r[1]:>6} {r[2]:<24} {g:>10} {r[4]:>8g} {r[5]:>8g}")
    print(f"wrote {path}" + ("" if args.full else "  (small specimens: not the paper's; use --full)"))
    plt = pyplot()
    if plt and rows:
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=120)
        labels = [f"{r[0]} {r[1]}L\n{r[2].split('_')[0]}" for r in rows]
        xs = range(len(rows))
        rel = lambda v, e: (v / e) if isinstance(v, (int, float)) and e else 0  # noqa: E731
        ax.bar([x - 0.2 for x in xs], [rel(r[3], r[5]) for r in rows], 0.4, label="gmdem / experiment")
        ax.bar([x + 0.2 for x in xs], [rel(r[4], r[5]) for r in rows], 0.4, label="paper / experiment")
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_xticks(list(xs), labels, fontsize=7)
        ax.legend(fontsize=8)
        fig.tight_layout()
        png = os.path.join(args.out, "tables_4_5.png")
        fig.savefig(png)
        print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
