"""ci/coverage: the table of an lcov report, per room and per file below the goal."""

import argparse
import collections
import os
import re
import subprocess
import sys

ROOMS = ("core", "data", "train", "reports")
# Test code, not code under test: tests, test helpers, the fuzz targets' sources.
TEST_CODE = re.compile(r"(^|/)(\w*_)?testing\.(cc|h)$|_test\.cc$|_fuzz\.cc$|(^|/)fuzz_replay_main\.cc$")


def read_lcov(path, rooms=ROOMS):
    """{source file: {line: count}} for the project's files of `rooms`."""
    files = collections.defaultdict(dict)
    source = None
    with open(path, errors="replace") as f:
        for raw in f:
            line = raw.strip()
            if line.startswith("SF:"):
                source = os.path.normpath(line[3:])
                if source.split("/")[0] not in rooms or TEST_CODE.search(source):
                    source = None
            elif line.startswith("DA:") and source is not None:
                number, count = line[3:].split(",")[:2]
                files[source][int(number)] = max(files[source].get(int(number), 0), int(float(count)))
            elif line == "end_of_record":
                source = None
    return files


# The reader each fuzz target is for: its files, to set beside the unit tests'.
READERS = {
    "pt_file_fuzz": ["core/pt_file.cc"],
    "ros_message_fuzz": ["data/ros_message.cc"],
    "dataset_fuzz": ["data/dataset.cc", "data/dataset_format.cc"],
    "udacity_bag_fuzz": ["data/udacity_bag.cc", "data/udacity_common.cc"],
    "udacity_csv_fuzz": ["data/udacity_csv.cc", "data/udacity_common.cc"],
    "town_fuzz": ["envs/town.cc"],
}


def hit_of(lines):
    return sum(1 for c in lines.values() if c > 0)


def pct(hit, total):
    return 100.0 * hit / total if total else 100.0


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--report", required=True)
    p.add_argument("--goal", type=float, default=85)
    p.add_argument("--out", default="")
    p.add_argument("--command", default="")
    p.add_argument("--fuzz", action="append", default=[], help="TARGET:GROWN_INPUTS:LCOV of its replay")
    a = p.parse_args()
    files = read_lcov(a.report)
    if not files:
        sys.exit(f"ci/coverage: {a.report} covers no file of {', '.join(ROOMS)}")
    rooms = collections.defaultdict(lambda: [0, 0, 0])
    for source, lines in files.items():
        r = rooms[source.split("/")[0]]
        r[0] += 1
        r[1] += len(lines)
        r[2] += sum(1 for c in lines.values() if c > 0)
    out = ["# Line coverage of the unit tests", ""]
    if a.command:
        out += [f"Made by `{a.command}` (clang source-based coverage, `bazel coverage`; the test",
                "helpers and fuzz targets' sources left out).", ""]
    out += [f"| room | files | lines | covered | % | goal {a.goal:g} % |", "|---|---:|---:|---:|---:|---|"]
    total = [0, 0, 0]
    below_rooms = []
    for room in ROOMS:
        if room not in rooms:
            continue
        n, lines, hit = rooms[room]
        ok = pct(hit, lines) >= a.goal
        below_rooms += [] if ok else [room]
        out.append(f"| {room}/ | {n} | {lines} | {hit} | {pct(hit, lines):.1f} | {'met' if ok else 'BELOW'} |")
        total = [t + v for t, v in zip(total, rooms[room])]
    out.append(f"| all | {total[0]} | {total[1]} | {total[2]} | {pct(total[2], total[1]):.1f} | |")
    below = sorted((pct(sum(1 for c in l.values() if c > 0), len(l)), s, len(l)) for s, l in files.items()
                   if pct(sum(1 for c in l.values() if c > 0), len(l)) < a.goal)
    out += ["", f"Files below {a.goal:g} % ({len(below)}), lowest first:", ""]
    if below:
        out += ["| file | lines | covered | % |", "|---|---:|---:|---:|"]
        for p_, s, n in below:
            out.append(f"| {s} | {n} | {sum(1 for c in files[s].values() if c > 0)} | {p_:.1f} |")
    fuzz_section = []
    if a.fuzz:
        fuzz_section = ["", "## The fuzz targets' coverage of their readers", "",
                        "Each CI fuzz target's seeds, regression corpus and the corpus its last `ci/fuzz` run",
                        "grew, replayed through the instrumented replay binary, beside the unit tests' coverage",
                        "of the same file (envs/ is not among the unit tests run above).", "",
                        "| target | inputs grown | file | lines | unit tests % | fuzzer % |",
                        "|---|---:|---|---:|---:|---:|"]
        for spec in a.fuzz:
            name, grown, path = spec.split(":", 2)
            fuzzed = read_lcov(path, ROOMS + ("envs",))
            for source in READERS.get(name, []):
                f, unit = fuzzed.get(source, {}), files.get(source)
                unit_pct = f"{pct(hit_of(unit), len(unit)):.1f}" if unit else "not run"
                fuzz_pct = f"{pct(hit_of(f), len(f)):.1f}" if f else "not instrumented"
                lines = len(f) or (len(unit) if unit else 0)
                fuzz_section.append(f"| {name} | {grown} | {source} | {lines} | {unit_pct} | {fuzz_pct} |")
    # Sources no test binary links are in no report: name them, not 0 lines.
    tracked = subprocess.run(["git", "ls-files", *ROOMS], capture_output=True, text=True).stdout.split()
    absent = [f for f in tracked if f.endswith(".cc") and not TEST_CODE.search(f) and f not in files]
    if absent:
        out += ["", f"Sources in no test binary, so not counted above ({len(absent)}; headers with",
                "declarations only are not listed): " + ", ".join(absent) + "."]
    out += fuzz_section
    text = "\n".join(out) + "\n"
    sys.stdout.write(text)
    if a.out:
        os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
        with open(a.out + ".tmp", "w") as f:
            f.write(text)
        os.replace(a.out + ".tmp", a.out)
    if below_rooms:
        print(f"ci/coverage: below {a.goal:g} % of lines: {', '.join(below_rooms)} (the files are listed above)",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
