"""Parameter sweeps: expand ``--set PATH=v1,v2`` into jobs, run them, write one CSV row per child.

``parse_set("parameters.overrides.normal_cohesion_Pa=5e8,1e9")`` -> ``("parameters.overrides...", [5e8, 1e9])``;
``expand(sets, grid=False)`` zips the value lists (a single value is used for every point), ``grid=True``
takes their cartesian product; ``apply_overrides(base, {path: value})`` returns a new job with each dotted
path set. A path under ``parameters.overrides`` turns ``"parameters": "NAME"`` into
``{"set": "NAME", "overrides": {...}}`` (and writes into ``inline`` for inline parameters).

``run_sweep`` uses the server's ``sweep`` job kind when it has one, else submits the children itself.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import json
import sys
import time
from typing import Any, Iterable, Sequence

from .client import TERMINAL_STATUSES, Client
from .errors import ValidationError, WaitTimeout
from .progress import NullProgress, ProgressBar

__all__ = [
    "METRICS",
    "parse_value",
    "parse_set",
    "expand",
    "set_path",
    "apply_overrides",
    "child_jobs",
    "rows_for_children",
    "write_csv",
    "run_sweep",
    "SweepResult",
]

# The summary metrics a sweep table reports, in this order, after the override columns.
METRICS = [
    "peak_force_N",
    "yield_strength_kN_per_m",
    "elongation_at_yield",
    "secant_modulus_MPa",
    "initial_modulus_MPa",
    "puncture_resistance_N",
    "broken_bonds",
    "steps",
    "wall_seconds",
]
TRAILER = ["job_id", "status"]


def parse_value(text: str) -> Any:
    """A value as JSON when it parses (numbers, true/false/null, quoted strings), else the bare string."""
    t = text.strip()
    try:
        return json.loads(t)
    except ValueError:
        return t


def _split_values(text: str) -> list[str]:
    """Split on commas that are not inside brackets, braces or double quotes (so JSON lists survive)."""
    out, cur, depth, quoted, esc = [], [], 0, False, False
    for ch in text:
        if quoted:
            cur.append(ch)
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                quoted = False
            continue
        if ch == '"':
            quoted = True
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append("".join(cur))
            cur = []
            continue
        cur.append(ch)
    out.append("".join(cur))
    return out


def parse_set(spec: str) -> tuple[str, list[Any]]:
    """``"a.b=1,2,3"`` -> ``("a.b", [1, 2, 3])``. Raises ValueError with a reason."""
    path, sep, values = spec.partition("=")
    path = path.strip()
    if not sep or not path:
        raise ValueError(f"--set {spec!r}: expected PATH=V1[,V2...], e.g. parameters.overrides.normal_cohesion_Pa=5e8,1e9")
    if any(not part for part in path.split(".")):
        raise ValueError(f"--set {spec!r}: empty key in the dotted path {path!r}")
    items = _split_values(values)
    if any(not v.strip() for v in items):
        raise ValueError(f"--set {spec!r}: an empty value (two commas in a row, or nothing after '=')")
    return path, [parse_value(v) for v in items]


def expand(sets: Sequence[tuple[str, Sequence[Any]]], grid: bool = False) -> list[dict[str, Any]]:
    """The list of points: one ``{path: value}`` per child job.

    Zipped (default): every list has the same length n (a 1-value list is repeated), n points.
    Grid: the cartesian product, the last --set varying fastest.
    """
    if not sets:
        raise ValueError("a sweep needs at least one --set PATH=V1,V2,...")
    paths = [p for p, _ in sets]
    dup = {p for p in paths if paths.count(p) > 1}
    if dup:
        raise ValueError(f"path set twice: {', '.join(sorted(dup))}")
    if grid:
        return [dict(zip(paths, combo)) for combo in itertools.product(*[list(v) for _, v in sets])]
    lengths = {len(v) for _, v in sets if len(v) != 1}
    if len(lengths) > 1:
        desc = ", ".join(f"{p} has {len(v)}" for p, v in sets)
        raise ValueError(f"zipped --set lists must have the same length (or one value): {desc}; use --grid for all combinations")
    n = lengths.pop() if lengths else 1
    return [{p: (v[0] if len(v) == 1 else v[i]) for p, v in sets} for i in range(n)]


def _key(part: str) -> Any:
    return int(part) if part.isdigit() else part


def set_path(doc: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    """Set a dotted path in ``doc`` in place (creating objects on the way); returns ``doc``.

    A numeric part indexes a list. ``parameters.overrides.X`` on a job whose ``parameters`` is a set name
    becomes ``{"set": NAME, "overrides": {X: value}}``; on inline parameters it sets ``inline.X``.
    """
    parts = path.split(".")
    if parts[0] == "parameters" and len(parts) >= 3 and parts[1] == "overrides":
        p = doc.get("parameters")
        if isinstance(p, str):
            doc["parameters"] = {"set": p, "overrides": {}}
        elif isinstance(p, dict) and "inline" in p:
            parts = ["parameters", "inline"] + parts[2:]
        elif p is None:
            raise ValueError(f"{path}: the base job names no parameter set to override")
    node: Any = doc
    for i, part in enumerate(parts[:-1]):
        k = _key(part)
        if isinstance(node, list):
            if not isinstance(k, int) or k >= len(node):
                raise ValueError(f"{path}: no index {part} in the list at {'.'.join(parts[:i]) or '(top)'}")
            node = node[k]
            continue
        if not isinstance(node, dict):
            raise ValueError(f"{path}: {'.'.join(parts[:i])} is not an object")
        nxt = node.get(part)
        if nxt is None:
            nxt = {}
            node[part] = nxt
        elif not isinstance(nxt, (dict, list)):
            raise ValueError(f"{path}: {'.'.join(parts[:i + 1])} is a {type(nxt).__name__}, not an object")
        node = nxt
    last = parts[-1]
    if isinstance(node, list):
        k = _key(last)
        if not isinstance(k, int) or k > len(node):
            raise ValueError(f"{path}: no index {last} in the list")
        if k == len(node):
            node.append(value)
        else:
            node[k] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise ValueError(f"{path}: cannot set a key inside a {type(node).__name__}")
    return doc


def get_path(doc: Any, path: str, default: Any = None) -> Any:
    node = doc
    for part in path.split("."):
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            return default
    return node


def apply_overrides(base: dict[str, Any], point: dict[str, Any]) -> dict[str, Any]:
    """A deep copy of ``base`` with every ``{path: value}`` of ``point`` set."""
    job = copy.deepcopy(base)
    for path, value in point.items():
        set_path(job, path, value)
    return job


def _fmt(v: Any) -> str:
    if isinstance(v, (dict, list)):
        return json.dumps(v, separators=(",", ":"))
    if v is None:
        return ""
    return str(v)


def child_jobs(base: dict[str, Any], points: list[dict[str, Any]], label: str | None = None) -> list[dict[str, Any]]:
    """The child jobs of a client-side sweep, labelled ``LABEL [sweep i/n: path=value ...]``."""
    stem = label if label is not None else base.get("label", "sweep")
    out = []
    for i, point in enumerate(points, 1):
        job = apply_overrides(base, point)
        desc = " ".join(f"{p.rsplit('.', 1)[-1]}={_fmt(v)}" for p, v in point.items())
        job["label"] = f"{stem} [sweep {i}/{len(points)}: {desc}]"[:500]
        out.append(job)
    return out


def rows_for_children(points: list[dict[str, Any]], jobs: list[dict[str, Any]]) -> tuple[list[str], list[list[Any]]]:
    """The sweep table: override paths, METRICS, job_id, status; one row per child (final job dicts)."""
    paths = list(points[0].keys()) if points else []
    header = paths + METRICS + TRAILER
    rows = []
    for point, job in zip(points, jobs):
        summary = job.get("summary") or {}
        row = [point.get(p) for p in paths]
        row += [summary.get(m) for m in METRICS]
        row += [job.get("id"), job.get("status")]
        rows.append(row)
    return header, rows


def write_csv(path_or_file: Any, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> None:
    """Write a CSV (RFC 4180, "\\n" line ends); None is an empty cell, floats keep full precision."""
    def cell(v: Any) -> Any:
        if v is None:
            return ""
        if isinstance(v, float):
            return repr(v)
        if isinstance(v, (dict, list)):
            return json.dumps(v, separators=(",", ":"))
        return v

    def emit(f: Any) -> None:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(list(header))
        for r in rows:
            w.writerow([cell(v) for v in r])

    if hasattr(path_or_file, "write"):
        emit(path_or_file)
    elif path_or_file in (None, "-"):
        emit(sys.stdout)
    else:
        with open(path_or_file, "w", newline="", encoding="utf-8") as f:
            emit(f)


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    buf = io.StringIO()
    write_csv(buf, header, rows)
    return buf.getvalue()


class SweepResult:
    """What a sweep produced: the table (header, rows), the job ids, and whether the server ran it."""

    def __init__(self, header: list[str], rows: list[list[Any]], jobs: list[dict[str, Any]], mode: str,
                 parent: dict[str, Any] | None = None):
        self.header = header
        self.rows = rows
        self.jobs = jobs
        self.mode = mode  # "server" (one sweep job) or "client" (children submitted one by one)
        self.parent = parent

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [j for j in self.jobs if j.get("status") != "succeeded"]

    def records(self) -> list[dict[str, Any]]:
        return [dict(zip(self.header, r)) for r in self.rows]

    def to_dict(self) -> dict[str, Any]:
        d = {"mode": self.mode, "columns": self.header, "rows": self.rows,
             "jobs": [{"id": j.get("id"), "status": j.get("status")} for j in self.jobs]}
        if self.parent is not None:
            d["parent_id"] = self.parent.get("id")
            d["status"] = self.parent.get("status")
        return d


def sweep_job(base: dict[str, Any], sets: Sequence[tuple[str, Sequence[Any]]], grid: bool,
              label: str | None = None) -> dict[str, Any]:
    """The body of a server-side ``sweep`` job."""
    body: dict[str, Any] = {"kind": "sweep", "base": base}
    if label is not None:
        body["label"] = label
    elif base.get("label"):
        body["label"] = f"sweep of {base['label']}"[:500]
    if grid:
        body["grid"] = {p: list(v) for p, v in sets}
    else:
        body["overrides"] = expand(sets, grid=False)
    return body


def _table_from_server(result: Any) -> tuple[list[str], list[list[Any]]] | None:
    """Accept the shapes a server sweep result may take: {columns, rows}, {table: {columns, rows}},
    or a list of row objects (under rows/children/table)."""
    if not isinstance(result, dict):
        return None
    for cand in (result.get("table"), result):
        if isinstance(cand, dict) and isinstance(cand.get("columns"), list) and isinstance(cand.get("rows"), list):
            cols = [str(c) for c in cand["columns"]]
            rows = [list(r.values()) if isinstance(r, dict) else list(r) for r in cand["rows"]]
            return cols, rows
    for key in ("rows", "children", "table"):
        items = result.get(key)
        if isinstance(items, list) and items and all(isinstance(r, dict) for r in items):
            cols: list[str] = []
            flat_rows = []
            for r in items:
                flat = {}
                for k, v in r.items():
                    if isinstance(v, dict) and k in ("overrides", "summary", "metrics"):
                        flat.update(v)
                    else:
                        flat[k] = v
                flat_rows.append(flat)
                for k in flat:
                    if k not in cols:
                        cols.append(k)
            return cols, [[r.get(c) for c in cols] for r in flat_rows]
    return None


def _children_of(client: Client, parent: dict[str, Any]) -> list[dict[str, Any]]:
    """The child jobs of a server sweep: from the parent's own list when it has one, else the jobs listed
    with ``parent_id`` = the parent (a server without that filter lists every job: they are filtered here)."""
    ids = parent.get("children") or (parent.get("summary") or {}).get("children")
    if isinstance(ids, list) and ids:
        out = []
        for c in ids:
            cid = c.get("id") or c.get("job_id") if isinstance(c, dict) else c
            if cid:
                out.append(client.get_job(cid))
        return out
    pid = parent.get("id")
    return [j for j in client.list_jobs(parent_id=pid, page_size=200, limit=20000) if j.get("parent_id") == pid]


def run_sweep(client: Client, base: dict[str, Any], sets: Sequence[tuple[str, Sequence[Any]]], grid: bool = False,
              progress: bool = True, label: str | None = None, mode: str = "auto", poll_interval: float = 1.0,
              timeout: float | None = None, stream: Any = None) -> SweepResult:
    """Run a sweep and return its table.

    ``mode``: "server" (a ``sweep`` job), "client" (children submitted here), or "auto" (server if its
    OpenAPI document lists the ``sweep`` kind, else client).
    """
    points = expand(sets, grid=grid)
    for point in points:  # fail early, before anything is submitted, on a path that cannot be set
        apply_overrides(base, point)
    parent = None
    if mode == "auto":
        has = client.has_kind("sweep")
        if has is None:
            # The OpenAPI document does not say (missing, or its kinds sit behind external $refs): ask by
            # submitting; a server without the kind answers 422 naming /kind, and nothing is queued.
            try:
                parent = client.submit_job(sweep_job(base, sets, grid, label))
                mode = "server"
            except ValidationError as e:
                if not any(fe.pointer == "/kind" for fe in e.errors):
                    raise
                mode = "client"
        else:
            mode = "server" if has else "client"
    if mode == "server":
        if parent is None:
            parent = client.submit_job(sweep_job(base, sets, grid, label))
        final = client.wait(parent, progress=progress, timeout=timeout, poll_interval=poll_interval,
                            stream=stream, label=f"sweep {parent['id']}")
        table = None
        if final.get("status") == "succeeded":
            table = _table_from_server(client.result(final))
            if table is None:
                table = _table_from_server(final.get("summary") or {})
        children = _children_of(client, final)
        if table is None:
            children.sort(key=lambda j: j.get("created_at", ""))
            full = [client.get_job(j["id"]) for j in children]
            table = rows_for_children(points, full) if len(full) == len(points) else (METRICS, [])
        columns, rows = list(table[0]), [list(r) for r in table[1]]
        if "job_id" not in columns:
            # The server ran the children inside the sweep job itself: that job is where each row came from.
            columns.append("job_id")
            rows = [r + [final.get("id", parent["id"])] for r in rows]
        return SweepResult(columns, rows, children, "server", final)
    if mode != "client":
        raise ValueError("mode must be auto, server or client")
    return _run_client_side(client, base, points, progress, label, poll_interval, timeout, stream)


def _run_client_side(client: Client, base: dict[str, Any], points: list[dict[str, Any]], progress: bool,
                     label: str | None, poll_interval: float, timeout: float | None, stream: Any) -> SweepResult:
    jobs = child_jobs(base, points, label)
    submitted: list[dict[str, Any]] = []
    try:
        for job in jobs:
            submitted.append(client.submit_job(job))
    except ValidationError as e:
        # One bad child: cancel the ones already queued so the sweep is all or nothing.
        for j in submitted:
            try:
                client.cancel(j)
            except Exception:  # noqa: BLE001 - best effort
                pass
        raise e
    n = len(submitted)
    bar = ProgressBar(label=f"sweep of {n}", stream=stream) if progress else NullProgress()
    deadline = None if timeout is None else time.monotonic() + timeout
    final: dict[int, dict[str, Any]] = {}  # by position: one entry per child
    try:
        while len(final) < n:
            fractions = []
            for i, j in enumerate(submitted):
                if i in final:
                    fractions.append(1.0)
                    continue
                cur = client.get_job(j)
                if cur.get("status") in TERMINAL_STATUSES:
                    final[i] = cur
                    fractions.append(1.0)
                else:
                    fractions.append(float((cur.get("progress") or {}).get("fraction") or 0.0))
            bar.update(fraction=sum(fractions) / n, message=f"{len(final)}/{n} done", status="running")
            if len(final) == n:
                break
            if deadline is not None and time.monotonic() > deadline:
                pending = ",".join(j["id"] for i, j in enumerate(submitted) if i not in final)
                raise WaitTimeout(pending, timeout or 0)
            time.sleep(poll_interval)
    except BaseException:
        bar.close()
        raise
    done = [final[i] for i in range(n)]
    bad = sum(1 for j in done if j.get("status") != "succeeded")
    bar.close("succeeded" if not bad else f"{bad} of {n} not succeeded")
    header, rows = rows_for_children(points, done)
    return SweepResult(header, rows, done, "client")
