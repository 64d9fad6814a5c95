#!/usr/bin/env bash
# imitation_sim at smoke (--seeds=1: 5 runs, one per variant) through --launcher=slurm --wait
# on a running cluster (ci/slurm_up), its stages trained in the stage store
# by the array tasks, then through the local launcher on the same datasets
# with every stage trained again in its run directory (--no_reuse): the
# tables must be byte-identical. Also checks that the
# scripts and scontrol show the dataset job, the array with its throttle and
# the render job with their dependencies. Skipped (passes) without a cluster.
set -euo pipefail
if ! timeout 10 sinfo -h >/dev/null 2>&1; then
  echo "SKIP: no Slurm cluster answers (start one with: bash ci/slurm_up)"
  exit 0
fi
runner="$TEST_SRCDIR/carnet_bench/experiments/runner"
t="$TEST_TMPDIR"
fail() { echo "FAIL: $*" >&2; exit 1; }
common=(--experiment=imitation_sim --profile=smoke --seeds=1 --jobs=2 --data_root="$t/datasets")

start=$SECONDS
"$runner" "${common[@]}" --launcher=slurm --out="$t/slurm" --wait > "$t/slurm.log" 2>&1 \
  || { cat "$t/slurm.log"; cat "$t"/slurm/slurm/logs/*.log 2>/dev/null | tail -50; fail "slurm launcher"; }
cat "$t/slurm.log"
echo "slurm launcher: $((SECONDS - start)) s"
job_of() { sed -n "s/^submitted $1 \([0-9]*\)$/\1/p" "$t/slurm.log"; }
ds=$(job_of dataset_sim); train=$(job_of train); render=$(job_of render)
[[ -n "$ds" && -n "$train" && -n "$render" ]] || fail "dataset, train and render job ids printed"
s="$t/slurm/slurm"
grep -q '^#SBATCH --array=0-4%2$' "$s/train.sbatch" || fail "train.sbatch: 5 runs, throttle %2"
grep -q '^submit train --dependency=afterok:\$dataset_sim$' "$s/submit.sh" || fail "submit.sh: train afterok dataset"
grep -q '^submit render --dependency=afterany:\$dataset_sim:\$train$' "$s/submit.sh" || fail "submit.sh: render afterany"
# Ended jobs stay in scontrol for MinJobAge (300 s on the CI cluster).
grep -q "ArrayTaskThrottle=2" <<< "$(scontrol show job "$train")" || fail "scontrol: throttle 2"
grep -q "JobState=COMPLETED" <<< "$(scontrol show job "$render")" || fail "scontrol: the render job completed"
[[ ! -s "$s/unfinished.txt" ]] || fail "unfinished runs: $(cat "$s/unfinished.txt")"
[[ $(grep -l '"trained": true' "$t"/slurm/runs/*/*/*/run.json | wc -l) -eq 5 ]] || fail "the tasks trained in the store"

start=$SECONDS
"$runner" "${common[@]}" --no_reuse --out="$t/local" > "$t/local.log" 2>&1 || { cat "$t/local.log"; fail "local launcher"; }
echo "local launcher: $((SECONDS - start)) s"
grep -q "runs: 5 trained, 0 reused, 0 failed" "$t/local.log" || { cat "$t/local.log"; fail "5 runs trained locally"; }
diff -r "$t/local/tables" "$t/slurm/tables" || fail "tables differ between the launchers"
echo "PASS"
