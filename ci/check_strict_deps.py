"""ci/check_strict_deps: see that script's comment."""

import sys

import build_graph


def main():
    rules = build_graph.query_rules()
    owners = build_graph.header_owners(rules)
    problems = []
    for rule in sorted(rules.values(), key=lambda r: r.label):
        allowed = {rule.label, *rule.deps}
        for inc in build_graph.includes_of(rule):
            providers = owners.get(inc.header)
            if providers is None:
                if build_graph.is_project_file(inc.header):
                    problems.append(f"{inc.file}:{inc.line}: {rule.label} includes \"{inc.header}\", "
                                    "which no target lists in its hdrs")
                continue  # a third-party header
            if providers & allowed:
                continue
            problems.append(f"{inc.file}:{inc.line}: {rule.label} includes \"{inc.header}\" "
                            f"without depending on {' or '.join(sorted(providers))}")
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
