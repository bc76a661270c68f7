#!/usr/bin/env python3
"""The documentation names only what exists: README.md, CHANGELOG.md, docs/*.md and the folders' READMEs.

  check_docs.py --root REPO [--gmdem PATH/TO/gmdem]

Checks, and prints one line per failure (exit 1 if any):
- every relative Markdown link (and image) points at a file or folder of the repository, and a #fragment
  at a heading of the target page (GitHub's anchors);
- every repository path named in the text or in code (`engine/...`, `schemas/examples/x.json`, with {a,b}
  alternatives and * globs expanded) exists; paths with a placeholder in capitals (NAME, KIND) are patterns,
  not files, and are skipped;
- every `make TARGET` in code names a target of the Makefile;
- every command block of README.md parses: `bash -n` on each sh block, Python's compile() on each python one;
- with --gmdem, every job file named in README.md's command blocks passes `gmdem validate`.
ctest runs it as docs_links (tests/CMakeLists.txt). Standard library only.
"""
import argparse
import glob
import itertools
import os
import re
import subprocess
import sys

PAGES = ["README.md", "CHANGELOG.md", "docs/*.md", "*/README.md", "tests/*/README.md"]
TOP = ("engine", "server", "client", "schemas", "tests", "docs", "scripts", "docker", ".ci")
TOP_FILES = ("README.md", "CHANGELOG.md", "Makefile", "CMakeLists.txt", ".clang-format", ".gitignore")
PATH = re.compile(r"(?<![\w./$-])(?:\./)?((?:%s)/[\w./{},*+-]*[\w/}*]|%s)(?![\w/])"
                  % ("|".join(re.escape(t) for t in TOP), "|".join(re.escape(f) for f in TOP_FILES)))
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^(```|~~~)")
PLACEHOLDER = re.compile(r"[A-Z]{2,}")


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation but - and _ dropped, spaces to -."""
    text = re.sub(r"`|\*\*?|_(?=\w)|(?<=\w)_", "", heading.strip()).lower()
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    return re.sub(r"[^\w\- ]", "", text).replace(" ", "-")


def anchors(path, cache={}):
    if path not in cache:
        seen, out, fenced = {}, set(), False
        with open(path, encoding="utf-8") as f:
            for line in f:
                if FENCE.match(line):
                    fenced = not fenced
                m = None if fenced else re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
                if m:
                    s = slug(m.group(1))
                    n = seen.get(s, 0)
                    seen[s] = n + 1
                    out.add(s if n == 0 else f"{s}-{n}")
        cache[path] = out
    return cache[path]


def expand(pattern):
    """{a,b} alternatives (one level, several groups) expanded; each result may hold * globs."""
    parts = re.split(r"\{([^{}]*)\}", pattern)
    fixed, choices = parts[0::2], [p.split(",") for p in parts[1::2]]
    for combo in itertools.product(*choices):
        yield "".join(a + b for a, b in itertools.zip_longest(fixed, combo, fillvalue=""))


def split_blocks(text):
    """(is_code_block, info, text) pieces of a Markdown page, in order."""
    out, buf, fenced, info = [], [], False, ""
    for line in text.splitlines(keepends=True):
        m = FENCE.match(line)
        if m:
            out.append((fenced, info, "".join(buf)))
            buf, info = [], line.strip()[3:].strip() if not fenced else ""
            fenced = not fenced
            continue
        buf.append(line)
    out.append((fenced, info, "".join(buf)))
    return out


def make_targets(root):
    targets = set()
    with open(os.path.join(root, "Makefile"), encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^([\w.-]+(?:\s+[\w.-]+)*)\s*:(?!=)", line)
            if m and not line.startswith("\t"):
                targets.update(m.group(1).split())
    return targets


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    ap.add_argument("--gmdem", help="the gmdem binary: validate the README's job files with it")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    pages = sorted({p for pat in PAGES for p in glob.glob(os.path.join(root, pat))})
    targets = make_targets(root)
    failures, checked, jobs = [], 0, []

    def fail(page, msg):
        failures.append(f"{os.path.relpath(page, root)}: {msg}")

    for page in pages:
        with open(page, encoding="utf-8") as f:
            text = f.read()
        here = os.path.dirname(page)
        for is_code, info, piece in split_blocks(text):
            if not is_code:
                for target in LINK.findall(piece):
                    if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
                        continue
                    checked += 1
                    path, _, frag = target.partition("#")
                    dest = os.path.normpath(os.path.join(here, path)) if path else page
                    if not dest.startswith(root + os.sep) and dest != root:
                        fail(page, f"link {target} leaves the repository")
                    elif not os.path.exists(dest):
                        fail(page, f"link {target}: no such file")
                    elif frag and dest.endswith(".md") and frag not in anchors(dest):
                        fail(page, f"link {target}: no heading #{frag} in {os.path.relpath(dest, root)}")
            for m in PATH.finditer(piece):
                name = m.group(1).rstrip(".,")
                if PLACEHOLDER.search(name.split("/", 1)[-1]) and name not in TOP_FILES:
                    continue
                for candidate in expand(name):
                    checked += 1
                    if not glob.glob(os.path.join(root, candidate)):
                        fail(page, f"path {candidate}: no such file in the repository")
            code = piece if is_code else " ".join(re.findall(r"`([^`]+)`", piece))
            for m in re.finditer(r"(?<![\w-])make\s+([a-z][\w-]*)", code):
                checked += 1
                if m.group(1) not in targets:
                    fail(page, f"make {m.group(1)}: no such target in the Makefile")
            if is_code and os.path.relpath(page, root) == "README.md" and info in ("sh", "bash", "console", ""):
                for m in re.finditer(r"(?<![\w/])((?:\./)?schemas/[\w./-]+\.json)", piece):
                    jobs.append(m.group(1))
                checked += 1
                p = subprocess.run(["bash", "-n"], input=piece, capture_output=True, text=True)
                if p.returncode != 0:
                    fail(page, f"sh block does not parse (bash -n): {p.stderr.strip()}")
            if is_code and os.path.relpath(page, root) == "README.md" and info in ("python", "py"):
                checked += 1
                try:
                    compile(piece, "README.md python block", "exec")
                except SyntaxError as e:
                    fail(page, f"python block does not parse: {e}")

    if args.gmdem:
        for job in sorted(set(jobs)):
            path = os.path.join(root, job)
            if not os.path.isfile(path) or "/examples/" not in job:
                continue  # a schema or a data file, not a job; missing files are reported above
            checked += 1
            p = subprocess.run([args.gmdem, "validate", path, "--schema-dir", os.path.join(root, "schemas")],
                               capture_output=True, text=True)
            if p.returncode != 0:
                fail(os.path.join(root, "README.md"),
                     f"gmdem validate {job}: exit {p.returncode}: {(p.stdout + p.stderr).strip()}")

    for line in failures:
        print(line)
    print(f"check_docs: {len(pages)} pages, {checked} links, paths, targets and jobs checked, "
          f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
