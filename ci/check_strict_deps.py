"""ci/check_strict_deps: see that script's comment."""

import sys

import build_graph


def main():
    rules = build_graph.query_rules()
    public, private = build_graph.header_owners(rules)
    problems = []
    for rule in sorted(rules.values(), key=lambda r: r.label):
        deps = set(rule.deps)
        for inc in build_graph.includes_of(rule):
            exporters = public.get(inc.header, set())
            if rule.label in exporters | private.get(inc.header, set()) or exporters & deps:
                continue  # its own header, or one a direct dep exports
            where = f"{inc.file}:{inc.line}: {rule.label} includes \"{inc.header}\""
            if exporters:
                problems.append(f"{where} without depending on {' or '.join(sorted(exporters))}")
            elif inc.header in private:
                problems.append(f"{where}, a private header (srcs) of {' and '.join(sorted(private[inc.header]))}")
            elif build_graph.is_project_file(inc.header):
                problems.append(f"{where}, which no target lists in its hdrs")
            # else: a third-party header (absl, torch, gtest, ...)
    for p in problems:
        print(p)
    if problems:
        print(f"check_strict_deps: {len(problems)} include(s) of headers from targets that are not direct deps; "
              "add the target named to the includer's deps")
        return 1
    print(f"check_strict_deps: {len(rules)} targets, every project include from the target or a direct dep")
    return 0


if __name__ == "__main__":
    sys.exit(main())
