#!/usr/bin/env bash
# The runner end to end with the real training engine (toy stages) and the
# real synthetic-data tool: plan, build the dataset, train 2 variants x 2
# seeds, render; a rerun must reuse every run and reproduce the tables byte
# for byte; an interrupted run (no outcome) is picked up again; a SIGTERM to
# the runner stops its trainings at their checkpoints and leaves no process.
set -euo pipefail
runner="$TEST_SRCDIR/carnet_bench/experiments/runner"
spec="$TEST_SRCDIR/carnet_bench/experiments/testdata/toy_experiment.json"
out="$TEST_TMPDIR/toy"
data="$TEST_TMPDIR/datasets"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$runner" --spec="$spec" --out="$out" --data_root="$data" --jobs=2 > "$TEST_TMPDIR/first.log" 2>&1 \
  || { cat "$TEST_TMPDIR/first.log"; fail "first run"; }
grep -q "runs: 4 trained, 0 reused, 0 failed" "$TEST_TMPDIR/first.log" || { cat "$TEST_TMPDIR/first.log"; fail "4 runs trained"; }
ls "$data"/synthetic-*/manifest.json > /dev/null || fail "dataset built under its recipe hash"
for f in README.md tables/toy.md tables/toy.tex tables/toy.csv tables/toy_claims.csv figures/toy_val.png; do
  [[ -s "$out/$f" ]] || fail "missing $f"
done
# Two variants, two seeds each, every value traced to a run directory.
[[ $(wc -l < "$out/tables/toy.csv") -eq 3 ]] || fail "toy.csv has a header and 2 rows"
grep -q '^wide,Wide MLP,2,' "$out/tables/toy.csv" || fail "wide row with n = 2"
grep -q '^narrow,Narrow MLP,2,' "$out/tables/toy.csv" || fail "narrow row with n = 2"
for dir in $(cut -d, -f12 "$out/tables/toy.csv" | tail -n +2 | tr ';' ' '); do
  [[ -f "$out/$dir/result.json" ]] || fail "run dir $dir has no result.json"
done
# The toy profile is "smoke": no claim is assessed.
grep -q "not assessed (smoke profile)" "$out/tables/toy.md" || fail "smoke claims are not assessed"
# run.json records the stamp of the //train:run that trained it (core/build_stamp.h).
run_json=$(ls "$out"/runs/wide/s0-*/*/run.json)
grep -q '"stamped": true' "$run_json" || { cat "$run_json"; fail "run.json has the binary's build stamp"; }
cp -r "$out/tables" "$TEST_TMPDIR/tables_first"

"$runner" --spec="$spec" --out="$out" --data_root="$data" > "$TEST_TMPDIR/second.log" 2>&1 \
  || { cat "$TEST_TMPDIR/second.log"; fail "second run"; }
grep -q "runs: 0 trained, 4 reused, 0 failed" "$TEST_TMPDIR/second.log" || { cat "$TEST_TMPDIR/second.log"; fail "reuse"; }
diff -r "$TEST_TMPDIR/tables_first" "$out/tables" || fail "tables changed on rerun"

# Forget one outcome (as if the runner was killed before recording it): the
# engine reports the finished run again and the tables stay the same.
rm "$(ls -d "$out"/runs/narrow/s1-*)/outcome.json"
"$runner" --spec="$spec" --out="$out" --data_root="$data" --plan_only | grep -q "interrupted" || fail "plan shows interrupted"
"$runner" --spec="$spec" --out="$out" --data_root="$data" > "$TEST_TMPDIR/third.log" 2>&1 \
  || { cat "$TEST_TMPDIR/third.log"; fail "third run"; }
grep -q "runs: 1 trained, 3 reused, 0 failed" "$TEST_TMPDIR/third.log" || { cat "$TEST_TMPDIR/third.log"; fail "resume"; }
diff -r "$TEST_TMPDIR/tables_first" "$out/tables" || fail "tables changed after resume"

# Runs that would go on for hours (epochs and patience far beyond what the
# test waits), stopped by a SIGTERM to the runner: it passes the signal on,
# every training stops at its checkpoint, the runner says so and exits
# non-zero, and no training is left running.
long_spec="$TEST_TMPDIR/toy_long.json"
sed 's/"epochs": 4}/"epochs": 1000000, "patience_lr": 1000000, "patience_es": 1000000}/' "$spec" > "$long_spec"
grep -q '"epochs": 1000000' "$long_spec" || fail "could not make the long spec"
long_out="$TEST_TMPDIR/toy_long"
"$runner" --spec="$long_spec" --out="$long_out" --data_root="$data" --jobs=2 > "$TEST_TMPDIR/long.log" 2>&1 &
runner_pid=$!
for _ in $(seq 1 120); do  # both trainings past their first epoch
  n=$( (grep -ls "epoch 2/" "$long_out"/runs/*/*/train.log 2>/dev/null || true) | wc -l)
  [ "$n" -ge 2 ] && break
  sleep 0.5
done
[ "$n" -ge 2 ] || { cat "$TEST_TMPDIR/long.log"; fail "the long trainings did not start"; }
kill -TERM "$runner_pid"
rc=0
wait "$runner_pid" || rc=$?
[ "$rc" -ne 0 ] || fail "the runner exited 0 after SIGTERM"
grep -q "stopped by a signal: 2 run(s) stopped at their checkpoints" "$TEST_TMPDIR/long.log" \
  || { cat "$TEST_TMPDIR/long.log"; fail "the runner did not report the stop"; }
if pgrep -f "$long_out" > /dev/null; then pgrep -af "$long_out" >&2; fail "trainings left running"; fi
[ "$(find "$data" -name "last.pt" | wc -l)" -eq 2 ] || { find "$data" >&2; fail "not one checkpoint per stopped training (in the stage store)"; }
echo "PASS"
