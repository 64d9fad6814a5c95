#!/usr/bin/env bash
# Issue 16, session 11: the 64x64 training step of a1fd05f (old) and
# e4df32f (new), and new capped to its AVX2 kernels (CARNET_MAX_CPU_ISA),
# 4 rounds alternated, 25 timed steps after 3 untimed; cpu suite paused.
set -euo pipefail
OLD=/work/wt_old/bazel-bin/benchmarks NEW=/work/wt16/bazel-bin/benchmarks
ARGS="--batch=32 --size=64 --threads=1 --steps=25 --warmup=3 --inference_frames=0"
bash /work/wt16/benchmarks/sitting.sh --out="${1:?output .jsonl}" --rounds=4 --settle=10 \
  --pause=suite4_src/bazel-bin/experiments/suite.runfiles --log=/work/cpu_suite4/sittings.log \
  "new=$NEW/train_step $ARGS" "old=$OLD/train_step $ARGS" \
  "new_generic=CARNET_MAX_CPU_ISA=AVX2 $NEW/train_step $ARGS"
