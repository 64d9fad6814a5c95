#!/usr/bin/env bash
# publish_results.sh's copy: the destination is replaced whole, without
# checkpoints, locks or temporaries, except the READING.md files people wrote
# in it, which are kept (with a warning naming each) where the source has none;
# and its staging of some experiments of a suite output beside the published rest.
set -euo pipefail
script="$TEST_SRCDIR/carnet_bench/reports/publish_results.sh"
t="$TEST_TMPDIR"
fail() { echo "FAIL: $*" >&2; exit 1; }
eval "$(sed -n '/^copy_tree() {/,/^}/p' "$script")"
declare -F copy_tree > /dev/null || fail "publish_results.sh defines no copy_tree"

mkdir -p "$t/src/exp/runs/r/checkpoints" "$t/src/exp/runs/r/lock" "$t/dst/exp" "$t/dst/gone" "$t/dst/both"
echo new > "$t/src/exp/README.md"
echo weights > "$t/src/exp/runs/r/checkpoints/last.pt"
echo half > "$t/src/exp/runs/r/result.json.tmp.123"
echo result > "$t/src/exp/runs/r/result.json"
mkdir -p "$t/src/both" && echo fresh > "$t/src/both/READING.md"
echo old > "$t/dst/exp/README.md"
echo mine > "$t/dst/exp/READING.md"
echo stale > "$t/dst/gone/README.md"
echo theirs > "$t/dst/gone/READING.md"
echo older > "$t/dst/both/READING.md"

copy_tree "$t/src" "$t/dst" 2> "$t/warnings"

[[ "$(cat "$t/dst/exp/README.md")" == new ]] || fail "README.md not replaced"
[[ "$(cat "$t/dst/exp/runs/r/result.json")" == result ]] || fail "result.json not copied"
[[ ! -e "$t/dst/exp/runs/r/checkpoints" && ! -e "$t/dst/exp/runs/r/lock" ]] || fail "checkpoints or lock copied"
[[ ! -e "$t/dst/exp/runs/r/result.json.tmp.123" ]] || fail "a temporary copied"
[[ ! -e "$t/dst/gone/README.md" ]] || fail "the old tree was not replaced whole"
[[ "$(cat "$t/dst/exp/READING.md")" == mine ]] || fail "READING.md not kept"
[[ "$(cat "$t/dst/gone/READING.md")" == theirs ]] || fail "READING.md of a folder the source lacks not kept"
[[ "$(cat "$t/dst/both/READING.md")" == fresh ]] || fail "the source's READING.md must win"
grep -q "kept $t/dst/exp/READING.md" "$t/warnings" || { cat "$t/warnings"; fail "no warning for a kept READING.md"; }
[[ $(grep -c kept "$t/warnings") -eq 2 ]] || { cat "$t/warnings"; fail "one warning per kept READING.md"; }
ls "$t" | grep -q '\.tmp\.' && fail "temporary folder left behind"
echo "publish_results copy OK"

# --suite OUT PROFILE EXPERIMENT...: the named experiments from the suite
# output (without checkpoints), params/ from it when it has one, every other
# published experiment as it was.
eval "$(sed -n '/^stage_tree() {/,/^}/p' "$script")"
declare -F stage_tree > /dev/null || fail "publish_results.sh defines no stage_tree"
s="$t/suite"; p="$t/published"
mkdir -p "$s/new_exp/runs/r/checkpoints" "$s/unfinished_exp" "$s/params/tables" "$p/old_exp" "$p/new_exp" "$p/params/tables"
echo '{}' > "$s/new_exp/experiment.json"; echo '{}' > "$s/unfinished_exp/experiment.json"
echo result > "$s/new_exp/runs/r/result.json"
echo weights > "$s/new_exp/runs/r/checkpoints/last.pt"
echo suite > "$s/params/tables/params.md"
echo older > "$p/new_exp/README.md"
echo kept > "$p/old_exp/README.md"
echo published > "$p/params/tables/params.md"
stage_tree "$s" "$p" "$t/stage" new_exp
[[ "$(cat "$t/stage/new_exp/runs/r/result.json")" == result ]] || fail "the named experiment not staged"
[[ ! -e "$t/stage/new_exp/runs/r/checkpoints" ]] || fail "checkpoints staged"
[[ ! -e "$t/stage/new_exp/README.md" ]] || fail "the published copy of a named experiment kept"
[[ ! -e "$t/stage/unfinished_exp" ]] || fail "an experiment not named staged"
[[ "$(cat "$t/stage/old_exp/README.md")" == kept ]] || fail "a published experiment not named was dropped"
[[ "$(cat "$t/stage/params/tables/params.md")" == suite ]] || fail "the suite's params/ must win"
rm -rf "$s/params"
stage_tree "$s" "$p" "$t/stage" new_exp
[[ "$(cat "$t/stage/params/tables/params.md")" == published ]] || fail "the published params/ not kept"
if stage_tree "$s" "$p" "$t/stage" no_such 2> "$t/err"; then fail "an unknown experiment staged"; fi
grep -q "no experiment no_such under $s" "$t/err" || { cat "$t/err"; fail "the error names the experiment"; }
echo "publish_results stage OK"
