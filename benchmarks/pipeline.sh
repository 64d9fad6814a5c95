#!/usr/bin/env bash
# One CARNet-128 pipeline at the cpu profile's shapes for a fixed number of
# epochs (64x64, 1 thread, epochs of 30 batches with 10 validation batches,
# lr 1e-3; 5 autoencoder, 5 joint, imitation up to 10), on a recording made
# once in --data (it is reused): the job-seconds each stage costs, read from
# the run's run.json stage_times, so that old and new commits compare in one
# sitting (benchmarks/sitting.sh) on what a suite spends its time on.
#
#   bazel run -c opt //benchmarks:pipeline -- [--data=/tmp/pipeline_data] [--epochs=5]
#
# Prints one JSON line: per stage its epochs, wall seconds of the epochs, of
# their training steps and of validation, and the last sitting's CPU seconds.
set -euo pipefail
data=/tmp/carnet_pipeline_data epochs=5
for a in "$@"; do
  case "$a" in
    --data=*) data=${a#*=} ;;
    --epochs=*) epochs=${a#*=} ;;
    *) echo "pipeline: unknown flag $a (known: --data=DIR, --epochs=N)" >&2; exit 2 ;;
  esac
done
[[ "$epochs" =~ ^[1-9][0-9]*$ ]] || { echo "pipeline: --epochs must be a positive integer (got \"$epochs\")" >&2; exit 2; }
runfiles="${RUNFILES_DIR:-$0.runfiles}"
record="$runfiles/carnet_bench/envs/record"
train="$runfiles/carnet_bench/train/run"
dataset="$data/sim_64_12000"
if [ ! -f "$dataset/manifest.json" ]; then
  mkdir -p "$data"
  "$record" --town=town01 --steps=12000 --max_episode_steps=200 --size=64 --seed=1 --cameras=front \
    --out="$dataset" --overwrite > "$data/record.log" 2>&1 || { cat "$data/record.log" >&2; exit 1; }
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/spec.json" <<JSON
{"name": "pipeline_bench", "seed": 1, "threads": 1,
 "model": {"architecture": "ae_64_128", "ms_ssim_levels": 3},
 "data": {"dataset": "$dataset"},
 "stages": [
  {"name": "ae", "kind": "ae_pretrain", "epochs": $epochs, "patience_es": 1000, "max_train_batches": 30,
   "max_eval_batches": 10, "optimizer": {"lr": 0.001}},
  {"name": "joint", "kind": "carnet_joint", "init_from": "ae", "epochs": $epochs, "patience_es": 1000,
   "max_train_batches": 30, "max_eval_batches": 10, "optimizer": {"lr": 0.001}},
  {"name": "imitation", "kind": "imitation", "init_from": "joint", "epochs": $((2 * epochs)), "patience_es": 1000}
 ]}
JSON
OMP_NUM_THREADS=1 "$train" --spec="$work/spec.json" --out="$work/runs" > "$work/train.log" 2>&1 ||
  { tail -20 "$work/train.log" >&2; exit 1; }
run_json=$(ls "$work"/runs/*/run.json)
python3 - "$run_json" "$epochs" <<'PY'
import json, os, sys
run = json.load(open(sys.argv[1]))
times = run.get("stage_times", {})
stages = {name: {k: (round(v, 3) if isinstance(v, float) else v) for k, v in t.items()} for name, t in times.items()}
total = sum(t["last_sitting_wall_seconds"] for t in times.values())
print(json.dumps({"benchmark": "pipeline", "architecture": "ae_64_128", "epochs": int(sys.argv[2]),
                  "build": run.get("builds", [{}])[-1], "loadavg": os.getloadavg()[0],
                  "job_seconds": round(total, 3), "stages": stages}))
PY
