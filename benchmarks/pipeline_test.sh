#!/usr/bin/env bash
# benchmarks/pipeline.sh: refuses bad flags; with --train (here this build's
# own train/run, as an old commit's would be given) one epoch per stage gives
# one JSON line with each stage's epochs and its step and validation seconds.
set -euo pipefail
root="$TEST_SRCDIR/carnet_bench"
pipeline="$root/benchmarks/pipeline"
fail() { echo "FAIL: $*" >&2; exit 1; }
export RUNFILES_DIR="$TEST_SRCDIR"

rc=0; "$pipeline" --bogus 2> "$TEST_TMPDIR/err" || rc=$?
[[ $rc -eq 2 ]] && grep -q "unknown flag --bogus" "$TEST_TMPDIR/err" || fail "unknown flag: rc $rc, $(cat "$TEST_TMPDIR/err")"
rc=0; "$pipeline" --train=/nonexistent/run 2> "$TEST_TMPDIR/err" || rc=$?
[[ $rc -eq 2 ]] && grep -q -- "--train=/nonexistent/run is not an executable" "$TEST_TMPDIR/err" ||
  fail "missing --train: rc $rc, $(cat "$TEST_TMPDIR/err")"
rc=0; "$pipeline" --epochs=0 2> "$TEST_TMPDIR/err" || rc=$?
[[ $rc -eq 2 ]] || fail "--epochs=0: rc $rc"

line=$("$pipeline" --epochs=1 --steps=3000 --data="$TEST_TMPDIR/data" --train="$root/train/run" | tail -1)
python3 - "$line" "$root/train/run" <<'PY' || fail "figures: $line"
import json, sys
r = json.loads(sys.argv[1])
assert r["benchmark"] == "pipeline" and r["epochs"] == 1 and r["train"] == sys.argv[2], r
assert [(k, v["epochs"]) for k, v in r["stages"].items()] == [("ae", 1), ("joint", 1), ("imitation", 2)], r
for name, s in r["stages"].items():
    # This build times its steps and validation inside each epoch.
    assert 0 < s["step_seconds"] and 0 <= s["eval_seconds"] and s["step_seconds"] + s["eval_seconds"] <= s["epoch_seconds"] + 0.01, (name, s)
assert abs(r["job_seconds"] - sum(s["epoch_seconds"] for s in r["stages"].values())) < 0.01, r
PY
echo PASS
