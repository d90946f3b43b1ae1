#!/usr/bin/env python3
"""Every repository path the docs name exists (ctest Docs.EveryPathNamedExists).

Scans README.md and docs/*.md (or the files given after --files) for
  - paths under the repository's folders: include/..., src/..., apps/..., tests/..., tools/...,
    scenarios/..., docs/..., python/..., bench/..., fuzz/..., examples/...
    (brace lists {a,b} and globs * are expanded; a trailing / names a folder);
  - header names: a bare `pipeline.hpp`, or a partial path such as `estimator/pipeline.hpp`,
    resolved under include/sinsalign/ (and a bare `x.cpp` under src/, apps/, tests/, python/,
    bench/, fuzz/);
and prints one line per path that does not exist: file:line: the path. Exit status 1 if any.
Usage: check_doc_paths.py [--root DIR] [--files F...]
"""
import glob
import os
import re
import sys

ROOTS = ("include", "src", "apps", "tests", "tools", "scenarios", "docs", "python", "bench",
         "fuzz", "examples")
# A path token: starts at a word boundary (not after '/', '.', a letter or a digit), so that
# /tmp/x, build/include-core/... or https://host/docs/... are not taken for repository paths.
PATH_RE = re.compile(r"(?<![\w/.\-])((?:%s)/[\w./{},*+\-]*)" % "|".join(ROOTS))
# A header or source name without a repository root: `pipeline.hpp`, `methods/kalman.hpp`.
FILE_RE = re.compile(r"(?<![\w/.\-])((?:[\w\-]+/)*[\w\-]+\.(?:hpp|cpp|inc))(?![\w])")
SOURCE_ROOTS = ("src", "apps", "tests", "python", "bench", "fuzz")


def expand_braces(s):
    m = re.search(r"\{([^{}]*)\}", s)
    if not m:
        return [s]
    out = []
    for alt in m.group(1).split(","):
        out.extend(expand_braces(s[: m.start()] + alt + s[m.end():]))
    return out


def exists(root, rel):
    if any(c in rel for c in "*?["):
        return bool(glob.glob(os.path.join(root, rel)))
    return os.path.exists(os.path.join(root, rel))


def index_files(root):
    """Every file below the source folders, as paths relative to root."""
    names = []
    for top in ("include",) + SOURCE_ROOTS:
        for d, _, files in os.walk(os.path.join(root, top)):
            names.extend(os.path.relpath(os.path.join(d, f), root) for f in files)
    return names


def resolves(root, files, name):
    """A header/source name without a root: some file ends with /name."""
    if name.endswith(".hpp"):
        pool = [f for f in files if f.startswith("include/sinsalign/")]
    else:
        pool = [f for f in files if f.split("/")[0] in SOURCE_ROOTS]
    return any(f == name or f.endswith("/" + name) for f in pool)


def check(root, paths):
    files = index_files(root)
    missing = []
    for md in paths:
        with open(md, encoding="utf-8") as fh:
            for lineno, line in enumerate(fh, 1):
                seen = set()
                for m in PATH_RE.finditer(line):
                    raw = m.group(1).rstrip(".,;:)")
                    seen.add((m.start(1), m.end(1)))
                    for p in expand_braces(raw):
                        if not exists(root, p.rstrip("/")):
                            missing.append((md, lineno, p))
                for m in FILE_RE.finditer(line):
                    if any(a <= m.start(1) < b for a, b in seen):
                        continue  # already checked as part of a rooted path
                    name = m.group(1)
                    if name.split("/")[0] in ROOTS:
                        continue
                    if not resolves(root, files, name):
                        missing.append((md, lineno, name))
    return missing


def main(argv):
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    mds = None
    args = list(argv)
    while args:
        a = args.pop(0)
        if a == "--root":
            root = args.pop(0)
        elif a == "--files":
            mds, args = args, []
        else:
            print("usage: check_doc_paths.py [--root DIR] [--files F...]", file=sys.stderr)
            return 2
    if mds is None:
        mds = [os.path.join(root, "README.md")] + sorted(glob.glob(os.path.join(root, "docs", "*.md")))
    missing = check(root, mds)
    for md, lineno, p in missing:
        print("%s:%d: names %s, which does not exist" % (os.path.relpath(md, root), lineno, p))
    if missing:
        print("%d path(s) named in the docs do not exist" % len(missing))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
