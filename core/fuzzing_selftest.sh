#!/usr/bin/env bash
# The fuzz driver finds each kind of planted bug (crash, exception, hang,
# empty error message), exits non-zero and writes the input that found it
# (once, however often the bug is hit);
# a bundle it wrote unpacks to the input; the same seed gives the same run.
set -uo pipefail
bin="$1"
out="$TEST_TMPDIR/findings"
fail() { echo "FAIL: $*" >&2; exit 1; }

# About one mutated input in ten hits the planted bug: 500 iterations cannot miss it.
for bug in crash throw hang empty; do
  rm -rf "$out"
  "$bin" --bug=$bug --iterations=500 --timeout_s=1 --findings="$out" > "$TEST_TMPDIR/$bug.log" 2>&1
  rc=$?
  [ "$rc" -ne 0 ] || fail "$bug: exit status 0 (the planted bug was not found)"
  found=$(ls "$out" | head -1)
  [ -n "$found" ] || fail "$bug: no finding written"
  # One bug, one kept input, however often it was hit.
  [ "$(ls "$out" | wc -l)" -eq 1 ] || fail "$bug: $(ls "$out" | wc -l) findings kept for one bug"
  mkdir -p "$TEST_TMPDIR/unpacked_$bug"
  "$bin" --unpack="$out/$found" --to="$TEST_TMPDIR/unpacked_$bug" || fail "$bug: cannot unpack $found"
  grep -q '"bug"' "$TEST_TMPDIR/unpacked_$bug/spec.json" || fail "$bug: the kept input does not hold the trigger"
  echo "$bug: found, kept as $found (exit $rc)"
done

# Without the bug reachable (the dictionary token never spliced in: one
# iteration) the run passes and says what it did.
"$bin" --iterations=1 --findings="$out" > "$TEST_TMPDIR/clean.log" 2>&1 || fail "clean run failed: $(cat $TEST_TMPDIR/clean.log)"
grep -q "fuzz selftest: 1 seeds, 0 corpus inputs, 1 mutated inputs" "$TEST_TMPDIR/clean.log" || fail "summary: $(cat $TEST_TMPDIR/clean.log)"

# Deterministic: the same seed finds the same input first.
rm -rf "$TEST_TMPDIR/a" "$TEST_TMPDIR/b"
"$bin" --bug=empty --seed=5 --findings="$TEST_TMPDIR/a" >/dev/null 2>&1
"$bin" --bug=empty --seed=5 --findings="$TEST_TMPDIR/b" >/dev/null 2>&1
[ "$(ls "$TEST_TMPDIR/a")" = "$(ls "$TEST_TMPDIR/b")" ] || fail "same seed, different findings"
echo "PASS"
