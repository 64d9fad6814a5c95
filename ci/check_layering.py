"""ci/check_layering: see that script's comment."""

import os
import re
import sys

import build_graph

README = os.path.join(build_graph.ROOT, "README.md")
EXCEPTIONS = os.path.join(build_graph.ROOT, "ci", "layering_exceptions")


def read_layers():
    """Package -> layer (0 = lowest) from the README's ```layers block."""
    with open(README, encoding="utf-8") as f:
        m = re.search(r"^```layers\n(.*?)^```", f.read(), re.S | re.M)
    if m is None:
        sys.exit(f"check_layering: {README} has no ```layers block")
    lines = [l.split("|")[0].split() for l in m.group(1).splitlines()]
    lines = [l for l in lines if l]
    layers = {}
    for index, packages in enumerate(reversed(lines)):  # written highest first
        for p in packages:
            if p in layers:
                sys.exit(f"check_layering: package {p} is on two lines of the README's layers block")
            layers[p] = index
    return layers


def read_exceptions():
    """{(from label, to label): reason}; every line must give its reason."""
    return build_graph.read_exceptions(EXCEPTIONS, r"^\s*(//\S+)\s*->\s*(//\S+)", "//a:x -> //b:y")


def main():
    layers = read_layers()
    exceptions = read_exceptions()
    rules = build_graph.query_rules()
    owners, _ = build_graph.header_owners(rules)
    problems, used = [], set()

    for package in sorted({r.package for r in rules.values()} - set(layers)):
        problems.append(f"package {package} is on no line of the README's layers block")

    def check(rule, target, where):
        """One arrow rule -> target (a label in //...); `where` says how it was found."""
        to = target[2:].split(":")[0]
        if to == rule.package or rule.package not in layers or to not in layers:
            return
        if layers[to] < layers[rule.package]:
            return
        if (rule.label, target) in exceptions:
            used.add((rule.label, target))
            return
        direction = "up to" if layers[to] > layers[rule.package] else "sideways to"
        problems.append(f"{where}: {rule.label} -> {target}: {rule.package} (layer {layers[rule.package]}) "
                        f"depends {direction} {to} (layer {layers[to]})")

    for rule in sorted(rules.values(), key=lambda r: r.label):
        for dep in rule.deps:
            if dep.startswith("//"):
                check(rule, dep, "deps")
        for inc in build_graph.includes_of(rule):
            providers = owners.get(inc.header, set())
            # The provider the rule depends on (strict deps), else any of them.
            direct = providers & set(rule.deps)
            for target in sorted(direct or providers):
                if target != rule.label:
                    check(rule, target, f"{inc.file}:{inc.line}: #include \"{inc.header}\"")

    for stale in sorted(set(exceptions) - used):
        problems.append(f"{EXCEPTIONS}: '{stale[0]} -> {stale[1]}' no longer occurs: remove the line")
    # One arrow is often found twice (deps and include): report each line once.
    problems = list(dict.fromkeys(problems))
    for p in problems:
        print(p)
    if problems:
        print(f"check_layering: {len(problems)} problem(s); the order is the README's layers block")
        return 1
    print(f"check_layering: {len(rules)} targets in {len({r.package for r in rules.values()})} packages, "
          f"every arrow points down ({len(used)} listed exceptions)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
