"""ci/check_self_contained: see that script's comment."""

import os
import re
import subprocess
import sys

import build_graph

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
EXCEPTIONS = os.path.join(ROOT, "ci", "self_contained_exceptions")
# Files that may name paths outside the checkout: DEVELOPERS.md (notes on
# the development machine), the exceptions list itself (it names them), and
# what runs recorded in committed results (run directories and logs), which
# say where a run was made, as provenance.
EXEMPT = [re.compile(p) for p in (r"^DEVELOPERS\.md$", r"^ci/self_contained_exceptions$", r"^reports/results/.*/runs/",
                                  r"^reports/results/.*\.log$")]
# A relative path that climbs ('../'), not the tail of a longer path.
CLIMB = re.compile(r"(?<![\w./$-])((?:\.\./)+[\w.-]*)")
# Absolute paths of a development machine's work tree or home.
MACHINE = re.compile(r"(?<![\w.-])(/(?:work|root|home)/[\w.-]+)")


def read_exceptions():
    """{(file, path): reason}; every line must give its reason."""
    return build_graph.read_exceptions(EXCEPTIONS, r"^\s*(\S+)\s+(\S+)", "FILE PATH")


def main():
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    exceptions, used, problems = read_exceptions(), set(), []
    for name in files.decode().split("\0"):
        if not name or any(p.search(name) for p in EXEMPT) or not os.path.isfile(os.path.join(ROOT, name)):
            continue
        with open(os.path.join(ROOT, name), "rb") as f:
            data = f.read()
        if b"\0" in data:
            continue  # binary: fixtures, images
        for number, line in enumerate(data.decode("utf-8", "replace").splitlines(), start=1):
            found = []
            for m in CLIMB.finditer(line):
                resolved = os.path.normpath(os.path.join(os.path.dirname(name), m.group(1)))
                if resolved == ".." or resolved.startswith("../"):
                    found.append(m.group(1))
            found += [m.group(1) for m in MACHINE.finditer(line)]
            for path in found:
                if (name, path) in exceptions:
                    used.add((name, path))
                else:
                    problems.append(f"{name}:{number}: '{path}' is outside the checkout: {line.strip()[:120]}")
    for stale in sorted(set(exceptions) - used):
        problems.append(f"{EXCEPTIONS}: '{stale[0]} {stale[1]}' no longer occurs: remove the line")
    for p in problems:
        print(p)
    if problems:
        print(f"check_self_contained: {len(problems)} reference(s) to paths outside the checkout; "
              "the repository must hold what it reads (vendor it, or name it by a flag)")
        return 1
    print(f"check_self_contained: no tracked file refers to a path outside the checkout "
          f"({len(used)} listed exceptions)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
