#!/usr/bin/env bash
# --suite end to end on two toy experiments (testdata/suite) with the real
# engine: toy_b's "wide" is toy_a's "wide" (the same run), its "wide_long"
# shares only the representation stage. Each distinct stage is trained once,
# shared stages report the same numbers in both experiments, --no_reuse
# trains everything again to byte-identical results and tables, and CLAIMS.md
# has one line per claim of published.json.
set -euo pipefail
runner="$TEST_SRCDIR/carnet_bench/experiments/runner"
specs="$TEST_SRCDIR/carnet_bench/experiments/testdata/suite"
t="$TEST_TMPDIR"
fail() { echo "FAIL: $*" >&2; exit 1; }
suite() { "$runner" --suite --suite_specs="$specs" --suite_experiments=toy_a,toy_b --jobs=2 "$@"; }

suite --out="$t/suite" --data_root="$t/data" --plan_only > "$t/plan.log" 2>&1 || { cat "$t/plan.log"; fail "plan"; }
grep -q "2 experiments, 16 stages in 8 runs, 10 distinct" "$t/plan.log" || { cat "$t/plan.log"; fail "stage count"; }

suite --out="$t/suite" --data_root="$t/data" > "$t/first.log" 2>&1 || { cat "$t/first.log"; fail "first suite"; }
grep -q "runs: 8 trained, 0 reused, 0 failed" "$t/first.log" || { cat "$t/first.log"; fail "8 runs"; }
grep -q "shared stages: 10 distinct stages: 10 trained by these runs, 0 taken from the store .*; none trained twice" \
  "$t/first.log" || { cat "$t/first.log"; fail "each distinct stage trained once"; }
grep -q "suite/smoke runs" "$t/first.log" || { cat "$t/first.log"; fail "one progress line for the suite"; }
for f in toy_a/tables/toy_a.md toy_b/tables/toy_b.md toy_a/README.md CLAIMS.md stages.json; do
  [[ -s "$t/suite/$f" ]] || fail "missing $f"
done
[[ $(grep -c '^| [0-9]' "$t/suite/CLAIMS.md") -eq 9 ]] || { cat "$t/suite/CLAIMS.md"; fail "CLAIMS.md: one line per published claim"; }
grep -q "^| 5 | convolutional self-attention gives no noticeable gain | \[toy_a / toy_a\](toy_a/tables/toy_a.md)" \
  "$t/suite/CLAIMS.md" || { cat "$t/suite/CLAIMS.md"; fail "CLAIMS.md links the toy claim's table"; }

python3 - "$t/suite" <<'PY' || fail "shared stages"
import json, sys, glob, os
root = sys.argv[1]
ledger = json.load(open(os.path.join(root, "stages.json")))
assert len(ledger) == 10, ledger
for key, entry in ledger.items():
    assert len(entry["trained_by"]) == 1, (key, entry)
def runs(exp, variant):
    out = {}
    for d in sorted(glob.glob(f"{root}/{exp}/runs/{variant}/s*")):
        outcome = json.load(open(os.path.join(d, "outcome.json")))
        run_dir = os.path.join(root, exp, outcome["run_dir"])
        out[os.path.basename(d).split("-")[0]] = (json.load(open(run_dir + "/result.json")),
                                                  json.load(open(run_dir + "/run.json"))["shared_stages"])
    assert len(out) == 2, (exp, variant, out.keys())
    return out
a, b, long = runs("toy_a", "wide"), runs("toy_b", "wide"), runs("toy_b", "wide_long")
for seed in a:
    (ra, sa), (rb, sb), (rl, sl) = a[seed], b[seed], long[seed]
    assert ra["stages"] == rb["stages"] and ra["metrics"] == rb["metrics"], seed      # the same run
    assert sa["rep"]["key"] == sb["rep"]["key"] == sl["rep"]["key"], seed
    assert ra["stages"][0] == rl["stages"][0], seed                                 # the shared stage
    assert ra["stages"][1] != rl["stages"][1], seed
    assert sa["rep"]["trained"] + sb["rep"]["trained"] + sl["rep"]["trained"] == 1, seed
    assert sa["head"]["trained"] + sb["head"]["trained"] == 1, seed
assert a["s0"][0]["stages"][0] != a["s1"][0]["stages"][0]                         # repeats differ
print("shared stages OK")
PY

# Without reuse: everything trained in its run directory, the same bytes.
suite --out="$t/alone" --data_root="$t/data_alone" --no_reuse > "$t/alone.log" 2>&1 || { cat "$t/alone.log"; fail "--no_reuse"; }
grep -q "runs: 8 trained, 0 reused, 0 failed" "$t/alone.log" || { cat "$t/alone.log"; fail "--no_reuse trains 8"; }
[[ ! -d "$t/data_alone/stages" ]] || fail "--no_reuse wrote to the stage store"
for exp in toy_a toy_b; do
  diff -r "$t/suite/$exp/tables" "$t/alone/$exp/tables" || fail "$exp tables differ with --no_reuse"
  for r in "$t"/suite/$exp/runs/*/*/*/result.json; do
    cmp "$r" "$t/alone/${r#$t/suite/}" || fail "result differs with --no_reuse: $r"
  done
done

# Again: every run is finished.
suite --out="$t/suite" --data_root="$t/data" > "$t/again.log" 2>&1 || { cat "$t/again.log"; fail "rerun"; }
grep -q "runs: 0 trained, 8 reused, 0 failed" "$t/again.log" || { cat "$t/again.log"; fail "rerun reuses"; }

# One batch of experiments into a tree whose other experiment is not done
# (here: toy_b planned, no run finished): the batch's experiments are
# rendered, CLAIMS.md names toy_b as waiting, and the batch succeeds.
mkdir -p "$t/batch/toy_b" && cp "$t/suite/toy_b/experiment.json" "$t/batch/toy_b/"
"$runner" --suite --suite_specs="$specs" --suite_experiments=toy_a --jobs=2 --out="$t/batch" --data_root="$t/data" \
  > "$t/batch.log" 2>&1 || { cat "$t/batch.log"; fail "a batch beside an unfinished experiment"; }
grep -q "not rendered yet (a variant has no finished run): toy_b" "$t/batch.log" || { cat "$t/batch.log"; fail "batch: toy_b waits"; }
[[ -s "$t/batch/toy_a/README.md" && -s "$t/batch/toy_a/tables/toy_a.md" ]] || fail "batch: toy_a not rendered"
[[ ! -e "$t/batch/toy_b/README.md" ]] || fail "batch: the unfinished toy_b rendered"
grep -q "^- toy_b: not rendered yet, variant '" "$t/batch/CLAIMS.md" || { cat "$t/batch/CLAIMS.md"; fail "batch: CLAIMS.md names toy_b"; }
echo "PASS"
