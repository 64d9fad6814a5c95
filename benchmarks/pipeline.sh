#!/usr/bin/env bash
# One CARNet-128 pipeline at the cpu profile's shapes for a fixed number of
# epochs (64x64, 1 thread, epochs of 30 batches with 10 validation batches,
# lr 1e-3; 5 autoencoder, 5 joint, imitation up to 10), on a recording made
# once in --data (it is reused): the job-seconds each stage costs, read from
# the run's run.json stage_times, so that old and new commits compare in one
# sitting (benchmarks/sitting.sh) on what a suite spends its time on.
#
#   bazel run -c opt //benchmarks:pipeline -- [--data=/tmp/pipeline_data] [--epochs=5] [--steps=12000]
#       [--train=PATH]   another build's train/run (e.g. an old commit's
#                        bazel-bin/train/run), on the same recording and spec
#
# Prints one JSON line: per stage its epochs and the wall seconds of its
# epochs, of their training steps and of validation (metrics.jsonl; a build
# older than step_seconds and eval_seconds gives only the epochs'), and the
# CPU seconds of its sitting where the build records them (run.json).
set -euo pipefail
data=/tmp/carnet_pipeline_data epochs=5 steps=12000 train=""
for a in "$@"; do
  case "$a" in
    --data=*) data=${a#*=} ;;
    --epochs=*) epochs=${a#*=} ;;
    --steps=*) steps=${a#*=} ;;
    --train=*) train=${a#*=} ;;
    *) echo "pipeline: unknown flag $a (known: --data=DIR, --epochs=N, --steps=N, --train=PATH)" >&2; exit 2 ;;
  esac
done
[[ "$epochs" =~ ^[1-9][0-9]*$ ]] || { echo "pipeline: --epochs must be a positive integer (got \"$epochs\")" >&2; exit 2; }
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || { echo "pipeline: --steps (of the recording) must be a positive integer (got \"$steps\")" >&2; exit 2; }
runfiles="${RUNFILES_DIR:-$0.runfiles}"
record="$runfiles/carnet_bench/envs/record"
[ -n "$train" ] || train="$runfiles/carnet_bench/train/run"
[ -x "$train" ] || { echo "pipeline: --train=$train is not an executable" >&2; exit 2; }
dataset="$data/sim_64_$steps"
if [ ! -f "$dataset/manifest.json" ]; then
  mkdir -p "$data"
  "$record" --town=town01 --steps="$steps" --max_episode_steps=200 --size=64 --seed=1 --cameras=front \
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
run_dir=$(dirname "$(ls "$work"/runs/*/run.json)")
python3 - "$run_dir" "$epochs" "$train" <<'PY'
import collections, json, os, sys
run_dir, epochs, train = sys.argv[1], int(sys.argv[2]), sys.argv[3]
run = json.load(open(os.path.join(run_dir, "run.json")))
sums = collections.OrderedDict()
for line in open(os.path.join(run_dir, "metrics.jsonl")):
    row = json.loads(line)
    s = sums.setdefault(row["stage"], collections.Counter())
    s["epochs"] += 1
    for k in ("epoch_seconds", "step_seconds", "eval_seconds"):
        if k in row:
            s[k] += row[k]
times = run.get("stage_times", {})
stages = {}
for name, s in sums.items():
    stage = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in s.items()}
    if name in times and "last_sitting_cpu_seconds" in times[name]:
        stage["cpu_seconds"] = round(times[name]["last_sitting_cpu_seconds"], 3)
    stages[name] = stage
build = run.get("builds", [{}])[-1] if run.get("builds") else run.get("build", {})
print(json.dumps({"benchmark": "pipeline", "architecture": "ae_64_128", "epochs": epochs, "train": train,
                  "build": build, "loadavg": os.getloadavg()[0],
                  "job_seconds": round(sum(s["epoch_seconds"] for s in sums.values()), 3), "stages": stages}))
PY
