#!/usr/bin/python3
"""The paper's figure 7: peak stress (and modulus) against the bond strengths Cn = Cs.

Sweeps parameters.overrides.normal_cohesion_Pa and shear_cohesion_Pa together (zipped, equal values as the
paper does) and writes figure7_strength_vs_cohesion.csv (+ .png): Cn, peak stress (MPa, on the nominal
thickness), yield strength (kN/m), elongation at yield, and modulus, which should barely move.

    /usr/bin/python3 client/examples/figure7_strength_vs_cohesion.py                     # small strip, seconds
    /usr/bin/python3 client/examples/figure7_strength_vs_cohesion.py --full              # paper's specimen, minutes
"""

from __future__ import annotations

import os
import sys

from _common import load_base, parser, pyplot, sweep_table

CN = "parameters.overrides.normal_cohesion_Pa"
CS = "parameters.overrides.shear_cohesion_Pa"


def main() -> int:
    ap = parser("Figure 7: peak stress and modulus vs bond strength Cn = Cs.")
    ap.add_argument("--values", default="0.5e9,1e9,1.5e9,2e9", help="Cn = Cs values in Pa (comma-separated)")
    args = ap.parse_args()
    base = load_base(args)
    values = [float(v) for v in args.values.split(",") if v.strip()]
    base["label"] = "figure 7: Cn = Cs sweep"
    recs = sweep_table(args, base, [(CN, values), (CS, values)], "figure7_strength_vs_cohesion.csv")
    ok = [r for r in recs if r["status"] == "succeeded"]
    # Stress at yield = secant modulus x elongation at yield: the engine's own area (nominal thickness).
    print(f"{'Cn=Cs (GPa)':>11} {'peak stress (MPa)':>18} {'yield (kN/m)':>13} {'elong. yield':>13} {'E sec (MPa)':>12}")
    for r in ok:
        r["peak_stress_MPa"] = (r["secant_modulus_MPa"] or 0.0) * (r["elongation_at_yield"] or 0.0)
        print(f"{r[CN] / 1e9:11.3g} {r['peak_stress_MPa']:18.4g} {r['yield_strength_kN_per_m']:13.4g} "
              f"{r['elongation_at_yield']:13.4g} {r['secant_modulus_MPa'] or float('nan'):12.4g}")
    plt = pyplot()
    if plt and ok:
        fig, ax = plt.subplots(figsize=(5.5, 4), dpi=100)
        x = [r[CN] / 1e9 for r in ok]
        ax.plot(x, [r["peak_stress_MPa"] for r in ok], "o-", color="C0", label="peak stress")
        ax.set_xlabel("bond strength $C_n = C_T$ (GPa)")
        ax.set_ylabel("peak stress (MPa)", color="C0")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax2 = ax.twinx()
        ax2.plot(x, [r["initial_modulus_MPa"] for r in ok], "s--", color="C1", label="initial modulus")
        ax2.set_ylabel("initial modulus (MPa)", color="C1")
        ax2.set_ylim(bottom=0)
        ax.set_title("Figure 7: strength vs $C_n = C_T$" + (" (paper specimen)" if args.full else " (small strip)"),
                     fontsize=10)
        ax.grid(True, alpha=0.3)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="lower right")
        fig.tight_layout()
        png = os.path.join(args.out, "figure7_strength_vs_cohesion.png")
        fig.savefig(png)
        print(f"wrote {png}")
    return 0 if len(ok) == len(recs) else 1


if __name__ == "__main__":
    sys.exit(main())
