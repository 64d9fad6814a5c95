#!/usr/bin/env bash
# --launcher=slurm end to end on a running cluster (ci/slurm_up), with the
# real engine on toy stages slow enough to interrupt (testdata/
# toy_slurm_experiment.json, 2 variants x 2 seeds, --jobs=2):
#   1. submit: the dataset job, the training array (throttle %2, afterok on
#      the dataset) and the render job (afterany) are in scontrol; one array
#      task is cancelled (scancel) while it trains; the render job names it;
#      the same command again submits only that run; the tables equal the
#      local launcher's byte for byte;
#   2. a training task gets SIGTERM mid-training, inside a stage it trains
#      in the stage store (emptied first, so nothing is reused): it stops with
#      its checkpoint, requeues itself, resumes, and its result.json equals
#      the uninterrupted local run's (trained with --no_reuse).
# Without a cluster that answers, it says so and passes (skipped).
set -euo pipefail
if ! timeout 10 sinfo -h >/dev/null 2>&1; then
  echo "SKIP: no Slurm cluster answers (start one with: bash ci/slurm_up)"
  exit 0
fi
runner="$TEST_SRCDIR/carnet_bench/experiments/runner"
spec="$TEST_SRCDIR/carnet_bench/experiments/testdata/toy_slurm_experiment.json"
t="$TEST_TMPDIR"
data="$t/datasets"
fail() { echo "FAIL: $*" >&2; exit 1; }
job_of() { sed -n "s/^submitted $1 \([0-9]*\)$/\1/p" "$2"; }
# Waits (at most $2 s) until squeue no longer lists job $1.
wait_gone() {
  for _ in $(seq "$2"); do
    [[ -z "$(squeue -h -r -j "$1" -t PD,R,CG,CF,S,RQ,RH,RF,RS,SI -o %i 2>/dev/null)" ]] && return 0
    sleep 1
  done
  squeue -r >&2; fail "job $1 still queued after $2 s"
}
# Waits until run $2 of output $1 (runs.txt) is training: its log shows a batch.
wait_training() {
  local dir; dir="$1/$(awk -v i="$2" '$1 == i {print $4}' "$1/slurm/runs.txt")"
  for _ in $(seq 240); do
    grep -q "epoch 1/" "$dir/train.log" 2>/dev/null && return 0
    sleep 0.5
  done
  fail "run $2 of $1 never started training"
}
slurm=(--spec="$spec" --data_root="$data" --launcher=slurm --jobs=2)
start=$SECONDS

# 1. Submit, look at the jobs, cancel task 1 while it trains.
"$runner" "${slurm[@]}" --out="$t/a" > "$t/a1.log" 2>&1 || { cat "$t/a1.log"; fail "submit"; }
cat "$t/a1.log"
ds=$(job_of dataset_synth "$t/a1.log"); train=$(job_of train "$t/a1.log"); render=$(job_of render "$t/a1.log")
[[ -n "$ds" && -n "$train" && -n "$render" ]] || fail "dataset, train and render job ids printed"
for f in submit.sh dataset_synth.sbatch train.sbatch render.sbatch spec.json runs.txt jobs.json; do
  [[ -s "$t/a/slurm/$f" ]] || fail "missing slurm/$f"
