#!/usr/bin/env bash
# Issue 16, goal 2: the training step, old (d4edab6, before the vectorised
# batch-norm backward) vs new (9cc7c01) vs the PyTorch reference, alternated,
# the cpu suite paused. Raw JSON lines to $OUT.
set -uo pipefail
OUT=${1:-/work/bench_s6/sitting.jsonl}
OLD=/work/wt16/bazel-bin/benchmarks/train_step
NEW=/work/main/bazel-bin/benchmarks/train_step
REF=/work/shared/bench/ref_train_step.py
BLASDIR=/usr/lib/x86_64-linux-gnu/openblas-openmp
tag() { python3 -c "import json,sys,os; d=json.loads(sys.argv[2]); d['which']=sys.argv[1]; d['loadavg1']=os.getloadavg()[0]; print(json.dumps(d))" "$1" "$2"; }
case_run() {  # size batch threads steps rounds
  local size=$1 batch=$2 threads=$3 steps=$4 rounds=$5
  for ((r = 0; r < rounds; ++r)); do
    for which in old new; do
      bin=$OLD; [ $which = new ] && bin=$NEW
      line=$(OMP_NUM_THREADS=$threads $bin --batch=$batch --size=$size --threads=$threads --steps=$steps --inference_frames=0 2>/dev/null | tail -1)
      tag $which "$line" >> "$OUT"
    done
    line=$(LD_LIBRARY_PATH=$BLASDIR OMP_NUM_THREADS=$threads /usr/bin/python3 $REF --batch $batch --size $size --threads $threads --steps $steps 2>/dev/null | tail -1)
    tag reference "$line" >> "$OUT"
  done
}
echo "{\"sitting\": \"$(date -u +%FT%TZ)\", \"cpu\": \"$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)\", \"avx512\": $(grep -q avx512f /proc/cpuinfo && echo true || echo false)}" >> "$OUT"
case_run 64 32 1 12 3
case_run 256 8 2 2 2
