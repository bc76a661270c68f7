"""``python3 -m gmdem_client``: the command line of gmdemd.

Exit codes: 0 success; 1 the job failed or was cancelled (or the server failed the request); 2 usage or
validation error (each ``pointer: message`` printed on its own line); 3 server unreachable.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any, Sequence

from . import __version__
from .client import TERMINAL_STATUSES, Client, job_id_of
from .errors import (
    Conflict,
    GmdemError,
    JobFailed,
    NotFound,
    ProblemError,
    ServerUnreachable,
    Unauthorized,
    ValidationError,
    WaitTimeout,
)
from .progress import format_duration

EXIT_OK, EXIT_JOB_FAILED, EXIT_USAGE, EXIT_UNREACHABLE = 0, 1, 2, 3


class UsageError(Exception):
    """A mistake in the command line or its input files (exit 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse exits 2 too; keep its usage line
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


# ---------------------------------------------------------------------- output helpers

class Out:
    def __init__(self, as_json: bool):
        self.as_json = as_json

    def json(self, obj: Any) -> None:
        sys.stdout.write(json.dumps(obj, indent=2, sort_keys=False) + "\n")

    def text(self, s: str = "") -> None:
        sys.stdout.write(s + "\n")

    def emit(self, obj: Any, text: str | None = None) -> None:
        if self.as_json:
            self.json(obj)
        elif text is not None:
            self.text(text)


def _load_json_file(path: str, what: str = "job") -> Any:
    try:
        if path == "-":
            return json.load(sys.stdin)
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except json.JSONDecodeError as e:
        raise UsageError(f"{path}: not valid JSON ({e.msg} at line {e.lineno} column {e.colno})") from None
    except OSError as e:
        raise UsageError(f"{path}: cannot read {what} file: {e.strerror or e}") from None


def _fmt_num(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _job_line(j: dict[str, Any]) -> str:
    p = j.get("progress") or {}
    frac = p.get("fraction")
    pct = f"{100 * frac:5.1f}%" if isinstance(frac, (int, float)) else "    -"
    return f"{j.get('id', '?'):<28} {j.get('kind', ''):<10} {j.get('status', ''):<10} {pct}  {j.get('label', '')}"


def _status_text(j: dict[str, Any]) -> str:
    lines = [f"job {j.get('id')}: {j.get('status')}"]
    lines.append(f"  kind      {j.get('kind')}" + (f"   label: {j['label']}" if j.get("label") else ""))
    p = j.get("progress") or {}
    if p:
        frac = p.get("fraction")
        pct = f"{100 * frac:.1f}%" if isinstance(frac, (int, float)) else "-"
        eta = p.get("eta_s")
        left = f"  about {format_duration(eta)} left" if isinstance(eta, (int, float)) and eta >= 0 else ""
        lines.append(f"  progress  {pct}  step {p.get('step', '-')}{left}"
                     + (f"  {p['message']}" if p.get("message") else ""))
    params = j.get("parameters") or {}
    if params.get("set"):
        lines.append(f"  params    {params['set']} revision {params.get('revision')}")
    for k in ("created_at", "started_at", "finished_at"):
        if j.get(k):
            lines.append(f"  {k:<12}{j[k]}")
    if "attempts" in j:
        lines.append(f"  attempts  {j.get('attempts')} of {j.get('max_attempts', '?')}")
    if j.get("engine_version"):
        lines.append(f"  engine    {j['engine_version']}")
    if j.get("summary"):
        s = j["summary"]
        keys = [k for k in ("peak_force_N", "yield_strength_kN_per_m", "elongation_at_yield", "secant_modulus_MPa",
                            "puncture_resistance_N", "broken_bonds", "steps", "wall_seconds") if k in s]
        lines.append("  summary   " + ", ".join(f"{k}={_fmt_num(s[k])}" for k in keys))
    if j.get("problem"):
        pr = j["problem"]
        lines.append(f"  problem   {pr.get('title', '')}: {pr.get('detail', '')}")
    return "\n".join(lines)


def _flat_text(d: Any, prefix: str = "") -> list[str]:
    lines = []
    if isinstance(d, dict):
        for k, v in d.items():
            key = f"{prefix}.{k}" if prefix else str(k)
            if isinstance(v, dict):
                lines += _flat_text(v, key)
            else:
                lines.append(f"{key}: {_fmt_num(v) if not isinstance(v, list) else json.dumps(v)}")
    else:
        lines.append(f"{prefix}: {d}")
    return lines


def _exit_for_job(j: dict[str, Any]) -> int:
    return EXIT_OK if j.get("status") == "succeeded" else EXIT_JOB_FAILED


def _progress_on(args: argparse.Namespace) -> bool:
    return not getattr(args, "no_progress", False) and not getattr(args, "quiet", False)


# ---------------------------------------------------------------------- subcommands

def cmd_submit(c: Client, args: argparse.Namespace, out: Out) -> int:
    job = _load_json_file(args.job)
    if not isinstance(job, dict):
        raise UsageError(f"{args.job}: a job is a JSON object")
    if args.label is not None:
        job["label"] = args.label
    if args.priority is not None:
        job["priority"] = args.priority
    j = c.submit_job(job, idempotency_key=args.idempotency_key)
    if not args.wait:
        out.emit(j, j["id"])
        return EXIT_OK
    if not out.as_json:
        print(f"submitted {j['id']}", file=sys.stderr)
    final = c.wait(j, progress=_progress_on(args), timeout=args.timeout)
    out.emit(final, _status_text(final))
    return _exit_for_job(final)


def cmd_status(c: Client, args: argparse.Namespace, out: Out) -> int:
    j = c.get_job(args.job)
    out.emit(j, _status_text(j))
    return EXIT_OK


def cmd_wait(c: Client, args: argparse.Namespace, out: Out) -> int:
    final = c.wait(args.job, progress=_progress_on(args), timeout=args.timeout, use_events=not args.poll)
    out.emit(final, _status_text(final))
    return _exit_for_job(final)


def _explain_no_result(c: Client, job: str, e: Conflict) -> int:
    try:
        j = c.get_job(job)
    except GmdemError:
        raise e from None
    if j.get("status") in ("failed", "cancelled"):
        pr = j.get("problem") or {}
        why = f": {pr.get('detail') or pr.get('title')}" if pr else ""
        print(f"job {j['id']} {j['status']}{why}", file=sys.stderr)
        return EXIT_JOB_FAILED
    raise e


def cmd_result(c: Client, args: argparse.Namespace, out: Out) -> int:
    try:
        r = c.result(args.job)
    except Conflict as e:
        return _explain_no_result(c, args.job, e)
    out.emit(r, "\n".join(_flat_text(r)))
    return EXIT_OK


def cmd_curve(c: Client, args: argparse.Namespace, out: Out) -> int:
    try:
        if args.csv:
            text = c.curve(args.job, format="csv")
            if args.output and args.output != "-":
                with open(args.output, "w", encoding="utf-8", newline="") as f:
                    f.write(text)
                out.emit({"job_id": args.job, "path": args.output, "format": "csv"}, f"wrote {args.output}")
            else:
                sys.stdout.write(text)
            return EXIT_OK
        curve = c.curve(args.job, format="json")
    except Conflict as e:
        return _explain_no_result(c, args.job, e)
    if args.output and args.output != "-":
        with open(args.output, "w", encoding="utf-8") as f:
            json.dump(curve, f)
            f.write("\n")
        out.emit({"job_id": args.job, "path": args.output, "format": "json"}, f"wrote {args.output}")
    else:
        out.json(curve)
    return EXIT_OK


def cmd_artifacts(c: Client, args: argparse.Namespace, out: Out) -> int:
    if args.download:
        dest = args.output or args.download
        n = c.download_artifact(args.job, args.download, dest)
        final = os.path.join(dest, args.download) if os.path.isdir(dest) else dest
        out.emit({"job_id": args.job, "name": args.download, "path": final, "size_bytes": n},
                 f"wrote {final} ({n} bytes)")
        return EXIT_OK
    if args.output:
        raise UsageError("-o/--output goes with --download NAME")
    arts = c.artifacts(args.job)
    text = "\n".join(f"{a.get('name', ''):<32} {a.get('size_bytes', ''):>12}  {a.get('content_type', '')}" for a in arts)
    out.emit({"job_id": job_id_of(args.job), "artifacts": arts}, text if arts else "(no artifacts)")
    return EXIT_OK


def cmd_cancel(c: Client, args: argparse.Namespace, out: Out) -> int:
    j = c.cancel(args.job)
    msg = f"job {j.get('id')}: {j.get('status')}"
    if j.get("status") not in TERMINAL_STATUSES:
        msg += " (cancel requested; it stops within about a second)"
    out.emit(j, msg)
    return EXIT_OK


def cmd_list(c: Client, args: argparse.Namespace, out: Out) -> int:
    parent = job_id_of(args.parent) if args.parent else None
    jobs = list(c.list_jobs(status=args.status, kind=args.kind, label=args.label, parent_id=parent,
                            page_size=min(args.limit, 1000) if args.limit else None, limit=args.limit or None))
    if out.as_json:
        out.json({"jobs": jobs})
    else:
        for j in jobs:
            out.text(_job_line(j))
    return EXIT_OK


def cmd_params(c: Client, args: argparse.Namespace, out: Out) -> int:
    if args.params_cmd == "list":
        sets = c.list_parameter_sets()
        out.emit({"parameter_sets": sets},
                 "\n".join(f"{s.get('name'):<32} rev {s.get('revision')}  {s.get('description', '')[:80]}" for s in sets))
        return EXIT_OK
    if args.params_cmd == "get":
        s = c.get_parameter_set(args.name, revision=args.revision)
        if out.as_json:
            out.json(s)
        else:
            out.text(f"{s.get('name')} revision {s.get('revision')} ({s.get('created_at', '')})")
            if s.get("description"):
                out.text(f"  {s['description']}")
            for k, v in (s.get("parameters") or {}).items():
                out.text(f"  {k:<26} {_fmt_num(v)}")
        return EXIT_OK
    if args.params_cmd == "create":
        doc = _load_json_file(args.file, "parameter set")
        if not isinstance(doc, dict):
            raise UsageError(f"{args.file}: a parameter set is a JSON object {{name, description?, source?, parameters}}")
        if args.name:
            doc["name"] = args.name
        s = c.create_parameter_set(doc)
        out.emit(s, f"{s.get('name')} revision {s.get('revision')}")
        return EXIT_OK
    raise UsageError("params: choose list, get NAME or create FILE")


def _dataset_text(d: dict[str, Any]) -> str:
    doc = d.get("dataset") or {}
    m = doc.get("material") or {}
    lines = [f"{d.get('name')} revision {d.get('revision')} ({d.get('created_at', '')}): "
             f"{m.get('polymer', '?')} {_fmt_num(m.get('thickness_mm', '?'))} mm, {d.get('test_count', 0)} test(s)"]
    for t in doc.get("tests", []):
        cond = f"{_fmt_num(t.get('speed_mm_min'))} mm/min {_fmt_num(t.get('temperature_C'))} C"
        if t.get("direction"):
            cond += f" {t['direction']}"
        if t.get("thickness_mm"):
            cond += f" {_fmt_num(t['thickness_mm'])} mm"
        has = []
        if t.get("curve"):
            has.append(f"curve {len(t['curve'].get('rows', []))} points")
        if t.get("summary"):
            has.append(", ".join(f"{k}={_fmt_num(v)}" for k, v in t["summary"].items()))
        lines.append(f"  {t.get('id', '?'):<24} {t.get('kind', ''):<9} {t.get('standard', ''):<15} {cond:<24} "
                     + "; ".join(has))
    return "\n".join(lines)


def cmd_datasets(c: Client, args: argparse.Namespace, out: Out) -> int:
    if args.datasets_cmd == "list":
        ds = c.datasets()
        out.emit({"datasets": ds},
                 "\n".join(f"{d.get('name'):<32} rev {d.get('revision')}  {d.get('test_count')} test(s)  "
                           f"{d.get('created_at', '')}" for d in ds))
        return EXIT_OK
    if args.datasets_cmd == "show":
        d = c.dataset(args.name, revision=args.revision)
        out.emit(d, _dataset_text(d))
        return EXIT_OK
    if args.datasets_cmd == "post":
        doc = _load_json_file(args.file, "dataset")
        if not isinstance(doc, dict):
            raise UsageError(f"{args.file}: a dataset is a JSON object {{name, material, notes?, tests}}")
        if args.name:
            doc["name"] = args.name
        d = c.post_dataset(doc)
        new = c.last_status == 201
        out.emit(d, f"{d.get('name')} revision {d.get('revision')}"
                    + ("" if new else " (unchanged: the same document as the latest revision)"))
        return EXIT_OK
    if args.datasets_cmd == "import":
        from .dataset_csv import CsvImportError, build_dataset
        defaults = {"kind": args.kind, "standard": args.standard, "speed_mm_min": args.speed_mm_min,
                    "temperature_C": args.temperature_C, "direction": args.direction,
                    "thickness_mm": args.test_thickness_mm}
        material = {"polymer": args.polymer, "thickness_mm": args.thickness_mm, "description": args.description}
        try:
            doc = build_dataset(args.name, material, args.csv, defaults, notes=args.note or None)
        except CsvImportError as e:
            raise UsageError(str(e)) from None
        if args.output:
            try:
                with open(args.output, "w", encoding="utf-8") as f:
                    f.write(json.dumps(doc, indent=2) + "\n")
            except OSError as e:
                raise UsageError(f"{args.output}: cannot write: {e.strerror or e}") from None
        if args.post:
            d = c.post_dataset(doc)
            out.emit(d, f"{d.get('name')} revision {d.get('revision')}: {d.get('test_count')} test(s)"
                        + ("" if c.last_status == 201 else " (unchanged: the same document as the latest revision)"))
        elif not args.output:
            out.json(doc)
        return EXIT_OK
    raise UsageError("datasets: choose list, show NAME, post FILE or import CSV...")


def cmd_sweep(c: Client, args: argparse.Namespace, out: Out) -> int:
    from .sweep import parse_set, run_sweep, write_csv

    base = _load_json_file(args.base)
    if not isinstance(base, dict):
        raise UsageError(f"{args.base}: a job is a JSON object")
    try:
        sets = [parse_set(s) for s in args.set]
    except ValueError as e:
        raise UsageError(str(e)) from None
    mode = "server" if args.server_side else "client" if args.client_side else "auto"
    try:
        res = run_sweep(c, base, sets, grid=args.grid, progress=_progress_on(args), label=args.label, mode=mode,
                        timeout=args.timeout)
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.output and args.output != "-":
        write_csv(args.output, res.header, res.rows)
    elif not out.as_json:
        write_csv(sys.stdout, res.header, res.rows)
    if out.as_json:
        d = res.to_dict()
        if args.output:
            d["path"] = args.output
        out.json(d)
    elif args.output and args.output != "-":
        where = "server sweep job " + res.parent["id"] if res.parent else f"{len(res.jobs)} jobs"
        print(f"wrote {args.output}: {len(res.rows)} rows ({where})", file=sys.stderr)
    bad = res.failed
    if res.parent is not None and res.parent.get("status") != "succeeded":
        return EXIT_JOB_FAILED
    if bad:
        print(f"{len(bad)} of {len(res.jobs)} jobs did not succeed: " +
              ", ".join(f"{j.get('id')} {j.get('status')}" for j in bad), file=sys.stderr)
        return EXIT_JOB_FAILED
    return EXIT_OK


def cmd_discrepancy(c: Client, args: argparse.Namespace, out: Out) -> int:
    from .discrepancy import build_job, findings_table, plot_overlays

    source: Any = args.source
    if os.path.exists(args.source) or args.source == "-":
        source = _load_json_file(args.source, "dataset or discrepancy job")
    templates = {k: _load_json_file(getattr(args, k), k + " template") if getattr(args, k) else None
                 for k in ("tensile", "puncture")}
    try:
        job = build_job(source, start=args.start, tensile=templates["tensile"], puncture=templates["puncture"],
                        label=args.label)
    except ValueError as e:
        raise UsageError(str(e)) from None
    j = c.submit_job(job)
    jid = j["id"]
    if not out.as_json:
        print(f"submitted discrepancy job {jid}", file=sys.stderr)
    j = c.wait(jid, progress=_progress_on(args), timeout=args.timeout)
    if j.get("status") != "succeeded":
        out.emit(j, _status_text(j))
        return _exit_for_job(j)
    report = c.result(jid)
    pngs: list[str] = []
    if args.plot:
        os.makedirs(args.plot, exist_ok=True)
        path = os.path.join(args.plot, "overlays.json")
        c.download_artifact(jid, "overlays.json", path)
        with open(path, encoding="utf-8") as f:
            pngs = plot_overlays(json.load(f), args.plot)
        if not pngs and not out.as_json:
            print(f"matplotlib is not importable: overlays saved as {path} only", file=sys.stderr)
    out.emit({"job_id": jid, "report": report, "plots": pngs}, findings_table(report) +
             (f"\nwrote {len(pngs)} overlay plots in {args.plot}" if pngs else ""))
    return EXIT_OK


def _pick(columns: list[str], wanted: str | None, preferred: Sequence[str]) -> int:
    if wanted:
        if wanted not in columns:
            raise UsageError(f"no column {wanted!r}; the curve has {', '.join(columns)}")
        return columns.index(wanted)
    for p in preferred:
        if p in columns:
            return columns.index(p)
    return 0


def cmd_plot(c: Client, args: argparse.Namespace, out: Out) -> int:
    try:
        curve = c.curve(args.job, format="json")
    except Conflict as e:
        return _explain_no_result(c, args.job, e)
    cols = [str(x) for x in curve.get("columns", [])]
    rows = curve.get("rows", [])
    jid = job_id_of(args.job)
    xi = _pick(cols, args.x, ["displacement_mm", "strain"])
    yi = _pick(cols, args.y, ["force_N"])
    stem = args.output or f"{jid}-curve.png"
    if stem.endswith(".csv"):
        stem = stem[:-4] + ".png"
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception as e:  # noqa: BLE001 - any import failure means "no plotting here"
        from .sweep import write_csv

        csv_path = stem[:-4] + ".csv" if stem.endswith(".png") else stem + ".csv"
        write_csv(csv_path, cols, rows)
        msg = f"matplotlib is not importable ({type(e).__name__}: {e}); wrote the curve as CSV: {csv_path}"
        print(msg, file=sys.stderr)
        out.emit({"job_id": jid, "csv": csv_path, "png": None}, None)
        return EXIT_OK
    label = ""
    try:
        j = c.get_job(jid)
        label = j.get("label") or ""
    except GmdemError:
        pass
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    ax.plot([r[xi] for r in rows], [r[yi] for r in rows], lw=1.4)
    ax.set_xlabel(cols[xi] if cols else "x")
    ax.set_ylabel(cols[yi] if cols else "y")
    ax.set_title(f"{jid}" + (f"\n{label}" if label else ""), fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(stem)
    plt.close(fig)
    out.emit({"job_id": jid, "png": stem, "points": len(rows)}, f"wrote {stem} ({len(rows)} points)")
    return EXIT_OK


def cmd_health(c: Client, args: argparse.Namespace, out: Out) -> int:
    h = c.health()
    out.emit(h, f"{c.url}: {h.get('status')} (engine {h.get('engine_version', '?')})")
    return EXIT_OK


# ---------------------------------------------------------------------- parser

def build_parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    g = common.add_argument_group("server")
    # SUPPRESS so the options can be given before or after the subcommand without one undoing the other.
    g.add_argument("--url", default=argparse.SUPPRESS,
                   help="gmdemd base URL (default $GMDEM_URL, else http://127.0.0.1:8080)")
    g.add_argument("--token", default=argparse.SUPPRESS,
                   help="bearer token (default $GMDEM_TOKEN); prefer the variable: arguments show in ps")
    g.add_argument("--json", action="store_true", default=argparse.SUPPRESS, help="machine-readable output on stdout")
    g.add_argument("--retries", type=int, default=argparse.SUPPRESS,
                   help="retries on connection errors (default 3; HTTP errors are never retried)")
    g.add_argument("--timeout-http", type=float, default=argparse.SUPPRESS, dest="http_timeout",
                   help="seconds per HTTP request (default 30)")

    # Installed, the command is gmdem-client (client/pyproject.toml); from a checkout, python3 -m gmdem_client.
    prog = "gmdem-client" if os.path.basename(sys.argv[0]) == "gmdem-client" else "python3 -m gmdem_client"
    p = _Parser(prog=prog, parents=[common],
                description="Command-line client of gmdemd, the gmdem job server.",
                epilog="exit codes: 0 success, 1 job failed or cancelled, 2 usage or validation error, "
                       "3 server unreachable")
    p.add_argument("--version", action="version", version=f"gmdem_client {__version__}")
    sub = p.add_subparsers(dest="cmd", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def add(name: str, help: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help, description=help, parents=[common])

    def progress_opts(sp: argparse.ArgumentParser) -> None:
        sp.add_argument("--no-progress", action="store_true", help="no progress display on stderr")
        sp.add_argument("--timeout", type=float, default=None, help="give up waiting after this many seconds")

    sp = add("submit", "submit a job file (JSON)")
    sp.add_argument("job", metavar="JOB.json", help="job file, '-' for stdin")
    sp.add_argument("--wait", action="store_true", help="wait for the job to end; exit 1 if it fails")
    sp.add_argument("--label", help="set the job's label")
    sp.add_argument("--priority", type=int, help="set the job's priority (higher runs first)")
    sp.add_argument("--idempotency-key", help="resubmitting with the same key returns the same job")
    progress_opts(sp)
    sp.set_defaults(func=cmd_submit)

    sp = add("status", "show a job")
    sp.add_argument("job", metavar="JOB")
    sp.set_defaults(func=cmd_status)

    sp = add("wait", "wait for a job to end (exit 1 if it failed or was cancelled)")
    sp.add_argument("job", metavar="JOB")
    sp.add_argument("--poll", action="store_true", help="poll instead of following the event stream")
    progress_opts(sp)
    sp.set_defaults(func=cmd_wait)

    sp = add("result", "print a succeeded job's result summary")
    sp.add_argument("job", metavar="JOB")
    sp.set_defaults(func=cmd_result)

    sp = add("curve", "print or save a job's force-displacement curve")
    sp.add_argument("job", metavar="JOB")
    sp.add_argument("--csv", action="store_true", help="CSV instead of JSON")
    sp.add_argument("-o", "--output", metavar="FILE", help="write to FILE instead of stdout")
    sp.set_defaults(func=cmd_curve)

    sp = add("artifacts", "list a job's files, or download one")
    sp.add_argument("job", metavar="JOB")
    sp.add_argument("--download", metavar="NAME", help="download artifact NAME (e.g. result.h5)")
    sp.add_argument("-o", "--output", metavar="PATH", help="file or folder to download into (default ./NAME)")
    sp.set_defaults(func=cmd_artifacts)

    sp = add("cancel", "cancel a queued or running job")
    sp.add_argument("job", metavar="JOB")
    sp.set_defaults(func=cmd_cancel)

    sp = add("list", "list jobs, newest first")
    sp.add_argument("--status", choices=["queued", "running", "succeeded", "failed", "cancelled"])
    sp.add_argument("--kind")
    sp.add_argument("--label")
    sp.add_argument("--parent", metavar="JOB", help="only the children of JOB (a sweep's or calibration's runs)")
    sp.add_argument("--limit", type=int, default=50, help="at most this many jobs (0 = all; default 50)")
    sp.set_defaults(func=cmd_list)

    sp = add("params", "parameter sets: list | get NAME [--revision K] | create FILE")
    psub = sp.add_subparsers(dest="params_cmd", metavar="ACTION", parser_class=_Parser)
    psub.required = True
    pl = psub.add_parser("list", help="every set's latest revision", parents=[common])
    pl.set_defaults(func=cmd_params)
    pg = psub.add_parser("get", help="one set", parents=[common])
    pg.add_argument("name", metavar="NAME")
    pg.add_argument("--revision", type=int, help="that revision (default: the latest)")
    pg.set_defaults(func=cmd_params)
    pc = psub.add_parser("create", help="write a new revision from FILE {name, description?, source?, parameters}",
                         parents=[common])
    pc.add_argument("file", metavar="FILE")
    pc.add_argument("--name", help="override the file's name")
    pc.set_defaults(func=cmd_params)

    sp = add("datasets", "measured datasets: list | show NAME [--revision K] | post FILE | import CSV...")
    dsub = sp.add_subparsers(dest="datasets_cmd", metavar="ACTION", parser_class=_Parser)
    dsub.required = True
    dl = dsub.add_parser("list", help="every dataset's latest revision", parents=[common])
    dl.set_defaults(func=cmd_datasets)
    ds = dsub.add_parser("show", help="one dataset: its tests and their conditions", parents=[common])
    ds.add_argument("name", metavar="NAME")
    ds.add_argument("--revision", type=int, help="that revision (default: the latest)")
    ds.set_defaults(func=cmd_datasets)
    dp = dsub.add_parser("post", help="write a new revision from FILE (schemas/dataset.schema.json)", parents=[common])
    dp.add_argument("file", metavar="FILE", help="dataset file, '-' for stdin")
    dp.add_argument("--name", help="override the file's name")
    dp.set_defaults(func=cmd_datasets)
    di = dsub.add_parser(
        "import", parents=[common],
        help="build a dataset from CSV files, one test per file (header row = the columns)",
        description="Build a dataset from CSV files, one test per file. A file's header row names its columns: "
                    "strain,force_per_width_kN_per_m (tensile) or displacement_mm,force_N (puncture). The flags "
                    "give every file's conditions; a sidecar STEM.test.json beside STEM.csv overrides them for that "
                    "file (any test key: id, kind, speed_mm_min, temperature_C, direction, thickness_mm, standard, "
                    "summary, notes). A test's id is the file's stem unless its sidecar names one. Prints the "
                    "dataset (or writes it with -o); --post sends it to the server.")
    di.add_argument("csv", nargs="+", metavar="FILE.csv")
    di.add_argument("--name", required=True, help="dataset name (a-z, 0-9, '.', '_', '-')")
    di.add_argument("--polymer", required=True, help="material.polymer, e.g. HDPE")
    di.add_argument("--thickness-mm", type=float, required=True, help="material.thickness_mm (nominal sheet)")
    di.add_argument("--description", help="material.description")
    di.add_argument("--note", action="append", help="a line of the dataset's notes (repeatable)")
    di.add_argument("--kind", choices=["tensile", "puncture"], default=None, help="test kind (default tensile)")
    di.add_argument("--standard", help="test method (default ASTM-D6693-IV tensile, ASTM-D4833 puncture)")
    di.add_argument("--speed-mm-min", type=float, help="laboratory speed")
    di.add_argument("--temperature-C", type=float, dest="temperature_C", help="test temperature")
    di.add_argument("--direction", choices=["MD", "XMD"], help="specimen direction")
    di.add_argument("--test-thickness-mm", type=float, help="every test's own thickness (tests[].thickness_mm)")
    di.add_argument("-o", "--output", metavar="FILE.json", help="write the dataset to FILE.json")
    di.add_argument("--post", action="store_true", help="post the dataset to the server")
    di.set_defaults(func=cmd_datasets)

    sp = add("sweep", "run a base job over a list or grid of overrides; write one CSV row per child")
    sp.add_argument("base", metavar="BASE.json")
    sp.add_argument("--set", action="append", default=[], required=True, metavar="PATH=V1,V2,...",
                    help="dotted path and values, e.g. parameters.overrides.normal_cohesion_Pa=5e8,1e9,2e9 "
                         "(repeat: zipped, or every combination with --grid)")
    sp.add_argument("--grid", action="store_true", help="cartesian product of the --set lists")
    sp.add_argument("-o", "--output", metavar="table.csv", help="CSV table (default stdout)")
    sp.add_argument("--label", help="label stem of the child jobs")
    mx = sp.add_mutually_exclusive_group()
    mx.add_argument("--server-side", action="store_true", help="require the server's sweep job kind")
    mx.add_argument("--client-side", action="store_true", help="submit the children from here")
    progress_opts(sp)
    sp.set_defaults(func=cmd_sweep)

    sp = add("discrepancy", "compare measured data with the calibrated model: findings, extensions, held-out gain")
    sp.add_argument("source", metavar="DATASET",
                    help="a stored dataset's name, a dataset file (JSON) or a discrepancy job file")
    sp.add_argument("--start", help="'calibrate' (default) or a parameter-set name to start from")
    sp.add_argument("--tensile", metavar="FILE.json", help="tensile template {specimen, loading, numerics}")
    sp.add_argument("--puncture", metavar="FILE.json", help="puncture template {specimen, loading, probe, numerics}")
    sp.add_argument("--label", help="the job's label")
    sp.add_argument("--plot", metavar="DIR", help="draw measured / baseline / extended curves per test as PNG in DIR")
    progress_opts(sp)
    sp.set_defaults(func=cmd_discrepancy)

    sp = add("plot", "draw a job's force-displacement curve as PNG (CSV if matplotlib is missing)")
    sp.add_argument("job", metavar="JOB")
    sp.add_argument("-o", "--output", metavar="FILE.png", help="default JOB-curve.png")
    sp.add_argument("--x", help="x column (default displacement_mm)")
    sp.add_argument("--y", help="y column (default force_N)")
    sp.set_defaults(func=cmd_plot)

    sp = add("health", "check that the server answers")
    sp.set_defaults(func=cmd_health)
    return p


def _print_problem(e: ProblemError, out: Out) -> None:
    head = f"error: {e.status} {e.title}".rstrip()
    if e.detail:
        head += f": {e.detail}"
    print(head, file=sys.stderr)
    for fe in e.errors:
        print(f"{fe.pointer}: {fe.message}", file=sys.stderr)
    if isinstance(e, Unauthorized):
        print("hint: set GMDEM_TOKEN (or --token) to the server's bearer token", file=sys.stderr)
    if out.as_json:
        out.json({"error": e.to_dict()})


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    out = Out(bool(getattr(args, "json", False)))
    try:
        c = Client(url=getattr(args, "url", None), token=getattr(args, "token", None),
                   retries=getattr(args, "retries", 3), timeout=getattr(args, "http_timeout", 30.0))
    except (ValueError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_USAGE
    try:
        return int(args.func(c, args, out))
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        if out.as_json:
            out.json({"error": {"title": "usage error", "detail": str(e)}})
        return EXIT_USAGE
    except ServerUnreachable as e:
        print(f"error: {e}", file=sys.stderr)
        if out.as_json:
            out.json({"error": {"title": "server unreachable", "detail": str(e), "url": e.url}})
        return EXIT_UNREACHABLE
    except (ValidationError, NotFound, Unauthorized, Conflict) as e:
        _print_problem(e, out)
        return EXIT_USAGE
    except ProblemError as e:
        _print_problem(e, out)
        return EXIT_USAGE if 400 <= e.status < 500 else EXIT_JOB_FAILED
    except JobFailed as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_JOB_FAILED
    except WaitTimeout as e:
        print(f"error: {e}", file=sys.stderr)
        if out.as_json:
            out.json({"error": {"title": "timeout", "detail": str(e), "job_id": e.job_id}})
        return EXIT_JOB_FAILED
    except KeyboardInterrupt:
        print("interrupted (the job keeps running on the server; 'cancel JOB' stops it)", file=sys.stderr)
        return 130
    except BrokenPipeError:
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass
        return EXIT_OK
