#!/usr/bin/env python3
"""Every "facts N" citation in the source tree must name a section of docs/facts.md.

Comments cite the reference as "facts 3.7", "facts.md 3.7", "docs/facts.md 3.7",
"facts.md section 4" or a range "facts.md 3.6-3.12". This script collects the section
numbers from the headings of docs/facts.md ("## 4. ..." and "### 3.7 ...") and fails,
naming file and line, for any citation whose section is missing.

Usage: check_fact_citations.py [SOURCE_ROOT]   (default: the repository of this script)
Python 3 standard library only.
"""

import os
import re
import sys

FACTS = os.path.join("docs", "facts.md")

# Headings: "## 4. ODrive CANSimple", "### 3.7 Eq. 7: ...", "#### 3.7.1 ..." (a trailing
# dot after the number is optional).
HEADING = re.compile(r"^#{2,6}\s+(\d+(?:\.\d+)*)\.?\s")

NUMBER = r"\d+(?:\.\d+)*"
# "facts" or "facts.md" (also after "docs/"), then optional "section"/"sec."/"§", a
# number and an optional range "-N". Cite several sections with one "facts" each.
CITATION = re.compile(
    r"(?<![A-Za-z0-9_])facts(?:\.md)?[ \t]*(?:(?:section|sec\.|§)[ \t]*)?"
    r"(" + NUMBER + r")"
    r"(?:[ \t]*[-\u2013][ \t]*(" + NUMBER + r"))?",
    re.IGNORECASE,
)

SKIP_DIRS = {".git", "node_modules", "dist", "out", "__pycache__", ".cache"}
EXTENSIONS = {
    ".c", ".cc", ".cpp", ".cxx", ".h", ".hh", ".hpp", ".inl", ".ipp",
    ".md", ".txt", ".cmake", ".js", ".mjs", ".cjs", ".ts", ".json", ".html", ".css",
    ".py", ".sh", ".in", ".yml", ".yaml", ".toml",
}
NAMES = {"CMakeLists.txt", "dev"}
MAX_BYTES = 2 * 1024 * 1024


def sections_of(path):
    found = set()
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = HEADING.match(line)
            if m:
                found.add(m.group(1))
    return found


def expand(first, last):
    """The sections a range first-last covers: every minor number when both share a major
    (3.6-3.12), otherwise the two ends."""
    a, b = first.split("."), last.split(".")
    if len(a) == 2 and len(b) == 2 and a[0] == b[0] and int(a[1]) <= int(b[1]):
        return [f"{a[0]}.{i}" for i in range(int(a[1]), int(b[1]) + 1)]
    if len(a) == 1 and len(b) == 1 and int(a[0]) <= int(b[0]):
        return [str(i) for i in range(int(a[0]), int(b[0]) + 1)]
    return [first, last]


def source_files(root):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(
            d for d in dirnames
            if d not in SKIP_DIRS and not d.startswith("build") and not d.startswith(".")
        )
        for name in sorted(filenames):
            if name in NAMES or os.path.splitext(name)[1] in EXTENSIONS:
                yield os.path.join(dirpath, name)


def main(argv):
    root = os.path.abspath(
        argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    )
    facts_path = os.path.join(root, FACTS)
    if not os.path.isfile(facts_path):
        print(f"check_fact_citations: {facts_path} is missing", file=sys.stderr)
        return 1
    sections = sections_of(facts_path)
    if not sections:
        print(f"check_fact_citations: no numbered headings in {facts_path}", file=sys.stderr)
        return 1

    citations = 0
    files = 0
    bad = []
    for path in source_files(root):
        if os.path.samefile(path, facts_path) or os.path.samefile(path, __file__):
            continue  # their examples are not citations
        try:
            if os.path.getsize(path) > MAX_BYTES:
                continue
            with open(path, encoding="utf-8", errors="replace") as f:
                lines = f.readlines()
        except OSError:
            continue
        cited_here = False
        for number, line in enumerate(lines, 1):
            for m in CITATION.finditer(line):
                wanted = expand(m.group(1), m.group(2)) if m.group(2) else [m.group(1)]
                citations += 1
                cited_here = True
                missing = [s for s in wanted if s not in sections]
                if missing:
                    rel = os.path.relpath(path, root)
                    bad.append(
                        f"{rel}:{number}: cites \"{m.group(0).strip()}\", but {FACTS} has no "
                        f"section {', '.join(missing)}"
                    )
        files += cited_here

    for line in bad:
        print(line, file=sys.stderr)
    if bad:
        print(
            f"check_fact_citations: {len(bad)} of {citations} citations name a missing section "
            f"(sections present: {', '.join(sorted(sections, key=lambda s: [int(p) for p in s.split('.')]))})",
            file=sys.stderr,
        )
        return 1
    print(f"check_fact_citations: {citations} citations in {files} files, all resolve in {FACTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
