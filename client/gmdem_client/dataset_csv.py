"""Build a measured dataset (schemas/dataset.schema.json) from CSV files, one test per file.

Each CSV file holds one measured curve: a header row naming the two columns, then one row of two numbers
per point. Tensile files have the columns ``strain`` and ``force_per_width_kN_per_m``, puncture files
``displacement_mm`` and ``force_N`` (in either order; they are stored in the schema's order). Blank lines
and lines starting with ``#`` are skipped.

The test conditions come from defaults for every file (``kind``, ``standard``, ``speed_mm_min``,
``temperature_C``, ``direction``, ``thickness_mm``: the CLI flags) and, per file, from an optional sidecar
``STEM.test.json`` next to ``STEM.csv`` holding any test keys (``id``, ``kind``, ``speed_mm_min``,
``temperature_C``, ``direction``, ``thickness_mm``, ``standard``, ``summary``, ``notes``) that override
the defaults (a null clears one). A test's ``id`` is the file's stem unless the sidecar names one.

``build_dataset(name, material, files, defaults)`` returns the document; the server checks it when it is
posted (``Client.post_dataset``). Mistakes in the files raise ``CsvImportError`` naming file and line.
"""

from __future__ import annotations

import csv
import json
import math
import os
from typing import Any, Iterable

__all__ = ["CURVE_COLUMNS", "DEFAULT_STANDARDS", "CsvImportError", "read_curve_csv", "sidecar_path",
           "test_from_csv", "build_dataset"]

CURVE_COLUMNS = {
    "tensile": ["strain", "force_per_width_kN_per_m"],
    "puncture": ["displacement_mm", "force_N"],
}
DEFAULT_STANDARDS = {"tensile": "ASTM-D6693-IV", "puncture": "ASTM-D4833"}
SIDECAR_SUFFIX = ".test.json"


class CsvImportError(ValueError):
    """A CSV file or its sidecar cannot become a test (the message names the file and line)."""


def sidecar_path(csv_path: str) -> str:
    """``dir/STEM.csv`` -> ``dir/STEM.test.json``."""
    stem, _ = os.path.splitext(csv_path)
    return stem + SIDECAR_SUFFIX


def read_curve_csv(path: str, kind: str) -> dict[str, Any]:
    """The curve ``{"columns": [...], "rows": [[x, y], ...]}`` of one CSV file for a test of ``kind``."""
    want = CURVE_COLUMNS.get(kind)
    if want is None:
        raise CsvImportError(f"{path}: kind must be tensile or puncture, not {kind!r}")
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            lines = [(n, row) for n, row in enumerate(csv.reader(f), start=1)
                     if row and any(c.strip() for c in row) and not row[0].lstrip().startswith("#")]
    except FileNotFoundError:
        raise CsvImportError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise CsvImportError(f"{path}: cannot be read: {e}") from None
    if not lines:
        raise CsvImportError(f"{path}: empty; the first row must name the columns {want[0]},{want[1]}")
    n, header = lines[0]
    header = [h.strip() for h in header]
    if sorted(header) != sorted(want):
        raise CsvImportError(f"{path}:{n}: a {kind} curve's header must be {want[0]},{want[1]} (either order), "
                             f"not {','.join(header)}")
    order = [header.index(c) for c in want]
    rows = []
    for n, row in lines[1:]:
        if len(row) != 2:
            raise CsvImportError(f"{path}:{n}: {len(row)} values; every row has 2 ({want[0]}, {want[1]})")
        try:
            values = [float(row[i]) for i in order]
        except ValueError:
            raise CsvImportError(f"{path}:{n}: not a number: {','.join(row)}") from None
        if not all(math.isfinite(v) for v in values):
            raise CsvImportError(f"{path}:{n}: values must be finite numbers")
        rows.append(values)
    if len(rows) < 2:
        raise CsvImportError(f"{path}: a curve needs at least 2 rows after the header, found {len(rows)}")
    return {"columns": list(want), "rows": rows}


def _read_sidecar(path: str) -> dict[str, Any]:
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except json.JSONDecodeError as e:
        raise CsvImportError(f"{path}: not valid JSON ({e.msg} at line {e.lineno})") from None
    except OSError as e:
        raise CsvImportError(f"{path}: cannot be read: {e.strerror or e}") from None
    if not isinstance(doc, dict):
        raise CsvImportError(f"{path}: a sidecar is a JSON object of test keys (speed_mm_min, temperature_C, ...)")
    if "curve" in doc:
        raise CsvImportError(f"{path}: 'curve' comes from the CSV file, not from its sidecar")
    return doc


def test_from_csv(path: str, defaults: dict[str, Any]) -> dict[str, Any]:
    """One test: ``defaults`` (test keys; None values left out), then the sidecar's keys, then the curve."""
    test: dict[str, Any] = {k: v for k, v in defaults.items() if v is not None}
    side = sidecar_path(path)
    if os.path.exists(side):
        test.update(_read_sidecar(side))
        test = {k: v for k, v in test.items() if v is not None}  # a null in the sidecar clears a flag's value
    test.setdefault("id", os.path.splitext(os.path.basename(path))[0])
    kind = test.get("kind", "tensile")
    test["kind"] = kind
    test.setdefault("standard", DEFAULT_STANDARDS.get(kind, ""))
    for key in ("speed_mm_min", "temperature_C"):
        if key not in test:
            raise CsvImportError(f"{path}: no {key}: give it as a flag or in {os.path.basename(side)}")
    test["curve"] = read_curve_csv(path, kind)
    ordered = ["id", "kind", "standard", "speed_mm_min", "temperature_C", "direction", "thickness_mm", "notes",
               "curve", "summary"]
    return {k: test[k] for k in ordered if k in test} | {k: v for k, v in test.items() if k not in ordered}


def build_dataset(name: str, material: dict[str, Any], files: Iterable[str], defaults: dict[str, Any],
                  notes: list[str] | None = None) -> dict[str, Any]:
    """The dataset document: ``name``, ``material``, optional ``notes``, one test per CSV file."""
    files = list(files)
    tests = [test_from_csv(p, defaults) for p in files]
    if not tests:
        raise CsvImportError("no CSV files given")
    seen: dict[str, str] = {}
    for p, t in zip(files, tests):
        if t["id"] in seen:
            raise CsvImportError(f"{p}: test id {t['id']!r} is already used by {seen[t['id']]}; "
                                 f"name one in {os.path.basename(sidecar_path(p))}")
        seen[t["id"]] = p
    doc: dict[str, Any] = {"name": name, "material": {k: v for k, v in material.items() if v is not None}}
    if notes:
        doc["notes"] = list(notes)
    doc["tests"] = tests
    return doc