done
grep -q '^#SBATCH --array=0-3%2$' "$t/a/slurm/train.sbatch" || fail "array of 4 runs, throttle 2"
grep -q "ArrayTaskThrottle=2" <<< "$(scontrol show job "$train")" || fail "scontrol: throttle 2"
grep -q "Dependency=afterok:${ds}" <<< "$(scontrol show job "$train")" || fail "scontrol: train afterok dataset"
grep -q "Dependency=afterany:${ds}" <<< "$(scontrol show job "$render")" || fail "scontrol: render afterany"
grep -q "afterany:${train}_\*" <<< "$(scontrol show job "$render")" || fail "scontrol: render afterany on the array"
wait_training "$t/a" 1
scancel "${train}_1"
wait_gone "$render" 300
grep -q "runs/narrow\|runs/wide" "$t/a/slurm/unfinished.txt" || fail "render names the cancelled run"
[[ $(wc -l < "$t/a/slurm/unfinished.txt") -eq 1 ]] || fail "one run unfinished"
"$runner" "${slurm[@]}" --out="$t/a" --status > "$t/status.log" 2>&1 || true
cat "$t/status.log"
grep -q "failed (train ${train}_1" "$t/status.log" || fail "--status shows the cancelled task failed"
[[ $(grep -c " finished " "$t/status.log") -eq 3 ]] || fail "--status shows 3 finished"
"$runner" "${slurm[@]}" --out="$t/a" --wait > "$t/a2.log" 2>&1 || { cat "$t/a2.log"; fail "rerun with --wait"; }
cat "$t/a2.log"
grep -q "slurm: 0 dataset job(s), 1 training run(s)" "$t/a2.log" || fail "the rerun submits only the cancelled run"
grep -q '^#SBATCH --array=1%2$' "$t/a/slurm/train.sbatch" || fail "the rerun's array holds task 1 only"
echo "phase 1 (submit, cancel, rerun): $((SECONDS - start)) s"

# The local launcher on the same plan and datasets, every stage trained in
# its run directory: the reference.
"$runner" --spec="$spec" --data_root="$data" --jobs=2 --no_reuse --out="$t/local" > "$t/local.log" 2>&1 \
  || { cat "$t/local.log"; fail "local launcher"; }
diff -r "$t/local/tables" "$t/a/tables" || fail "slurm tables differ from the local launcher's"

# 2. SIGTERM to a training task: checkpoint, requeue, resume, same result.
# The store is emptied, so phase 2 trains its stages (in the store) again.
start=$SECONDS
rm -rf "$data/stages"
"$runner" "${slurm[@]}" --out="$t/b" > "$t/b1.log" 2>&1 || { cat "$t/b1.log"; fail "submit b"; }
train=$(job_of train "$t/b1.log"); render=$(job_of render "$t/b1.log")
wait_training "$t/b" 0
# The signal lands at once; scancel then retries ("Job can not be altered
# now") while the task requeues itself, for a minute or more: not waited for.
timeout 5 scancel --batch --signal=TERM "${train}_0" 2>/dev/null || true
# The task requeues itself; Slurm holds a requeued job back 2 minutes: once it
# is pending again, start it now.
for _ in $(seq 120); do
  info="$(scontrol show job "${train}_0" 2>/dev/null || true)"
  grep -q "Restarts=1" <<< "$info" || { sleep 0.5; continue; }
  grep -qE "JobState=(RUNNING|COMPLETED)" <<< "$info" && break
  grep -q "Reason=BeginTime" <<< "$info" && scontrol update JobId="${train}_0" StartTime=now 2>/dev/null
  sleep 0.5
done
grep -q "Restarts=1" <<< "$(scontrol show job "${train}_0")" || fail "task 0 was not requeued"
wait_gone "$render" 300
run0="$(awk '$1 == 0 {print $4}' "$t/b/slurm/runs.txt")"
grep -q "stopped on request" "$t/b/$run0/train.log" || fail "the engine stopped on SIGTERM"
grep -q "resuming at epoch" "$t/b/$run0/train.log" || fail "the requeued task resumed from its checkpoint"
grep -q '"restart_count": "1"' "$t/b/$run0/slurm_train.json" || fail "slurm_train.json records the restart"
result="$(cd "$t/local" && ls "$run0"/*/result.json)"
cmp "$t/local/$result" "$t/b/$result" || fail "resumed result.json differs from the uninterrupted run's"
diff -r "$t/local/tables" "$t/b/tables" || fail "tables after the requeue differ"
echo "phase 2 (SIGTERM, requeue, resume): $((SECONDS - start)) s"
echo "PASS"
