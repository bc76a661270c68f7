#!/usr/bin/python3
"""The paper's figure 6: the geomembrane's Young's modulus against the particle modulus E_i.

Sweeps parameters.overrides.particle_modulus_Pa over --values (alpha, Cn, Cs as in meidani2017-hdpe) on the
tensile test and writes figure6_modulus_vs_Ei.csv (+ .png): E_i, initial and secant modulus (MPa), peak force.
A linear-brittle bond network's modulus is proportional to E_i, so the plot is a straight line through the
origin (the paper's figure 6 is near-linear too).

    GMDEM_URL=http://127.0.0.1:8080 /usr/bin/python3 client/examples/figure6_modulus_vs_Ei.py          # small strip
    /usr/bin/python3 client/examples/figure6_modulus_vs_Ei.py --full --values 1e9,2e9,3e9,4e9,5e9      # paper's specimen
"""

from __future__ import annotations

import os
import sys

from _common import load_base, parser, pyplot, sweep_table

P = "parameters.overrides.particle_modulus_Pa"


def main() -> int:
    ap = parser("Figure 6: macroscopic Young's modulus vs particle modulus E_i.")
    ap.add_argument("--values", default="1e9,2e9,3e9,4e9,5e9", help="E_i values in Pa (comma-separated)")
    args = ap.parse_args()
    base = load_base(args)
    values = [float(v) for v in args.values.split(",") if v.strip()]
    base["label"] = "figure 6: E_i sweep"
    recs = sweep_table(args, base, [(P, values)], "figure6_modulus_vs_Ei.csv")
    ok = [r for r in recs if r["status"] == "succeeded"]
    print(f"{'E_i (GPa)':>10} {'E initial (MPa)':>16} {'E secant (MPa)':>15} {'peak (N)':>10}")
    for r in ok:
        print(f"{r[P] / 1e9:10.3g} {r['initial_modulus_MPa'] or float('nan'):16.4g} "
              f"{r['secant_modulus_MPa'] or float('nan'):15.4g} {r['peak_force_N']:10.4g}")
    plt = pyplot()
    if plt and ok:
        fig, ax = plt.subplots(figsize=(5.5, 4), dpi=100)
        x = [r[P] / 1e9 for r in ok]
        ax.plot(x, [r["initial_modulus_MPa"] for r in ok], "o-", label="initial (tangent) modulus")
        ax.plot(x, [r["secant_modulus_MPa"] for r in ok], "s--", label="secant modulus to yield")
        ax.set_xlabel("particle modulus $E_i$ (GPa)")
        ax.set_ylabel("Young's modulus $E$ (MPa)")
        ax.set_title("Figure 6: modulus vs $E_i$" + (" (paper specimen)" if args.full else " (small strip)"), fontsize=10)
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.grid(True, alpha=0.3)
        # The peak force should not follow E_i (strength is set by Cn, Cs): drawn on its own axis, from zero.
        ax2 = ax.twinx()
        ax2.plot(x, [r["peak_force_N"] for r in ok], "^:", color="C2", label="peak force (right axis)")
        ax2.set_ylabel("peak force (N)", color="C2")
        ax2.set_ylim(0, 1.5 * max(r["peak_force_N"] for r in ok))
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = ax2.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper left")
        fig.tight_layout()
        png = os.path.join(args.out, "figure6_modulus_vs_Ei.png")
        fig.savefig(png)
        print(f"wrote {png}")
    return 0 if len(ok) == len(recs) else 1


if __name__ == "__main__":
    sys.exit(main())
