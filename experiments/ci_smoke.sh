#!/usr/bin/env bash
# Every experiment at the smoke profile, as CI runs them after the tests
# (.ci/run calls ci/smoke; ci/smoke can exec this). Fails when an experiment
# fails or one of its tables is missing or empty; rendering itself refuses
# malformed inputs (a variant without finished runs, a run without the
# table's metric). Output: reports/runs/<experiment>/smoke in the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
bazel_cmd=(bazel ${CARNET_BAZEL_STARTUP:-} run --jobs=2)
status=0
for experiment in imitation_sim ablation_latent ablation_rnn ablation_loss imitation_real sim_to_real rl_reward; do
  echo "=== $experiment (smoke)"
  if ! "${bazel_cmd[@]}" "//experiments:$experiment" -- --profile=smoke --jobs=2; then
    echo "FAILED: $experiment" >&2
    status=1
    continue
  fi
  out="reports/runs/$experiment/smoke"
  shopt -s nullglob
  tables=("$out"/tables/*.md)
  [[ ${#tables[@]} -gt 0 ]] || { echo "FAILED: $experiment: no tables in $out/tables" >&2; status=1; }
  for md in "${tables[@]}"; do
    for f in "$md" "${md%.md}.tex" "${md%.md}.csv" "${md%.md}_claims.csv"; do
      [[ -s "$f" ]] || { echo "FAILED: $experiment: missing or empty $f" >&2; status=1; }
    done
  done
done
echo "=== params"
if bazel ${CARNET_BAZEL_STARTUP:-} run --jobs=2 //experiments:params; then
  for f in reports/runs/params/tables/params.md reports/runs/params/tables/params.csv \
           reports/runs/params/tables/params_claims.csv; do
    [[ -s "$f" ]] || { echo "FAILED: params: missing or empty $f" >&2; status=1; }
  done
else
  echo "FAILED: params" >&2
  status=1
fi
exit $status
