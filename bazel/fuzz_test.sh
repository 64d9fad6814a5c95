#!/usr/bin/env bash
# A carnet_fuzz_target's test (//bazel:defs.bzl): replays the seeds its
# binary builds and its regression corpus; in a libFuzzer build
# (--config=fuzz) it then fuzzes for --runs inputs, or for
# $CARNET_FUZZ_SECONDS seconds when set (ci/fuzz). A finding (crash-*,
# timeout-*, leak-*, oom-*) is written to the test's outputs
# (bazel-testlogs/<pkg>/<name>_test/test.outputs/outputs.zip), and a timed
# run's grown corpus too (corpus/).
set -euo pipefail
binary="" runs=1000 timeout_s=10 dict="" corpus="" suppressions=""
for arg in "$@"; do
  case "$arg" in
    --binary=*) binary="${arg#*=}" ;;
    --runs=*) runs="${arg#*=}" ;;
    --timeout_s=*) timeout_s="${arg#*=}" ;;
    --dict=*) dict="${arg#*=}" ;;
    --corpus=*) corpus="${arg#*=}" ;;
    --lsan_suppressions=*) suppressions="${arg#*=}" ;;
    *) echo "fuzz_test.sh: unknown argument $arg" >&2; exit 2 ;;
  esac
done
tmp="${TEST_TMPDIR:-$(mktemp -d)}"
out="${TEST_UNDECLARED_OUTPUTS_DIR:-$tmp}"
seeds="$tmp/seeds" found="$tmp/found"
rm -rf "$seeds" "$found" && mkdir -p "$found"
"$binary" --write_seeds="$seeds"

flags=(-timeout="$timeout_s" -artifact_prefix="$out/" -print_final_stats=1)
[ -z "$dict" ] || flags+=(-dict="$dict")
if [ -n "${CARNET_FUZZ_SECONDS:-}" ]; then
  flags+=(-max_total_time="$CARNET_FUZZ_SECONDS")
else
  flags+=(-runs="$runs")
fi
# Relative to the runfiles, so no absolute path in .bazelrc.
[ -z "$suppressions" ] || export LSAN_OPTIONS="suppressions=$PWD/$suppressions:print_suppressions=0"
# New inputs go to the first directory ($found), never into the checkout's corpus.
dirs=("$found" "$seeds")
[ -z "$corpus" ] || dirs+=("$corpus")
rc=0
"$binary" "${flags[@]}" "${dirs[@]}" || rc=$?
# A timed run (ci/fuzz) keeps the inputs it grew, for ci/coverage --fuzz.
if [ -n "${CARNET_FUZZ_SECONDS:-}" ] && [ -n "${TEST_UNDECLARED_OUTPUTS_DIR:-}" ]; then
  cp -r "$found" "$TEST_UNDECLARED_OUTPUTS_DIR/corpus"
fi
exit "$rc"
