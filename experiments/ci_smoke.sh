#!/usr/bin/env bash
# Every experiment at the smoke profile, as CI runs them after the tests
# (.ci/run calls ci/smoke; ci/smoke execs this): one //experiments:suite
# run, so a pipeline several experiments share is trained once. Fails when
# the suite fails, a stage was trained twice (the suite checks its run
# records), an experiment's table is missing or empty, or CLAIMS.md lacks
# one line per claim of published.json; rendering itself refuses malformed
# inputs (a variant without finished runs, a run without the table's
# metric). Output: reports/runs/suite/smoke in the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
out="reports/runs/suite/smoke"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
echo "=== suite (smoke)"
if ! bazel ${CARNET_BAZEL_STARTUP:-} run --jobs=2 //experiments:suite -- --profile=smoke --jobs=2 2>&1 | tee "$log"; then
  echo "FAILED: suite" >&2
  status=1
fi
grep -q "^shared stages: .*none trained twice" "$log" || { echo "FAILED: suite: a stage was trained twice" >&2; status=1; }
shopt -s nullglob
# Every experiment spec (those starting with '_' are includes).
experiments=()
for spec in experiments/specs/*.json; do
  name=$(basename "$spec" .json)
  [[ "$name" == _* ]] || experiments+=("$name")
done
for experiment in "${experiments[@]}"; do
  tables=("$out/$experiment"/tables/*.md)
  [[ ${#tables[@]} -gt 0 ]] || { echo "FAILED: $experiment: no tables in $out/$experiment/tables" >&2; status=1; }
  for md in "${tables[@]}"; do
    for f in "$md" "${md%.md}.tex" "${md%.md}.csv" "${md%.md}_claims.csv"; do
      [[ -s "$f" ]] || { echo "FAILED: $experiment: missing or empty $f" >&2; status=1; }
    done
  done
done
for f in "$out"/params/tables/params.md "$out"/params/tables/params.csv "$out"/params/tables/params_claims.csv; do
  [[ -s "$f" ]] || { echo "FAILED: params: missing or empty $f" >&2; status=1; }
done
claims=$(grep -c '^| [0-9]' "$out/CLAIMS.md" 2>/dev/null || true)
[[ "$claims" == 9 ]] || { echo "FAILED: $out/CLAIMS.md has $claims claim lines, not 9" >&2; status=1; }
# Smoke assesses no claim, yet plans their power: the table renders, and a
# comparison two experiments make on the same runs (latent 256 vs 128 in
# imitation_sim and ablation_latent) is one row, one test.
grep -q '^## Power at the paper' "$out/CLAIMS.md" || { echo "FAILED: $out/CLAIMS.md has no power table" >&2; status=1; }
# Every claim but the parameter ratio (exact counts, //tools:param_count) is "not assessed".
unassessed=$(grep '^| [0-9]' "$out/CLAIMS.md" | grep -c 'not assessed (smoke profile)' || true)
[[ "$unassessed" == 8 ]] || { echo "FAILED: $out/CLAIMS.md: $unassessed of the 8 trained claims read 'not assessed'" >&2; status=1; }
shared=$(sed -n '/^## Power at the paper/,$p' "$out/CLAIMS.md" | grep -c '^| latent 256 gives no noticeable gain over 128 on simulated data |' || true)
[[ "$shared" == 1 ]] || { echo "FAILED: the power table lists the shared latent comparison $shared times, not once" >&2; status=1; }
exit $status
