"""The project's C++ build graph, for ci/check_layering and ci/check_strict_deps.

One `bazel query` (a second or two on a running server) gives every cc rule
of //... with its srcs, hdrs and deps; the #include lines are read from the
source files. Only project headers are looked at: an include that no rule
lists (absl, torch, gtest, ...) is a third-party header and is skipped, unless
the file exists in the workspace, which makes it a project header that no
target owns.
"""

import collections
import os
import re
import shlex
import subprocess
import sys
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Both forms: a project header is a project header however it is spelled.
_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')

Include = collections.namedtuple("Include", "file line header")


class Rule:
    def __init__(self, label, kind):
        self.label = label
        self.kind = kind
        self.package = label[2:].split(":")[0]
        self.srcs, self.hdrs, self.deps = [], [], []

    def files(self):
        return self.srcs + self.hdrs


def _path_of(file_label):
    """//pkg:sub/f.h -> pkg/sub/f.h (None for labels of other repositories)."""
    if not file_label.startswith("//"):
        return None
    package, _, name = file_label[2:].partition(":")
    return f"{package}/{name}" if package else name


def query_rules():
    """Every cc_library / cc_binary / cc_test of //..., by label."""
    startup = shlex.split(os.environ.get("CARNET_BAZEL_STARTUP", ""))
    command = ["bazel", *startup, "query", 'kind("cc_(library|binary|test) rule", //...)', "--output=xml"]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.stderr.write(done.stderr)
        sys.exit(f"{' '.join(command)} failed (exit {done.returncode}); if packages are missing, run bash ci/setup")
    rules = {}
    for element in ET.fromstring(done.stdout).findall("rule"):
        rule = Rule(element.get("name"), element.get("class"))
        for attribute in ("srcs", "hdrs", "deps"):
            values = [l.get("value") for l in element.findall(f"list[@name='{attribute}']/label")]
            setattr(rule, attribute, values)
        rules[rule.label] = rule
    return rules


def header_owners(rules):
    """Workspace path of each header -> the rules that export it (hdrs), and
    -> the rules that keep it private (srcs): only they may include it."""
    public, private = collections.defaultdict(set), collections.defaultdict(set)
    for rule in rules.values():
        for attribute, owners in (("hdrs", public), ("srcs", private)):
            for label in getattr(rule, attribute):
                path = _path_of(label)
                if path is not None and not path.endswith((".cc", ".cpp")):
                    owners[path].add(rule.label)
    return public, private


def includes_of(rule):
    """The #include lines of a rule's own files, in file and line order."""
    found = []
    for label in rule.files():
        path = _path_of(label)
        if path is None or not os.path.isfile(os.path.join(ROOT, path)):
            continue  # a generated file or a rule label: nothing to read
        with open(os.path.join(ROOT, path), encoding="utf-8", errors="replace") as f:
            for number, text in enumerate(f, start=1):
                m = _INCLUDE.match(text)
                if m:
                    found.append(Include(path, number, m.group(1)))
    return found


def is_project_file(path):
    return os.path.isfile(os.path.join(ROOT, path))


def read_exceptions(path, pattern, form):
    """{(first, second): reason} from a list of known exceptions: a line per
    exception matching `pattern` (two groups, then the reason after '#'),
    blank lines and '#' comments skipped. A line without its reason, or of
    another shape, stops the check naming the line and the `form` expected."""
    exceptions = {}
    with open(path, encoding="utf-8") as f:
        for number, text in enumerate(f, start=1):
            if not text.strip() or text.lstrip().startswith("#"):
                continue
            m = re.match(pattern + r"\s*#\s*(\S.*)$", text)
            if m is None:
                sys.exit(f"{path}:{number}: expected '{form}  # reason', got: {text.rstrip()}")
            exceptions[(m.group(1), m.group(2))] = m.group(3)
    return exceptions
