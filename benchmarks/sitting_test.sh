#!/usr/bin/env bash
# benchmarks/sitting.sh: commands alternated round by round into JSON lines,
# the matching processes stopped during the sitting and continued after it,
# also when a command fails.
set -euo pipefail
script="$TEST_SRCDIR/carnet_bench/benchmarks/sitting.sh"
t="$TEST_TMPDIR"
fail() { echo "FAIL: $*" >&2; exit 1; }

# A stand-in for a long experiment: its state is read while the sitting runs.
marker="carnet_sitting_test_sleeper_$$"
bash -c "exec -a $marker sleep 300" &
sleeper=$!
trap 'kill $sleeper 2> /dev/null || true' EXIT
sleep 0.2
state() { ps -o stat= -p "$sleeper" | cut -c1; }

probe="echo \"{\\\"state\\\":\\\"\$(ps -o stat= -p $sleeper | cut -c1)\\\"}\""
bash "$script" --out="$t/sitting.jsonl" --pause="$marker" --log="$t/sittings.log" --rounds=2 --settle=0 \
  "old=echo noise; echo '{\"x\":1}'" "new=$probe" || fail "sitting failed"

[[ "$(grep -c '^# ' "$t/sitting.jsonl")" -eq 1 ]] || fail "one header line per sitting"
[[ "$(grep -c '^{' "$t/sitting.jsonl")" -eq 4 ]] || { cat "$t/sitting.jsonl"; fail "2 rounds x 2 versions"; }
[[ "$(sed -n 2p "$t/sitting.jsonl")" == '{"round":1,"version":"old","line":{"x":1}}' ]] || { cat "$t/sitting.jsonl"; fail "old, round 1"; }
[[ "$(sed -n 5p "$t/sitting.jsonl")" == '{"round":2,"version":"new","line":{"state":"T"}}' ]] ||
  { cat "$t/sitting.jsonl"; fail "the paused process was not stopped during the sitting"; }
[[ "$(state)" != T ]] || fail "the paused process was not continued"
grep -q 'paused (SIGSTOP) 1 processes' "$t/sittings.log" || { cat "$t/sittings.log"; fail "pause not logged"; }
grep -q 'resumed (SIGCONT)' "$t/sittings.log" || fail "resume not logged"

# A command without a JSON line fails the sitting, and still resumes.
if bash "$script" --out="$t/bad.jsonl" --pause="$marker" --log="$t/sittings.log" --settle=0 "x=echo oops" 2> "$t/err"; then
  fail "a command without a JSON line passed"
fi
grep -q "x printed no JSON line last: 'oops'" "$t/err" || { cat "$t/err"; fail "the error names the version"; }
[[ "$(state)" != T ]] || fail "not continued after a failing command"
[[ "$(grep -c 'resumed' "$t/sittings.log")" -eq 2 ]] || fail "the failing sitting's resume not logged"

if bash "$script" --out="$t/x" "no_label" 2> /dev/null; then fail "an argument without LABEL= accepted"; fi
if bash "$script" --out="$t/x" --rounds=0 "a=true" 2> /dev/null; then fail "--rounds=0 accepted"; fi
echo "sitting OK"
