#!/usr/bin/env python3
"""Fails on a reference to a Markdown document that is not in the repository.

Usage: check_refs.py [ROOT]    (ROOT: the repository's top folder, default .)

Every tracked file (`git ls-files`; every file under ROOT when git or the
repository is unavailable) is read, and every name ending in `.md` in it is a
reference: a plain name (`README.md`), a path (`docs/model.md`, or
`../../docs/fordyca.md` from this folder), a Markdown link target
(`[x](docs/model.md#readings)`).
A reference resolves when it names a tracked file relative to the citing
file's folder or to ROOT. A plain name also resolves when a tracked file
anywhere has that name: "each study folder has a `findings.md`" names a kind
of file the repository holds. Each reference that does not resolve is listed
as file:line, and the exit status is 1.

Not references:
- URLs (`https://...`);
- patterns rather than files (`results/<study>/findings.md`, `*.md`,
  `results/**/findings.md`);
- in code (.cc, .h, .py, .js, .mjs, .cmake), a plain name that opens a
  string literal (`write("notes.md", ...)`, `"f.md:1: ..."`): a file the
  program or its test writes or reads, not a citation;
- files that are not text (images; files that are mostly control bytes);
- fuzzer-made inputs (tests/fuzz/corpus/*/found_*): mutations of real files,
  whose names are mangled at random. The hand-made corpus files, copies of
  real ones, are checked.

Standard library only; Python 3.8 or later.
"""

import os
import re
import subprocess
import sys

# A name ending in .md: path characters, then ".md" not followed by a name
# character. The look-behind keeps a match from starting inside a longer
# word or path, so a reference is always taken whole.
REF = re.compile(r"(?<![A-Za-z0-9_.~/-])((?:\.{1,2}/|/)?(?:[A-Za-z0-9_~-][A-Za-z0-9_.~-]*/)*[A-Za-z0-9_~.-]*[A-Za-z0-9_~-]\.md)(?![A-Za-z0-9_])")
URL = re.compile(r"[A-Za-z][A-Za-z0-9+.-]*://[^\s)>\]\"'`]*")
# A character just before a match that makes it part of a pattern, not a file.
PATTERN_BEFORE = set("*<>{}$%?[")
# A character just after a match that makes it part of a pattern ("x.md*").
PATTERN_AFTER = set("*")
BINARY_EXT = {".png", ".jpg", ".jpeg", ".gif", ".pdf", ".pcap", ".gz", ".zip", ".ico", ".woff", ".woff2"}
SKIP_DIRS = {".git", "build", "node_modules", "out"}
CODE_EXT = {".cc", ".h", ".py", ".js", ".mjs", ".cmake"}


def tracked_files(root):
    """Paths relative to root, with '/' separators."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], check=True,
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout
        files = [p for p in out.decode("utf-8", "surrogateescape").split("\0") if p]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS)
        for n in sorted(names):
            files.append(os.path.relpath(os.path.join(folder, n), root).replace(os.sep, "/"))
    return files


def is_text(path, data):
    if os.path.splitext(path)[1].lower() in BINARY_EXT:
        return False
    if not data:
        return True
    control = sum(1 for b in data if b < 0x20 and b not in (0x09, 0x0A, 0x0D))
    return control * 10 <= len(data)  # at most 10 % control bytes


def normalise(path):
    parts = []
    for p in path.split("/"):
        if p in ("", "."):
            continue
        if p == "..":
            if not parts:
                return None  # above the repository
            parts.pop()
        else:
            parts.append(p)
    return "/".join(parts)


def resolves(ref, citing, tracked, names):
    if ref.startswith("/"):
        candidates = [ref]
    else:
        candidates = [os.path.dirname(citing) + "/" + ref, ref]
    if any(normalise(c) in tracked for c in candidates):
        return True
    return "/" not in ref and ref in names


def fuzzer_made(path):
    return path.startswith("tests/fuzz/corpus/") and os.path.basename(path).startswith("found_")


def references(text, code=False):
    """(line number, reference) for each reference in text."""
    for number, line in enumerate(text.splitlines(), 1):
        urls = [m.span() for m in URL.finditer(line)]
        for m in REF.finditer(line):
            start, end = m.span(1)
            if any(a <= start < b for a, b in urls):
                continue
            if start > 0 and line[start - 1] in PATTERN_BEFORE:
                continue
            if end < len(line) and line[end] in PATTERN_AFTER:
                continue
            if code and "/" not in m.group(1) and start > 0 and line[start - 1] in "\"'":
                continue
            yield number, m.group(1)


def main(argv):
    root = argv[1] if len(argv) > 1 else "."
    files = tracked_files(root)
    tracked = set(files)
    names = {os.path.basename(f) for f in files}
    bad = []
    count = 0
    for f in files:
        try:
            with open(os.path.join(root, f), "rb") as fh:
                data = fh.read()
        except OSError:
            continue  # listed by git but absent from the work tree
        if fuzzer_made(f) or not is_text(f, data):
            continue
        code = os.path.splitext(f)[1] in CODE_EXT
        for number, ref in references(data.decode("latin-1"), code):
            count += 1
            if not resolves(ref, f, tracked, names):
                bad.append("%s:%d: %s is not in the repository" % (f, number, ref))
    for b in bad:
        print(b)
    if bad:
        print("%d of %d references to .md documents do not resolve (relative to the citing file's "
              "folder or to the repository root)" % (len(bad), count), file=sys.stderr)
        return 1
    print("%d references to .md documents in %d files, all resolve" % (count, len(files)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
