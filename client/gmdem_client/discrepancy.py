"""The discrepancy job from the client: build the job, print its findings, draw its overlays.

A discrepancy job (schemas/job-discrepancy.schema.json) compares measured index tests with the calibrated
bonded-sphere model, names the physical cause of each systematic departure, fits the bond-law extension that
carries it and keeps it only when it lowers the error on held-out test conditions.
"""
from __future__ import annotations

import json
import os
from typing import Any


def build_job(source: Any, start: str | None = None, tensile: dict[str, Any] | None = None,
              puncture: dict[str, Any] | None = None, label: str | None = None) -> dict[str, Any]:
    """A discrepancy job from a stored dataset's name, a dataset document, or a whole discrepancy job."""
    if isinstance(source, dict) and source.get("kind") == "discrepancy":
        job = dict(source)
    elif isinstance(source, dict) and "tests" in source:
        job = {"kind": "discrepancy", "dataset": source}
    elif isinstance(source, str):
        job = {"kind": "discrepancy", "dataset": source}
    else:
        raise ValueError("give a dataset name, a dataset document (with 'tests') or a discrepancy job")
    if start:
        job["start"] = start
    if tensile:
        job["tensile"] = tensile
    if puncture:
        job["puncture"] = puncture
    if label:
        job["label"] = label
    return job


def _num(v: Any, fmt: str = "{:.4g}") -> str:
    return fmt.format(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else "-"


def findings_table(report: dict[str, Any]) -> str:
    """The report as text: one line per candidate effect, then what stays unexplained and what the data allow."""
    lines = [str(report.get("summary", ""))]
    lines.append(f"{'effect':<24} {'kept':<5} {'held-out before':>15} {'after':>8} {'gain':>6}  parameters")
    for f in report.get("candidates", []):
        params = ", ".join(f"{p['name']}={_num(p['value'])}"
                           + (f" +- {_num(p['standard_error'], '{:.2g}')}" if p.get("standard_error") is not None else "")
                           for p in f.get("parameters", []))
        lines.append(f"{f['effect']:<24} {'yes' if f.get('kept') else 'no':<5} "
                     f"{_num(f.get('heldout_error_before')):>15} {_num(f.get('heldout_error_after')):>8} "
                     f"{_num(f.get('gain'), '{:.2f}'):>6}  {params}")
    for u in report.get("unexplained", []):
        lines.append("unexplained: " + str(u.get("note", "")) + " " + json.dumps(u.get("where", {})))
    for s in report.get("data_support", []):
        lines.append("data: " + str(s))
    err = report.get("error_rms", {})
    if err:
        lines.append(f"error (RMS over tests): baseline {_num(err.get('baseline'))}, selected {_num(err.get('selected'))}")
    stored = report.get("stored_parameter_set")
    if stored:
        lines.append(f"selected model stored as {stored.get('name')} revision {stored.get('revision')}")
    return "\n".join(lines)


def plot_overlays(overlays: dict[str, Any], out_dir: str) -> list[str]:
    """One PNG per test (measured, baseline, extended) in out_dir; returns the paths ([] without matplotlib)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception:  # noqa: BLE001 - no plotting here
        return []
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for t in overlays.get("tests", []):
        fig, ax = plt.subplots(figsize=(5.6, 3.8), dpi=110)
        m = t["measured"]
        ax.plot(m["x"], m["y"], "k.", ms=3, label="measured")
        ax.plot(t["model_x"], t["baseline"], "-", lw=1.3, label="baseline (paper's law)")
        if t.get("extended") != t.get("baseline"):
            ax.plot(t["model_x"], t["extended"], "-", lw=1.3, label="extended")
        ax.set_xlabel(t.get("x_label", "x"))
        ax.set_ylabel(t.get("y_label", "y"))
        ax.set_title(f"{t['id']}  ({t.get('condition', '')})", fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in str(t["id"]))
        path = os.path.join(out_dir, f"{safe}.png")
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths
