#!/usr/bin/env python3
"""Runs the paper's simulations with `gmdem run` and prints them beside Meidani et al.'s Tables 4 and 5.

Nothing is tuned: the jobs are schemas/examples/paper-*.json as shipped (Table 3 parameters). For each tensile
and puncture job it also reruns at half the numerical loading speed and reports the change in peak force
(the quasi-static convergence check; it must stay under 2 %).
Usage: paper_tables.py --gmdem PATH --examples DIR [--only NAME ...] [--no-convergence] [--json OUT]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

# Paper values: Table 4 (tensile, kN/m and %), Table 5 (puncture, N); measured values from Table 2.
PAPER = {
    "paper-tensile-1layer": {"yield_strength_kN_per_m": 23, "elongation_at_yield": 0.122},
    "paper-tensile-6layer": {"yield_strength_kN_per_m": 25, "elongation_at_yield": 0.125},
    "paper-block-tensile-1layer": {"yield_strength_kN_per_m": 23, "elongation_at_yield": 0.122},
    "paper-block-tensile-6layer": {"yield_strength_kN_per_m": 25, "elongation_at_yield": 0.125},
    "paper-puncture-1layer": {"puncture_resistance_N": 101},
    "paper-puncture-6layer": {"puncture_resistance_N": 505},
}
MEASURED = {"yield_strength_kN_per_m": 22, "elongation_at_yield": 0.12, "puncture_resistance_N": None}


def run(gmdem, job, speed_factor=1.0):
    if speed_factor != 1.0:
        job = json.loads(json.dumps(job))
        job["loading"]["numerical_speed_mm_s"] = job["loading"].get("numerical_speed_mm_s", 500) * speed_factor
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "job.json")
        with open(path, "w") as f:
            json.dump(job, f)
        r = subprocess.run([gmdem, "run", path, "--out", os.path.join(tmp, "out"), "-q"], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"gmdem run failed ({r.returncode}): {r.stderr.strip()}")
        return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gmdem", required=True)
    ap.add_argument("--examples", required=True)
    ap.add_argument("--only", nargs="*")
    ap.add_argument("--no-convergence", action="store_true")
    ap.add_argument("--json")
    a = ap.parse_args()
    names = a.only or list(PAPER)
    rows = []
    for name in names:
        job = json.load(open(os.path.join(a.examples, name + ".json")))
        s = run(a.gmdem, job)
        row = {"job": name, "summary": s}
        if not a.no_convergence:
            half = run(a.gmdem, job, 0.5)
            row["peak_change_at_half_speed"] = abs(half["peak_force_N"] - s["peak_force_N"]) / s["peak_force_N"]
            row["half_speed_summary"] = half
        rows.append(row)
        print_row(row, flush=True)
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)
    return 0


def print_row(row, flush=False):
    s, name = row["summary"], row["job"]
    paper = PAPER[name]
    conv = row.get("peak_change_at_half_speed")
    conv_txt = f", peak change at half speed {100 * conv:.2f} %" if conv is not None else ""
    qs = s["quasi_static"]["ke_to_elastic_max_pre_failure"]
    if "puncture_resistance_N" in paper:
        print(f"{name}: puncture resistance {s['puncture_resistance_N']:.1f} N (paper {paper['puncture_resistance_N']} N) "
              f"at {s['displacement_at_peak_mm']:.2f} mm; {s['particles']} spheres, {s['bonds']} bonds, "
              f"{s['broken_bonds']} broken, {s['steps']} steps, {s['wall_seconds']:.0f} s, KE/elastic before failure {qs:.1e}{conv_txt}",
              flush=flush)
    else:
        print(f"{name}: yield strength {s['yield_strength_kN_per_m']:.1f} kN/m (paper {paper['yield_strength_kN_per_m']}, "
              f"measured 22), elongation at yield {100 * s['elongation_at_yield']:.1f} % "
              f"(paper {100 * paper['elongation_at_yield']:.1f}, measured 12; extensometer "
              f"{100 * s['elongation_at_yield_extensometer']:.1f} %), secant modulus {s['secant_modulus_MPa']:.0f} MPa, "
              f"initial {s['initial_modulus_MPa']:.0f} MPa; {s['particles']} spheres, {s['steps']} steps, "
              f"{s['wall_seconds']:.0f} s, KE/elastic before failure {qs:.1e}{conv_txt}", flush=flush)


if __name__ == "__main__":
    sys.exit(main())
